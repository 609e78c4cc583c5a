// The plane graph (Sec. III): a vertex on each connection line, at its midpoint or else the
// feasible point nearest to it in both planes; edges from in-plane Dijkstra searches on the
// grid between the vertices of each plane, weighted by path length.
#include <algorithm>
#include <cmath>
#include <limits>

#include "planemap/common/geometry.hpp"
#include "planemap/common/grid_search.hpp"
#include "planemap/compiler/stages.hpp"

namespace planemap::compiler {
namespace {

/// ESDF of the cell under world point x in plane p; -inf outside the grid.
double esdfAt(const Plane& p, const Vec3& x) {
  const Vec3 q = p.world_from_plane.inverse() * x;
  int r, c;
  if (!p.grid.cellOf(q.head<2>(), &r, &c)) return -std::numeric_limits<double>::infinity();
  return p.grid.esdf_m[p.grid.index(r, c)];
}

/// State of the cell under world point x in plane p; Unknown outside the grid.
CellState stateAt(const Plane& p, const Vec3& x) {
  const Vec3 q = p.world_from_plane.inverse() * x;
  int r, c;
  if (!p.grid.cellOf(q.head<2>(), &r, &c)) return CellState::kUnknown;
  return p.grid.state(r, c);
}

}  // namespace

GraphStats buildPlaneGraph(Map* map, const GraphConfig& config, const RobotConfig& robot) {
  GraphStats stats;
  map->vertices.clear();
  map->edges.clear();
  const double clearance = robot.safety_distance_m;
  for (std::size_t ci = 0; ci < map->connections.size(); ++ci) {
    Connection& con = map->connections[ci];
    const Plane& a = map->planes[static_cast<std::size_t>(con.plane_a)];
    const Plane& b = map->planes[static_cast<std::size_t>(con.plane_b)];
    if (std::max(a.inclination_rad, b.inclination_rad) > robot.max_slope_deg * M_PI / 180.0) {
      ++stats.connections_too_steep;
      con.status = JoinStatus::kTooSteep;
      continue;
    }
    // Only where the robot can switch planes (all of a crease; the stretch of a seam where the
    // two planes meet).
    double lo = 0.0, hi = 1.0;
    if (!switchGate(a.world_from_plane, b.world_from_plane, con.endpoint0, con.endpoint1, config.max_switch_gap_m, &lo, &hi)) {
      ++stats.connections_without_vertex;
      con.status = JoinStatus::kPlanesPart;
      continue;
    }
    const Vec3 dir = con.endpoint1 - con.endpoint0;
    const Vec3 mid = con.endpoint0 + 0.5 * (lo + hi) * dir;
    const double half = 0.5 * (hi - lo) * dir.norm();
    const Vec3 u = dir.normalized();
    const double step = std::min(config.vertex_step_m, std::max(1e-3, 0.25 * half));
    bool found = false, occupied = false;
    for (double s = 0.0; s <= half + 1e-9 && !found; s += step) {
      for (double sign : {1.0, -1.0}) {
        const Vec3 x = mid + sign * s * u;
        if (esdfAt(a, x) >= clearance && esdfAt(b, x) >= clearance) {
          map->vertices.push_back(GraphVertex{static_cast<int>(ci), x});
          found = true;
          break;
        }
        occupied = occupied || stateAt(a, x) == CellState::kOccupied || stateAt(b, x) == CellState::kOccupied;
        if (s == 0.0) break;
      }
    }
    con.status = found ? JoinStatus::kJoined : occupied ? JoinStatus::kBlocked : JoinStatus::kTooNarrow;
    if (!found) ++stats.connections_without_vertex;
  }
  for (std::size_t pi = 0; pi < map->planes.size(); ++pi) {
    const Plane& p = map->planes[pi];
    std::vector<int> verts;
    std::vector<int> cells;
    for (std::size_t vi = 0; vi < map->vertices.size(); ++vi) {
      const Connection& con = map->connections[static_cast<std::size_t>(map->vertices[vi].connection)];
      if (con.plane_a != static_cast<int>(pi) && con.plane_b != static_cast<int>(pi)) continue;
      const Vec3 q = p.world_from_plane.inverse() * map->vertices[vi].position;
      int r, c;
      if (!p.grid.cellOf(q.head<2>(), &r, &c)) continue;
      verts.push_back(static_cast<int>(vi));
      cells.push_back(static_cast<int>(p.grid.index(r, c)));
    }
    for (std::size_t i = 0; i < verts.size(); ++i) {
      if (i + 1 == verts.size()) break;
      const std::vector<double> dist = gridDistances(p.grid, cells[i], clearance);
      for (std::size_t j = i + 1; j < verts.size(); ++j) {
        const double d = dist[static_cast<std::size_t>(cells[j])];
        if (std::isfinite(d)) map->edges.push_back(GraphEdge{verts[i], verts[j], static_cast<int>(pi), d});
      }
    }
  }
  return stats;
}

}  // namespace planemap::compiler
