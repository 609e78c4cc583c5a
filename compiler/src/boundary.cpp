// Stage 4 (CalConvex): each traversable plane in its own frame, its points projected into
// it, and its convex boundary (CGAL) pushed outward to cover points misclassified near edges.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>

#include <cmath>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_2;

/// Offsets a convex counter-clockwise polygon outward by e, with mitred corners (bevelled
/// where the mitre would reach past 2e).
Vec2List expandConvex(const Vec2List& poly, double e) {
  const std::size_t n = poly.size();
  Vec2List out;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& prev = poly[(i + n - 1) % n];
    const Vec2& cur = poly[i];
    const Vec2& next = poly[(i + 1) % n];
    const Vec2 d0 = (cur - prev).normalized(), d1 = (next - cur).normalized();
    const Vec2 n0(d0.y(), -d0.x()), n1(d1.y(), -d1.x());  // outward normals of a CCW polygon
    const Vec2 bis = n0 + n1;
    const double c = bis.norm();
    if (c < 1e-9) {
      out.push_back(cur + e * n0);
      continue;
    }
    const double len = 2.0 * e / c;  // e / cos(half the turn); at most 2e up to a 120 deg turn
    if (len <= 2.0 * e) {
      out.push_back(cur + bis / c * len);
    } else {
      out.push_back(cur + e * n0);
      out.push_back(cur + e * n1);
    }
  }
  return out;
}

}  // namespace

Status computeBoundaries(const AnalysedCloud& cloud, const std::vector<PlaneCandidate>& planes,
                         const BoundaryConfig& config, std::vector<PlaneGeometry>* out) {
  out->clear();
  for (const PlaneCandidate& p : planes) {
    PlaneGeometry g;
    g.kind = p.kind;
    g.inclination_rad = p.inclination_rad;
    const Vec3 ascent = ascentDirection(p.normal);
    const bool level = p.kind == PlaneKind::kFloor || ascent.isZero();
    g.world_from_plane = makePlaneFrame(p.normal, level ? Vec3::UnitX() : ascent, p.centroid);
    const Isometry3 inv = g.world_from_plane.inverse();
    std::vector<CgalPoint> pts;
    pts.reserve(p.indices.size());
    g.points2d.reserve(p.indices.size());
    for (int i : p.indices) {
      const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
      g.points2d.emplace_back(q.x(), q.y());
      pts.emplace_back(q.x(), q.y());
    }
    std::vector<CgalPoint> hull;
    CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));  // counter-clockwise
    if (hull.size() < 3) {
      return Status(StatusCode::kInternal, "boundary: a plane's points are collinear");
    }
    Vec2List poly;
    for (const CgalPoint& c : hull) poly.emplace_back(c.x(), c.y());
    g.polygon = expandConvex(poly, config.expansion_m);
    out->push_back(std::move(g));
  }
  return Status::Ok();
}

}  // namespace planemap::compiler
