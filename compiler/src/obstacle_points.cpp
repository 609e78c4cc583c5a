// Obstacle points for SetOccupied: the alpha-shape boundaries of vertical planes (CGAL, as
// in the paper) densified along their edges, plus every clutter point.
#include <CGAL/Alpha_shape_2.h>
#include <CGAL/Alpha_shape_face_base_2.h>
#include <CGAL/Alpha_shape_vertex_base_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>

#include "planemap/common/geometry.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Alpha_shape_vertex_base_2<Kernel>;
using Fb = CGAL::Alpha_shape_face_base_2<Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Triangulation = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using AlphaShape = CGAL::Alpha_shape_2<Triangulation>;

}  // namespace

Status obstaclePoints(const AnalysedCloud& cloud, const ClassifiedPlanes& planes, const GridConfig& config,
                      ObstaclePoints* out) {
  *out = ObstaclePoints{};
  for (int i : planes.clutter) out->loose.push_back(cloud.points[static_cast<std::size_t>(i)]);
  const double step = 0.5 * config.resolution_m;
  for (const PlaneCandidate& p : planes.vertical) {
    const Isometry3 T = makePlaneFrame(p.normal, Vec3::UnitZ(), p.centroid);
    const Isometry3 inv = T.inverse();
    std::vector<Kernel::Point_2> pts;
    pts.reserve(p.indices.size());
    for (int i : p.indices) {
      const Vec3 q = inv * cloud.points[static_cast<std::size_t>(i)].cast<double>();
      pts.emplace_back(q.x(), q.y());
    }
    AlphaShape shape(pts.begin(), pts.end(), Kernel::FT(config.alpha_m * config.alpha_m), AlphaShape::REGULARIZED);
    std::size_t edges = 0;
    for (auto e = shape.alpha_shape_edges_begin(); e != shape.alpha_shape_edges_end(); ++e, ++edges) {
      const Kernel::Segment_2 s = shape.segment(*e);
      const Vec2 a(s.source().x(), s.source().y()), b(s.target().x(), s.target().y());
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
      for (int k = 0; k <= n; ++k) {
        const Vec2 q = a + (b - a) * (static_cast<double>(k) / n);
        out->edges.push_back((T * Vec3(q.x(), q.y(), 0.0)).cast<float>());
      }
    }
    if (edges == 0) {  // too sparse for the alpha radius: keep every point
      for (int i : p.indices) out->edges.push_back(cloud.points[static_cast<std::size_t>(i)]);
    }
  }
  return Status::Ok();
}

}  // namespace planemap::compiler
