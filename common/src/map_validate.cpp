// validateMap: the rules of schemas/pmap_v1.md that do not depend on the file. The loader
// runs it on every map it reads, writeMap() and the compiler on every map they write.
#include <cmath>
#include <cstdio>
#include <string>

#include "planemap/common/geometry.hpp"
#include "planemap/common/map.hpp"

namespace planemap {
namespace {

Status fail(StatusCode code, const std::string& what) { return Status(code, what); }

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

bool within(const Vec3& v, double bound) { return v.allFinite() && v.cwiseAbs().maxCoeff() <= bound; }
bool within(const Vec2& v, double bound) { return v.allFinite() && v.cwiseAbs().maxCoeff() <= bound; }

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// The polygon rules: P in [3, limit], finite, distinct neighbours, counter-clockwise with a
/// positive area, every turn to the left (convex; collinear vertices allowed) and one turn
/// around in all (so simple: a convex chain that winds once cannot cross itself).
Status checkPolygon(const Vec2List& poly, const std::string& name, const MapLimits& limits) {
  const std::string ds = name + "/polygon";
  if (poly.size() < 3) return fail(StatusCode::kBadShape, ds + " has fewer than 3 vertices");
  if (static_cast<long>(poly.size()) > limits.max_polygon_vertices) {
    return fail(StatusCode::kOutOfRange, ds + " has " + std::to_string(poly.size()) + " vertices, above the limit of " +
                                             std::to_string(limits.max_polygon_vertices));
  }
  for (std::size_t k = 0; k < poly.size(); ++k) {
    if (!poly[k].allFinite()) return fail(StatusCode::kNonFinite, ds + " has a non-finite vertex (row " + std::to_string(k) + ")");
    if (!within(poly[k], limits.max_abs_coordinate_m)) {
      return fail(StatusCode::kOutOfRange, ds + " row " + std::to_string(k) + " lies beyond " +
                                               num(limits.max_abs_coordinate_m) + " m");
    }
  }
  const std::size_t n = poly.size();
  double extent = 0.0;
  for (std::size_t k = 0; k < n; ++k) extent = std::max(extent, (poly[k] - poly[0]).norm());
  const double eps_len = 1e-9 * std::max(1.0, extent);
  for (std::size_t k = 0; k < n; ++k) {
    if ((poly[(k + 1) % n] - poly[k]).norm() <= eps_len) {
      return fail(StatusCode::kBadShape, ds + " rows " + std::to_string(k) + " and " + std::to_string((k + 1) % n) +
                                             " are the same vertex");
    }
  }
  const double area = signedArea(poly);
  if (!(std::abs(area) > 1e-12 * std::max(1.0, extent * extent))) {
    return fail(StatusCode::kBadShape, ds + " is degenerate (area " + num(area) + " m^2)");
  }
  if (area < 0.0) return fail(StatusCode::kBadShape, ds + " is clockwise (the spec says counter-clockwise)");
  double turning = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 e0 = poly[(k + 1) % n] - poly[k], e1 = poly[(k + 2) % n] - poly[(k + 1) % n];
    const double c = cross(e0, e1);
    if (c < -1e-9 * e0.norm() * e1.norm()) {
      return fail(StatusCode::kBadShape, ds + " is not convex (turns right at row " + std::to_string((k + 1) % n) + ")");
    }
    turning += std::atan2(c, e0.dot(e1));
  }
  if (std::abs(turning - 2.0 * M_PI) > 1e-6) {
    return fail(StatusCode::kBadShape, ds + " is not simple (its boundary turns " + num(turning / (2.0 * M_PI)) +
                                           " times around)");
  }
  return Status::Ok();
}

Status checkPlane(const Plane& p, const std::string& name, const Vec3& up, const MapLimits& limits, long* total_cells) {
  const Mat4 T = p.world_from_plane.matrix();
  if (!T.allFinite()) return fail(StatusCode::kNonFinite, name + "/world_from_plane has a non-finite value");
  const Mat3 R = p.world_from_plane.linear();
  if (!(R.transpose() * R).isApprox(Mat3::Identity(), 1e-6) || R.determinant() < 0.0) {
    return fail(StatusCode::kBadShape, name + "/world_from_plane is not a rigid transform");
  }
  if (std::abs(T(3, 0)) + std::abs(T(3, 1)) + std::abs(T(3, 2)) + std::abs(T(3, 3) - 1.0) > 1e-9) {
    return fail(StatusCode::kBadShape, name + "/world_from_plane: last row is not [0 0 0 1]");
  }
  if (!within(Vec3(p.world_from_plane.translation()), limits.max_abs_coordinate_m)) {
    return fail(StatusCode::kOutOfRange, name + "/world_from_plane: origin lies beyond " + num(limits.max_abs_coordinate_m) + " m");
  }
  if (!std::isfinite(p.inclination_rad) || p.inclination_rad < 0.0 || p.inclination_rad > M_PI / 2 + 1e-9) {
    return fail(StatusCode::kOutOfRange, name + ":inclination_rad is not in [0, pi/2]");
  }
  const double from_normal = std::acos(std::min(1.0, std::abs(p.normal().dot(up))));
  if (std::abs(from_normal - p.inclination_rad) > limits.inclination_tolerance_rad) {
    return fail(StatusCode::kOutOfRange, name + ":inclination_rad is " + num(p.inclination_rad) +
                                             " but the plane's normal is " + num(from_normal) + " rad from up (tolerance " +
                                             num(limits.inclination_tolerance_rad) + ")");
  }
  Status s = checkPolygon(p.polygon, name, limits);
  if (!s.ok()) return s;
  const PlaneGrid& g = p.grid;
  if (!(std::isfinite(g.resolution_m) && g.resolution_m >= limits.min_resolution_m &&
        g.resolution_m <= limits.max_resolution_m)) {
    return fail(StatusCode::kOutOfRange, name + ":resolution_m is " + num(g.resolution_m) + ", outside [" +
                                             num(limits.min_resolution_m) + ", " + num(limits.max_resolution_m) + "] m");
  }
  if (g.rows <= 0 || g.cols <= 0) return fail(StatusCode::kBadShape, name + ": grid rows and cols must be > 0");
  const long cells = static_cast<long>(g.rows) * static_cast<long>(g.cols);
  if (cells > limits.max_cells_per_plane) {
    return fail(StatusCode::kOutOfRange, name + ": rows x cols = " + std::to_string(cells) +
                                             " cells, above the limit of " + std::to_string(limits.max_cells_per_plane));
  }
  *total_cells += cells;
  if (*total_cells > limits.max_total_cells) {
    return fail(StatusCode::kOutOfRange, name + ": the planes up to here hold " + std::to_string(*total_cells) +
                                             " cells, above the limit of " + std::to_string(limits.max_total_cells));
  }
  if (!g.origin_m.allFinite()) return fail(StatusCode::kNonFinite, name + "/grid_origin is not finite");
  if (!within(g.origin_m, limits.max_abs_coordinate_m)) {
    return fail(StatusCode::kOutOfRange, name + "/grid_origin lies beyond " + num(limits.max_abs_coordinate_m) + " m");
  }
  if (g.states.size() != g.size()) return fail(StatusCode::kBadShape, name + "/states is not rows x cols");
  if (g.esdf_m.size() != g.size()) return fail(StatusCode::kBadShape, name + "/esdf is not rows x cols");
  for (std::uint8_t st : g.states) {
    if (st >= kNumCellStates) {
      return fail(StatusCode::kOutOfRange, name + "/states has value " + std::to_string(st) + " (valid: 0..5)");
    }
  }
  // No distance in the grid exceeds its diagonal (the compiler caps a grid without obstacles
  // there); float rounding and one cell of slack on top.
  const double cap = std::hypot(g.rows, g.cols) * g.resolution_m * (1.0 + 1e-5) + g.resolution_m;
  for (std::size_t k = 0; k < g.esdf_m.size(); ++k) {
    const float d = g.esdf_m[k];
    if (!std::isfinite(d)) return fail(StatusCode::kNonFinite, name + "/esdf has a non-finite value");
    if (std::abs(d) > cap) {
      return fail(StatusCode::kOutOfRange, name + "/esdf cell " + std::to_string(k) + " is " + num(d) +
                                               " m, beyond the grid's diagonal of " + num(cap) + " m");
    }
  }
  return Status::Ok();
}

}  // namespace

