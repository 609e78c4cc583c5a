#include "planemap/runtime/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace planemap::runtime {
namespace {

double poly(const Eigen::Matrix<double, 6, 1>& c, double t) {
  return ((((c[5] * t + c[4]) * t + c[3]) * t + c[2]) * t + c[1]) * t + c[0];
}
double polyD1(const Eigen::Matrix<double, 6, 1>& c, double t) {
  return (((5 * c[5] * t + 4 * c[4]) * t + 3 * c[3]) * t + 2 * c[2]) * t + c[1];
}
double polyD2(const Eigen::Matrix<double, 6, 1>& c, double t) {
  return ((20 * c[5] * t + 12 * c[4]) * t + 6 * c[3]) * t + 2 * c[2];
}

/// The integrand ṡ (cos, sin)(θ − Δθ) at τ.
Vec2 integrand(const TrajectorySegment& s, double tau) {
  const double v = polyD1(s.arc, tau), phi = poly(s.theta, tau) - s.yaw_offset;
  return v * Vec2(std::cos(phi), std::sin(phi));
}

}  // namespace

Trajectory::Trajectory(std::vector<TrajectorySegment> segments, int simpson_intervals)
    : segments_(std::move(segments)), simpson_intervals_(std::max(2, simpson_intervals + simpson_intervals % 2)) {
  // The cumulative Simpson integral at the even nodes, as the optimiser's shooting rows take it.
  const int N = simpson_intervals_;
  node_xy_.reserve(segments_.size() * static_cast<std::size_t>(N / 2 + 1));
  for (const TrajectorySegment& s : segments_) {
    const double h = s.duration / N;
    Vec2 sum = Vec2::Zero(), f0 = integrand(s, 0.0);
    node_xy_.push_back(sum);
    for (int i = 2; i <= N; i += 2) {
      const Vec2 f1 = integrand(s, (i - 1) * h), f2 = integrand(s, i * h);
      sum += (h / 3.0) * (f0 + 4.0 * f1 + f2);
      node_xy_.push_back(sum);
      f0 = f2;
    }
  }
}

State Trajectory::sample(double t) const {
  State out;
  if (segments_.empty()) return out;
  t = std::clamp(t, 0.0, duration());
  // The last segment that starts at or before t.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double value, const TrajectorySegment& s) { return value < s.t0; });
  const std::size_t k = it == segments_.begin() ? 0 : static_cast<std::size_t>(it - segments_.begin()) - 1;
  const TrajectorySegment& s = segments_[k];
  const double tau = std::clamp(t - s.t0, 0.0, s.duration);
  // From the even node at or before τ, Simpson's rule over the rest (its two intervals at a node).
  const int pairs = simpson_intervals_ / 2;
  const double w = s.duration / pairs;  // a node pair's width
  const int j = std::clamp(w > 0.0 ? static_cast<int>(tau / w) : 0, 0, pairs - 1);
  const double a = j * w, r = tau - a;
  Vec2 xy = s.start_xy + node_xy_[k * static_cast<std::size_t>(pairs + 1) + static_cast<std::size_t>(j)];
  if (r > 0.0) xy += (r / 6.0) * (integrand(s, a) + 4.0 * integrand(s, a + 0.5 * r) + integrand(s, tau));
  out.t = t;
  out.plane = s.plane;
  out.position = s.world_from_plane * Vec3(xy.x(), xy.y(), 0.0);
  out.heading_in_plane = poly(s.theta, tau) - s.yaw_offset;
  planeAttitude(s.world_from_plane, out.heading_in_plane, &out.yaw, &out.pitch, &out.roll);
  out.v = polyD1(s.arc, tau);
  out.omega = polyD1(s.theta, tau);
  out.accel = polyD2(s.arc, tau);
  return out;
}

double Trajectory::length() const {
  double total = 0.0;
  for (const TrajectorySegment& s : segments_) {
    const int n = 4 * simpson_intervals_;
    const double h = s.duration / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      sum += w * std::abs(polyD1(s.arc, i * h));
    }
    total += sum * h / 3.0;
  }
  return total;
}

void planeAttitude(const Isometry3& world_from_plane, double heading_in_plane, double* yaw, double* pitch,
                   double* roll) {
  const Mat3 r = world_from_plane.linear();
  const Vec3 h = r * Vec3(std::cos(heading_in_plane), std::sin(heading_in_plane), 0.0);
  const Vec3 n = r.col(2);
  const Vec3 left = n.cross(h);
  // Body rotation [h, left, n]; ZYX angles.
  *yaw = std::atan2(h.y(), h.x());
  *pitch = std::asin(std::clamp(-h.z(), -1.0, 1.0));
  *roll = std::atan2(left.z(), n.z());
}

double planeYawOffset(const Isometry3& world_from_plane) {
  const Vec3 x = world_from_plane.linear().col(0);
  return std::atan2(x.y(), x.x());
}

double headingInPlane(const Isometry3& world_from_plane, double world_yaw) {
  const Mat3 r = world_from_plane.linear();
  const Vec3 n = r.col(2);
  const Vec3 d(std::cos(world_yaw), std::sin(world_yaw), 0.0);
  const Vec3 h = d - Vec3::UnitZ() * (n.dot(d) / n.z());  // vertical projection onto the plane
  const Vec3 p = r.transpose() * h;
  return std::atan2(p.y(), p.x());
}

}  // namespace planemap::runtime
