#include "planemap/common/map.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace planemap {

const char* toString(PlaneKind kind) {
  switch (kind) {
    case PlaneKind::kFloor: return "floor";
    case PlaneKind::kRamp: return "ramp";
    case PlaneKind::kStair: return "stair";
  }
  return "unknown";
}

bool parsePlaneKind(const std::string& text, PlaneKind* kind) {
  if (text == "floor") *kind = PlaneKind::kFloor;
  else if (text == "ramp") *kind = PlaneKind::kRamp;
  else if (text == "stair") *kind = PlaneKind::kStair;
  else return false;
  return true;
}

const char* toString(JoinStatus status) {
  switch (status) {
    case JoinStatus::kJoined: return "joined";
    case JoinStatus::kTooSteep: return "too steep";
    case JoinStatus::kBlocked: return "line blocked";
    case JoinStatus::kTooNarrow: return "robot does not fit";
    case JoinStatus::kPlanesPart: return "planes part";
  }
  return "?";
}

const char* toString(CellState state) {
  switch (state) {
    case CellState::kUnknown: return "unknown";
    case CellState::kSafe: return "safe";
    case CellState::kInterline: return "interline";
    case CellState::kOverlap: return "overlap";
    case CellState::kBoundary: return "boundary";
    case CellState::kOccupied: return "occupied";
  }
  return "invalid";
}

bool PlaneGrid::cellOf(const Vec2& p, int* row, int* col) const {
  const double fc = std::floor((p.x() - origin_m.x()) / resolution_m);
  const double fr = std::floor((p.y() - origin_m.y()) / resolution_m);
  if (!(fc >= 0 && fr >= 0 && fc < cols && fr < rows)) return false;
  *col = static_cast<int>(fc);
  *row = static_cast<int>(fr);
  return true;
}

namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

Status fail(StatusCode code, const std::string& what) { return Status(code, what); }

}  // namespace

Status validateMap(const Map& map) {
  if (!map.meta.up.allFinite() || std::abs(map.meta.up.norm() - 1.0) > 1e-6) {
    return fail(StatusCode::kOutOfRange, "/:up is not a unit vector");
  }
  const int num_planes = static_cast<int>(map.planes.size());
  for (int i = 0; i < num_planes; ++i) {
    const Plane& p = map.planes[static_cast<std::size_t>(i)];
    char group[32];
    std::snprintf(group, sizeof(group), "/planes/%06d", i);
    const std::string name = group;
    const Mat4 T = p.world_from_plane.matrix();
    if (!T.allFinite()) return fail(StatusCode::kNonFinite, name + "/world_from_plane has a non-finite value");
    const Mat3 R = p.world_from_plane.linear();
    if (!(R.transpose() * R).isApprox(Mat3::Identity(), 1e-6) || R.determinant() < 0.0) {
      return fail(StatusCode::kBadShape, name + "/world_from_plane is not a rigid transform");
    }
    if (std::abs(T(3, 0)) + std::abs(T(3, 1)) + std::abs(T(3, 2)) + std::abs(T(3, 3) - 1.0) > 1e-9) {
      return fail(StatusCode::kBadShape, name + "/world_from_plane: last row is not [0 0 0 1]");
    }
    if (!std::isfinite(p.inclination_rad) || p.inclination_rad < 0.0 || p.inclination_rad > M_PI / 2 + 1e-9) {
      return fail(StatusCode::kOutOfRange, name + ":inclination_rad is not in [0, pi/2]");
    }
    if (p.polygon.size() < 3) return fail(StatusCode::kBadShape, name + "/polygon has fewer than 3 vertices");
    for (const Vec2& v : p.polygon) {
      if (!v.allFinite()) return fail(StatusCode::kNonFinite, name + "/polygon has a non-finite vertex");
    }
    const PlaneGrid& g = p.grid;
    if (!(std::isfinite(g.resolution_m) && g.resolution_m > 0.0)) {
      return fail(StatusCode::kOutOfRange, name + ":resolution_m must be finite and > 0");
    }
    if (g.rows <= 0 || g.cols <= 0) return fail(StatusCode::kBadShape, name + ": grid rows and cols must be > 0");
    if (!g.origin_m.allFinite()) return fail(StatusCode::kNonFinite, name + "/grid_origin is not finite");
    if (g.states.size() != g.size()) return fail(StatusCode::kBadShape, name + "/states is not rows x cols");
    if (g.esdf_m.size() != g.size()) return fail(StatusCode::kBadShape, name + "/esdf is not rows x cols");
    for (std::uint8_t s : g.states) {
      if (s >= kNumCellStates) {
        return fail(StatusCode::kOutOfRange, name + "/states has value " + std::to_string(s) + " (valid: 0..5)");
      }
    }
    for (float d : g.esdf_m) {
      if (!std::isfinite(d)) return fail(StatusCode::kNonFinite, name + "/esdf has a non-finite value");
    }
  }
  for (std::size_t i = 0; i < map.connections.size(); ++i) {
    const Connection& c = map.connections[i];
    const std::string name = "/connections row " + std::to_string(i);
    if (c.plane_a < 0 || c.plane_a >= num_planes || c.plane_b < 0 || c.plane_b >= num_planes) {
      return fail(StatusCode::kOutOfRange, "/connections/planes row " + std::to_string(i) +
                                               " names a plane outside 0.." + std::to_string(num_planes - 1));
    }
    if (c.plane_a == c.plane_b) return fail(StatusCode::kOutOfRange, name + " joins a plane to itself");
    if (!finite(c.endpoint0) || !finite(c.endpoint1)) {
      return fail(StatusCode::kNonFinite, "/connections/endpoints row " + std::to_string(i) + " is not finite");
    }
    if (static_cast<int>(c.status) >= kNumJoinStatuses) {
      return fail(StatusCode::kOutOfRange, "/connections/status row " + std::to_string(i) + " is not a known status");
    }
  }
  const int num_connections = static_cast<int>(map.connections.size());
  for (std::size_t i = 0; i < map.vertices.size(); ++i) {
    const GraphVertex& v = map.vertices[i];
    if (v.connection < 0 || v.connection >= num_connections) {
      return fail(StatusCode::kOutOfRange, "/graph/vertex_connection row " + std::to_string(i) +
                                               " names a connection outside the table");
    }
    if (!finite(v.position)) {
      return fail(StatusCode::kNonFinite, "/graph/vertex_positions row " + std::to_string(i) + " is not finite");
    }
  }
  const int num_vertices = static_cast<int>(map.vertices.size());
  for (std::size_t i = 0; i < map.edges.size(); ++i) {
    const GraphEdge& e = map.edges[i];
    if (e.vertex_a < 0 || e.vertex_a >= num_vertices || e.vertex_b < 0 || e.vertex_b >= num_vertices) {
      return fail(StatusCode::kOutOfRange, "/graph/edge_vertices row " + std::to_string(i) +
                                               " names a vertex outside the table");
    }
    if (e.plane < 0 || e.plane >= num_planes) {
      return fail(StatusCode::kOutOfRange, "/graph/edge_plane row " + std::to_string(i) +
                                               " names a plane outside the table");
    }
    if (!std::isfinite(e.cost_m) || e.cost_m < 0.0) {
      return fail(StatusCode::kNonFinite, "/graph/edge_cost row " + std::to_string(i) + " is not a finite cost >= 0");
    }
  }
  return Status::Ok();
}

}  // namespace planemap
