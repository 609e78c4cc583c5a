// Stage 5 (Adjacent, CalConnect): connection lines where two planes' boundaries intersect,
// trimmed to where both planes have points near the line.
#include <algorithm>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>
#include <iterator>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"
#include "plane_fit.hpp"

namespace planemap::compiler {
namespace {

using CgalPoint = CGAL::Exact_predicates_inexact_constructions_kernel::Point_2;

/// A line endpoint this close to a polygon's outline lies on it [m].
constexpr double kOnOutlineM = 1e-6;

/// Clips the 2D line p(t) = a + t*u against a convex CCW polygon grown outward by `grow`
/// (every edge pushed out by it); false if it misses.
bool clipLine(const Vec2List& poly, const Vec2& a, const Vec2& u, double grow, double* t0, double* t1) {
  double lo = -1e300, hi = 1e300;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = poly[i];
    const Vec2 e = poly[(i + 1) % n] - p;
    const Vec2 inward(-e.y(), e.x());  // left of a CCW edge is inside
    const double num = inward.dot(a - p) + grow * inward.norm(), den = inward.dot(u);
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

/// Height of the plane at world (x, y).
double planeHeightAt(const PlaneGeometry& P, const Vec2& xy) {
  const Vec3 n = P.world_from_plane.linear().col(2);
  const Vec3 o = P.world_from_plane.translation();
  return o.z() - (n.x() * (xy.x() - o.x()) + n.y() * (xy.y() - o.y())) / n.z();
}

/// A plane's points in world coordinates, their bounding box, and a hash of them on cells of
/// the seam distance (built once per plane, used by every pair it takes part in).
struct WorldPoints {
  std::vector<Vec3> points;
  Eigen::AlignedBox3d box;
  std::unordered_map<std::int64_t, std::vector<int>> cells;
};

Eigen::Vector3i seamCell(const Vec3& p, double cell_m) {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cell_m)), static_cast<int>(std::floor(p.y() / cell_m)),
                         static_cast<int>(std::floor(p.z() / cell_m)));
}

WorldPoints worldPoints(const PlaneGeometry& P, double cell_m) {
  WorldPoints w;
  w.points.reserve(P.points2d.size());
  for (const Vec2& p : P.points2d) {
    w.points.push_back(P.world_from_plane * Vec3(p.x(), p.y(), 0.0));
    w.box.extend(w.points.back());
    const Eigen::Vector3i c = seamCell(w.points.back(), cell_m);
    w.cells[detail::cellKey(c.x(), c.y(), c.z())].push_back(static_cast<int>(w.points.size()) - 1);
  }
  return w;
}

/// The xy of the points of `from` within `dist` (3D) of a point of `to`, appended to `out`.
void pointsNear(const WorldPoints& from, const WorldPoints& to, double dist, std::vector<Vec2>* out) {
  for (const Vec3& p : from.points) {
    const Eigen::Vector3i c = seamCell(p, dist);
    bool hit = false;
    for (int d = 0; d < 27 && !hit; ++d) {
      const auto it = to.cells.find(detail::cellKey(c.x() + d % 3 - 1, c.y() + (d / 3) % 3 - 1, c.z() + d / 9 - 1));
      if (it == to.cells.end()) continue;
      for (int j : it->second) {
        if ((to.points[static_cast<std::size_t>(j)] - p).norm() <= dist) {
          hit = true;
          break;
        }
      }
    }
    if (hit) out->push_back(p.head<2>());
  }
}

