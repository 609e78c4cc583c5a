// Stage 5 (Adjacent, CalConnect): connection lines where two planes' boundaries intersect,
// trimmed to where both planes have points near the line.
#include <algorithm>
#include <cmath>

#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

/// Clips the 2D line p(t) = a + t*u against a convex CCW polygon; false if it misses.
bool clipLine(const Vec2List& poly, const Vec2& a, const Vec2& u, double* t0, double* t1) {
  double lo = -1e300, hi = 1e300;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = poly[i];
    const Vec2 e = poly[(i + 1) % n] - p;
    const Vec2 inward(-e.y(), e.x());  // left of a CCW edge is inside
    const double num = inward.dot(a - p), den = inward.dot(u);
    if (std::abs(den) < 1e-12) {
      if (num < 0) return false;
      continue;
    }
    const double t = -num / den;
    if (den > 0) lo = std::max(lo, t);
    else hi = std::min(hi, t);
  }
  *t0 = lo;
  *t1 = hi;
  return lo < hi;
}

/// The t-range of the plane's points within `dist` of the 2D line a + t*u, inside [lo, hi].
bool supportedRange(const Vec2List& pts, const Vec2& a, const Vec2& u, double dist, double lo, double hi, double* s0,
                    double* s1) {
  double smin = 1e300, smax = -1e300;
  const Vec2 nrm(-u.y(), u.x());
  for (const Vec2& p : pts) {
    if (std::abs(nrm.dot(p - a)) > dist) continue;
    const double t = u.dot(p - a);
    if (t < lo - dist || t > hi + dist) continue;
    smin = std::min(smin, t);
    smax = std::max(smax, t);
  }
  *s0 = smin;
  *s1 = smax;
  return smin <= smax;
}

}  // namespace

std::vector<Connection> connectPlanes(const std::vector<PlaneGeometry>& planes, const ConnectConfig& config) {
  std::vector<Connection> out;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      const PlaneGeometry& A = planes[i];
      const PlaneGeometry& B = planes[j];
      const Vec3 na = A.world_from_plane.linear().col(2), nb = B.world_from_plane.linear().col(2);
      Vec3 u = na.cross(nb);
      if (u.norm() < std::sin(config.min_angle_deg * M_PI / 180.0)) continue;
      u.normalize();
      Mat3 M;
      M.row(0) = na.transpose();
      M.row(1) = nb.transpose();
      M.row(2) = u.transpose();
      const Vec3 rhs(na.dot(A.world_from_plane.translation()), nb.dot(B.world_from_plane.translation()), 0.0);
      const Vec3 x0 = M.colPivHouseholderQr().solve(rhs);
      // The same 3D line X(t) = x0 + t*u in each plane's frame: a + t*u2 (u2 has unit length).
      const Isometry3 ia = A.world_from_plane.inverse(), ib = B.world_from_plane.inverse();
      const Vec2 aa = (ia * x0).head<2>(), ua = (ia.linear() * u).head<2>();
      const Vec2 ab = (ib * x0).head<2>(), ub = (ib.linear() * u).head<2>();
      double a0, a1, b0, b1;
      if (!clipLine(A.polygon, aa, ua, &a0, &a1) || !clipLine(B.polygon, ab, ub, &b0, &b1)) continue;
      double t0 = std::max(a0, b0), t1 = std::min(a1, b1);
      if (t1 - t0 < config.min_length_m) continue;
      double s0, s1, r0, r1;
      if (!supportedRange(A.points2d, aa, ua, config.max_point_distance_m, t0, t1, &s0, &s1)) continue;
      if (!supportedRange(B.points2d, ab, ub, config.max_point_distance_m, t0, t1, &r0, &r1)) continue;
      t0 = std::max({t0, s0, r0});
      t1 = std::min({t1, s1, r1});
      if (t1 - t0 < config.min_length_m) continue;
      out.push_back(Connection{static_cast<int>(i), static_cast<int>(j), x0 + t0 * u, x0 + t1 * u});
    }
  }
  return out;
}

}  // namespace planemap::compiler
