#include "planemap/runtime/drivable_path.hpp"

#include <algorithm>
#include <cmath>

#include "planemap/runtime/esdf_lookup.hpp"

namespace planemap::runtime {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

/// Least ESDF along the segment a → b, sampled at most `step` apart (both ends included).
double leastAlong(const PlaneGrid& g, const Vec2& a, const Vec2& b, double step) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  double least = esdfBilinear(g, a);
  for (int i = 1; i <= n; ++i) least = std::min(least, esdfBilinear(g, a + (b - a) * (static_cast<double>(i) / n)));
  return least;
}

/// An arc of radius r tangent to the edges into and out of a corner.
struct Corner {
  Vec2 enter = Vec2::Zero(), leave = Vec2::Zero(), centre = Vec2::Zero();
  double radius = 0.0;  // 0: a sharp corner at `enter` (= leave)
  double turn = 0.0;    // signed heading change [rad]
};

Corner roundCorner(const Vec2& a, const Vec2& v, const Vec2& b, double room_in, double room_out, double r) {
  Corner c;
  const Vec2 din = (v - a).normalized(), dout = (b - v).normalized();
  c.turn = std::atan2(din.x() * dout.y() - din.y() * dout.x(), din.dot(dout));
  c.enter = c.leave = v;
  const double half = 0.5 * std::abs(c.turn);
  if (half < 1e-9 || r <= 0.0) return c;
  const double t = std::min(r * std::tan(half), std::min(room_in, room_out));
  c.radius = t / std::tan(half);
  c.enter = v - t * din;
  c.leave = v + t * dout;
  const Vec2 normal = c.turn > 0 ? Vec2(-din.y(), din.x()) : Vec2(din.y(), -din.x());  // towards the centre
  c.centre = c.enter + c.radius * normal;
  return c;
}

/// Least ESDF along a corner's arc.
double leastOnArc(const PlaneGrid& g, const Corner& c, double step) {
  if (c.radius <= 0.0) return esdfBilinear(g, c.enter);
  const Vec2 r0 = c.enter - c.centre;
  const int n = std::max(2, static_cast<int>(std::ceil(std::abs(c.turn) * c.radius / step)));
  double least = 1e300;
  for (int i = 0; i <= n; ++i) {
    const double a = c.turn * i / n, ca = std::cos(a), sa = std::sin(a);
    least = std::min(least, esdfBilinear(g, c.centre + Vec2(ca * r0.x() - sa * r0.y(), sa * r0.x() + ca * r0.y())));
  }
  return least;
}

}  // namespace