/// Two planes that meet without a crease (neighbouring pieces of a curved ramp, a shallow ramp
/// and its landing) join along their seam: where their points come within
/// max_point_distance_m of each other, if the seam is elongated and the two planes agree in
/// height at its middle. The line runs along the seam, at the mean of the two planes' heights.
bool seamConnection(const PlaneGeometry& A, const PlaneGeometry& B, const WorldPoints& world_a,
                    const WorldPoints& world_b, const ConnectConfig& config, Vec3* e0, Vec3* e1) {
  const double c = config.max_point_distance_m;
  if (world_a.points.empty() || world_b.points.empty()) return false;
  Eigen::AlignedBox3d ba = world_a.box;
  ba.min().array() -= c;
  ba.max().array() += c;
  if (!ba.intersects(world_b.box)) return false;
  std::vector<Vec2> seam;
  pointsNear(world_a, world_b, c, &seam);
  const std::size_t from_a = seam.size();
  pointsNear(world_b, world_a, c, &seam);
  if (from_a < 3 || seam.size() - from_a < 3) return false;
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : seam) mean += p;
  mean /= static_cast<double>(seam.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Vec2& p : seam) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  if (eig.eigenvalues()[1] < 4.0 * eig.eigenvalues()[0]) return false;  // a blob, not a seam
  const Vec2 u = eig.eigenvectors().col(1);
  double lo = 1e300, hi = -1e300;
  for (const Vec2& p : seam) {
    lo = std::min(lo, u.dot(p - mean));
    hi = std::max(hi, u.dot(p - mean));
  }
  if (hi - lo < config.min_length_m) return false;
  // The planes agree in the middle of the seam; towards its ends a curved ramp's pieces part
  // (each is level across its own ascent, the ramp across the seam).
  if (std::abs(planeHeightAt(A, mean) - planeHeightAt(B, mean)) > config.seam_height_tol_m) return false;
  auto lift = [&](double t) {
    const Vec2 xy = mean + t * u;
    return Vec3(xy.x(), xy.y(), 0.5 * (planeHeightAt(A, xy) + planeHeightAt(B, xy)));
  };
  *e0 = lift(lo);
  *e1 = lift(hi);
  return true;
}

/// Two planes meeting in a crease: their intersection line, clipped to both polygons and to
/// where both have points near it.
bool creaseConnection(const PlaneGeometry& A, const PlaneGeometry& B, const ConnectConfig& config, Vec3* e0, Vec3* e1) {
  const Vec3 na = A.world_from_plane.linear().col(2), nb = B.world_from_plane.linear().col(2);
  Vec3 u = na.cross(nb);
  if (u.norm() < std::sin(config.min_angle_deg * M_PI / 180.0)) return false;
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
  // A flight's plane runs through the middle of its risers and its points end at its outermost
  // tread, so its top and foot lines (at the floor's edge, half a tread out) may lie beyond its
  // polygon by up to stair_reach_m.
  const double grow_a = A.kind == PlaneKind::kStair ? config.stair_reach_m : 0.0;
  const double grow_b = B.kind == PlaneKind::kStair ? config.stair_reach_m : 0.0;
  double a0, a1, b0, b1;
  if (!clipLine(A.polygon, aa, ua, grow_a, &a0, &a1) || !clipLine(B.polygon, ab, ub, grow_b, &b0, &b1)) return false;
  double t0 = std::max(a0, b0), t1 = std::min(a1, b1);
  if (t1 - t0 < config.min_length_m) return false;
  double s0, s1, r0, r1;
  // The stair's own points must still lie within max_point_distance_m of the line: its polygon
  // is their hull pushed out by the boundary stage's expansion_m, so the reach that counts is
  // at most max_point_distance_m - expansion_m (0.10 m at the defaults). Letting its points lie
  // stair_reach_m farther too joined one more line on seeds 1-20 of the sweep but left random
  // building 2's yard_to_s2 1.03 % inside d_s after the optimisation (a named failure, not ok).
  if (!supportedRange(A.points2d, aa, ua, config.max_point_distance_m, t0, t1, &s0, &s1)) return false;
  if (!supportedRange(B.points2d, ab, ub, config.max_point_distance_m, t0, t1, &r0, &r1)) return false;
  t0 = std::max({t0, s0, r0});
  t1 = std::min({t1, s1, r1});
  if (t1 - t0 < config.min_length_m) return false;
  *e0 = x0 + t0 * u;
  *e1 = x0 + t1 * u;
  return true;
}

}  // namespace