Status validateMap(const Map& map, const MapLimits& limits) {
  if (!map.meta.up.allFinite() || std::abs(map.meta.up.norm() - 1.0) > 1e-6) {
    return fail(StatusCode::kOutOfRange, "/:up is not a unit vector");
  }
  // One digest a line in /:input_sha256: an empty one or one holding a line break or a NUL
  // would not read back as written (and the content hash would not match).
  for (std::size_t i = 0; i < map.meta.input_sha256.size(); ++i) {
    const std::string& s = map.meta.input_sha256[i];
    if (s.empty() || s.find_first_of(std::string("\n\0", 2)) != std::string::npos) {
      return fail(StatusCode::kBadFormat, "/:input_sha256 entry " + std::to_string(i) +
                                              " is empty or holds a line break or NUL (one digest a line)");
    }
  }
  auto tooMany = [](const std::string& what, std::size_t n, long limit) {
    return fail(StatusCode::kOutOfRange, what + " has " + std::to_string(n) + " rows, above the limit of " + std::to_string(limit));
  };
  if (static_cast<long>(map.planes.size()) > limits.max_planes) return tooMany("/planes", map.planes.size(), limits.max_planes);
  if (static_cast<long>(map.connections.size()) > limits.max_connections) {
    return tooMany("/connections/planes", map.connections.size(), limits.max_connections);
  }
  if (static_cast<long>(map.vertices.size()) > limits.max_vertices) {
    return tooMany("/graph/vertex_positions", map.vertices.size(), limits.max_vertices);
  }
  if (static_cast<long>(map.edges.size()) > limits.max_edges) return tooMany("/graph/edge_plane", map.edges.size(), limits.max_edges);
  const int num_planes = static_cast<int>(map.planes.size());
  long total_cells = 0;
  for (int i = 0; i < num_planes; ++i) {
    char group[32];
    std::snprintf(group, sizeof(group), "/planes/%06d", i);
    const Status s = checkPlane(map.planes[static_cast<std::size_t>(i)], group, map.meta.up, limits, &total_cells);
    if (!s.ok()) return s;
  }
  for (std::size_t i = 0; i < map.connections.size(); ++i) {
    const Connection& c = map.connections[i];
    const std::string row = " row " + std::to_string(i);
    if (c.plane_a < 0 || c.plane_a >= num_planes || c.plane_b < 0 || c.plane_b >= num_planes) {
      return fail(StatusCode::kOutOfRange, "/connections/planes" + row + " names a plane outside 0.." + std::to_string(num_planes - 1));
    }
    if (c.plane_a == c.plane_b) return fail(StatusCode::kOutOfRange, "/connections/planes" + row + " joins a plane to itself");
    if (!c.endpoint0.allFinite() || !c.endpoint1.allFinite()) {
      return fail(StatusCode::kNonFinite, "/connections/endpoints" + row + " is not finite");
    }
    if (!within(c.endpoint0, limits.max_abs_coordinate_m) || !within(c.endpoint1, limits.max_abs_coordinate_m)) {
      return fail(StatusCode::kOutOfRange, "/connections/endpoints" + row + " lies beyond " + num(limits.max_abs_coordinate_m) + " m");
    }
    if (static_cast<int>(c.status) >= kNumJoinStatuses) {
      return fail(StatusCode::kOutOfRange, "/connections/status" + row + " is not a known status");
    }
  }
  const int num_connections = static_cast<int>(map.connections.size());
  for (std::size_t i = 0; i < map.vertices.size(); ++i) {
    const GraphVertex& v = map.vertices[i];
    const std::string row = " row " + std::to_string(i);
    if (v.connection < 0 || v.connection >= num_connections) {
      return fail(StatusCode::kOutOfRange, "/graph/vertex_connection" + row + " names a connection outside the table");
    }
    if (!v.position.allFinite()) return fail(StatusCode::kNonFinite, "/graph/vertex_positions" + row + " is not finite");
    const Connection& c = map.connections[static_cast<std::size_t>(v.connection)];
    const double off = distanceToSegment(v.position, c.endpoint0, c.endpoint1);
    if (!(off <= limits.vertex_off_line_tolerance_m)) {
      return fail(StatusCode::kOutOfRange, "/graph/vertex_positions" + row + " lies " + num(off) +
                                               " m off its connection line " + std::to_string(v.connection) +
                                               " (tolerance " + num(limits.vertex_off_line_tolerance_m) + " m)");
    }
  }
  const int num_vertices = static_cast<int>(map.vertices.size());
  for (std::size_t i = 0; i < map.edges.size(); ++i) {
    const GraphEdge& e = map.edges[i];
    const std::string row = " row " + std::to_string(i);
    if (e.vertex_a < 0 || e.vertex_a >= num_vertices || e.vertex_b < 0 || e.vertex_b >= num_vertices) {
      return fail(StatusCode::kOutOfRange, "/graph/edge_vertices" + row + " names a vertex outside the table");
    }
    if (e.plane < 0 || e.plane >= num_planes) {
      return fail(StatusCode::kOutOfRange, "/graph/edge_plane" + row + " names a plane outside the table");
    }
    if (!std::isfinite(e.cost_m) || e.cost_m < 0.0) {
      return fail(StatusCode::kNonFinite, "/graph/edge_cost" + row + " is not a finite cost >= 0");
    }
  }
  return Status::Ok();
}

}  // namespace planemap