std::vector<PathSample> drivablePath(const PlaneGrid& grid, const Vec2List& polyline, const DrivablePathConfig& config,
                                     const std::vector<bool>& fixed) {
  Vec2List pts;
  std::vector<bool> keep;
  for (std::size_t i = 0; i < polyline.size(); ++i) {
    const bool f = i < fixed.size() && fixed[i];
    if (pts.empty() || (polyline[i] - pts.back()).norm() > 1e-9) pts.push_back(polyline[i]), keep.push_back(f);
    else if (f) keep.back() = true;
  }
  std::vector<PathSample> out;
  if (pts.empty()) return out;
  const double probe = 0.5 * grid.resolution_m;
  const int n = static_cast<int>(pts.size());
  std::vector<double> clearance(pts.size());
  for (int i = 0; i < n; ++i) clearance[u(i)] = esdfBilinear(grid, pts[u(i)]);
  // Pull tight: from each kept vertex the farthest vertex (exponential, then binary search) the
  // straight line to which keeps min(target, the polyline's least clearance in between).
  auto needed = [&](int i, int j) {
    double least = config.clearance_m;
    for (int m = i; m <= j; ++m) least = std::min(least, clearance[u(m)]);
    return least - 1e-3;
  };
  auto straight = [&](int i, int j) { return leastAlong(grid, pts[u(i)], pts[u(j)], probe) >= needed(i, j); };
  std::vector<int> kept = {0};
  for (int i = 0; i < n - 1;) {
    int last = i + 1;  // no shortcut passes a fixed point
    while (last < n - 1 && !keep[u(last)]) ++last;
    int good = i + 1, bad = last + 1;  // the next vertex is always reachable; last + 1: nothing failed yet
    for (int step = 1; good < last; step *= 2) {
      const int j = std::min(good + step, last);
      if (!straight(i, j)) {
        bad = j;
        break;
      }
      good = j;
    }
    while (bad - good > 1 && bad <= last) {
      const int mid = (good + bad) / 2;
      if (straight(i, mid)) good = mid;
      else bad = mid;
    }
    kept.push_back(good);
    i = good;
  }
  // Round the corners: the largest arc within half of each adjacent edge (all of an edge to an
  // end point) that keeps the clearance the corner had, halved until it does.
  const int K = static_cast<int>(kept.size());
  std::vector<Corner> corners(u(K));
  for (int k = 1; k + 1 < K; ++k) {
    const Vec2 &a = pts[u(kept[u(k - 1)])], &v = pts[u(kept[u(k)])], &b = pts[u(kept[u(k + 1)])];
    const double room_in = (v - a).norm() * (k == 1 ? 1.0 : 0.5);
    const double room_out = (b - v).norm() * (k + 2 == K ? 1.0 : 0.5);
    const double need = std::min(config.clearance_m, clearance[u(kept[u(k)])]) - 1e-3;
    Corner c;
    for (double r = config.max_radius_m; r >= config.min_radius_m; r *= 0.5) {
      c = roundCorner(a, v, b, room_in, room_out, r);
      if (c.radius <= 0.0 || leastOnArc(grid, c, probe) >= need) break;
      c = roundCorner(a, v, b, room_in, room_out, 0.0);
    }
    corners[u(k)] = c;
  }
  // Samples: each straight piece, then each arc (or the sharp corner's heading jump).
  double heading = 0.0, s = 0.0;
  auto emitLine = [&](const Vec2& a, const Vec2& b) {
    const double len = (b - a).norm();
    if (len <= 1e-12) return;
    const double h = std::atan2(b.y() - a.y(), b.x() - a.x());
    heading += std::remainder(h - heading, 2.0 * M_PI);
    out.back().heading = heading;
    out.back().curvature = 0.0;
    out.back().piece_start = true;
    const int m = std::max(1, static_cast<int>(std::ceil(len / config.sample_step_m)));
    const double s0 = s;
    for (int i = 1; i <= m; ++i) out.push_back({a + (b - a) * (static_cast<double>(i) / m), s0 + len * i / m, heading, 0.0, false});
    s = s0 + len;
  };
  auto emitArc = [&](const Corner& c) {
    if (c.radius <= 0.0) return;  // a sharp corner: the next line's heading jumps
    const Vec2 r0 = c.enter - c.centre;
    const double len = std::abs(c.turn) * c.radius, kappa = (c.turn > 0 ? 1.0 : -1.0) / c.radius;
    const int m = std::max(2, static_cast<int>(std::ceil(len / config.sample_step_m)));
    const double s0 = s, h0 = heading;
    out.back().curvature = kappa;
    out.back().piece_start = true;
    for (int i = 1; i <= m; ++i) {
      const double a = c.turn * i / m, ca = std::cos(a), sa = std::sin(a);
      out.push_back({c.centre + Vec2(ca * r0.x() - sa * r0.y(), sa * r0.x() + ca * r0.y()), s0 + len * i / m, h0 + a, kappa, false});
    }
    heading = h0 + c.turn;
    s = s0 + len;
  };
  if (K == 1) {
    out.push_back({pts.front(), 0.0, 0.0, 0.0, true});
    return out;
  }
  const Vec2 first_edge = pts[u(kept[1])] - pts.front();
  heading = std::atan2(first_edge.y(), first_edge.x());
  out.push_back({pts.front(), 0.0, heading, 0.0, true});
  Vec2 from = pts.front();
  for (int k = 1; k < K; ++k) {
    const Corner& c = corners[u(k)];
    const Vec2 to = k + 1 < K ? c.enter : pts[u(kept[u(k)])];
    emitLine(from, to);
    if (k + 1 < K) emitArc(c);
    from = k + 1 < K ? c.leave : to;
  }
  out.back().curvature = 0.0;
  out.back().piece_start = true;
  return out;
}

PathSample sampleAt(const std::vector<PathSample>& path, double s) {
  if (path.size() == 1 || s <= path.front().s) return path.front();
  if (s >= path.back().s) return path.back();
  const auto it = std::upper_bound(path.begin(), path.end(), s, [](double v, const PathSample& p) { return v < p.s; });
  const PathSample &b = *it, &a = *(it - 1);
  const double f = b.s > a.s ? (s - a.s) / (b.s - a.s) : 0.0;
  PathSample r = f < 0.5 ? a : b;
  r.xy = a.xy + f * (b.xy - a.xy);
  r.s = s;
  r.heading = a.heading + f * (b.heading - a.heading);
  return r;
}

}  // namespace planemap::runtime