void reachConnectionLines(const std::vector<Connection>& connections, std::vector<PlaneGeometry>* planes) {
  for (const Connection& c : connections) {
    for (const int k : {c.plane_a, c.plane_b}) {
      PlaneGeometry& P = (*planes)[static_cast<std::size_t>(k)];
      if (P.kind != PlaneKind::kStair) continue;
      const Isometry3 plane_from_world = P.world_from_plane.inverse();
      std::vector<CgalPoint> pts;
      for (const Vec2& v : P.polygon) pts.emplace_back(v.x(), v.y());
      bool outside = false;
      for (const Vec3& e : {c.endpoint0, c.endpoint1}) {
        const Vec2 q = (plane_from_world * e).head<2>();
        // On the polygon's outline within round-off counts as inside (a hull vertex a hair
        // from an existing one would make a degenerate edge).
        double to_outline = 1e300;
        for (std::size_t v = 0; v < P.polygon.size(); ++v) {
          to_outline = std::min(to_outline, distanceToSegment(q, P.polygon[v], P.polygon[(v + 1) % P.polygon.size()]));
        }
        if (!pointInPolygon(P.polygon, q) && to_outline > kOnOutlineM) {
          outside = true;
          pts.emplace_back(q.x(), q.y());
        }
      }
      if (!outside) continue;
      std::vector<CgalPoint> hull;
      CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));  // counter-clockwise
      if (hull.size() < 3) continue;
      P.polygon.clear();
      for (const CgalPoint& h : hull) P.polygon.emplace_back(h.x(), h.y());
    }
  }
}

std::vector<Connection> connectPlanes(const std::vector<PlaneGeometry>& planes, const ConnectConfig& config) {
  std::vector<Connection> out;
  // Seams join two planes that are not stairs, one of them inclined: only such planes get
  // their world points and hash.
  const double level = std::cos(config.seam_min_inclination_deg * M_PI / 180.0);
  auto inclined = [&](const PlaneGeometry& p) { return p.world_from_plane.linear()(2, 2) < level; };
  const bool any_inclined = std::any_of(planes.begin(), planes.end(), [&](const PlaneGeometry& p) {
    return p.kind != PlaneKind::kStair && inclined(p);
  });
  std::vector<WorldPoints> world(planes.size());
  for (std::size_t i = 0; i < planes.size() && any_inclined; ++i) {
    if (planes[i].kind != PlaneKind::kStair) world[i] = worldPoints(planes[i], config.max_point_distance_m);
  }
  for (std::size_t i = 0; i < planes.size(); ++i) {
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      const PlaneGeometry& A = planes[i];
      const PlaneGeometry& B = planes[j];
      Vec3 e0, e1, s0, s1;
      // Two flights meet in a crease only as pieces of one flight (ascents within
      // max_stair_turn_deg): flights at an angle, or turning back on a half landing, are joined
      // through their landing, where the robot turns.
      if (A.kind == PlaneKind::kStair && B.kind == PlaneKind::kStair &&
          A.world_from_plane.linear().col(0).dot(B.world_from_plane.linear().col(0)) < std::cos(config.max_stair_turn_deg * M_PI / 180.0)) {
        continue;
      }
      const bool crease = creaseConnection(A, B, config, &e0, &e1);
      // Planes that do not meet in a crease, at least one of them inclined (neighbouring pieces
      // of a curved ramp cross each other along the ramp, not across it; a shallow ramp meets
      // a landing at an angle too small for a stable intersection), may join along their seam;
      // so may two inclined planes whose crease is clipped to a stub less than half the
      // seam's length (the crease of two pieces of a curved ramp crosses the seam). A level
      // plane meets an inclined one along the latter's contour, which is their crease: there the
      // seam, which runs round a shallow ramp's foot and up its sides as far as the ramp stays
      // within max_point_distance_m of the floor, is no better line (random building 57: a 4.6
      // deg ramp's 1.1 m foot line against a 5.3 m seam up its sides). Never a stair, which is
      // entered over its foot or top line.
      const bool seam_allowed =
          A.kind != PlaneKind::kStair && B.kind != PlaneKind::kStair && (inclined(A) || inclined(B));
      if (seam_allowed && seamConnection(A, B, world[i], world[j], config, &s0, &s1) &&
          (!crease || (inclined(A) && inclined(B) && (e1 - e0).norm() < 0.5 * (s1 - s0).norm()))) {
        out.push_back(Connection{static_cast<int>(i), static_cast<int>(j), s0, s1});
      } else if (crease) {
        out.push_back(Connection{static_cast<int>(i), static_cast<int>(j), e0, e1});
      }
    }
  }
  return out;
}

}  // namespace planemap::compiler
