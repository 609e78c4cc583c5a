#include "planemap/runtime/graph_search.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <algorithm>
#include <map>
#include <queue>

#include "planemap/common/grid_search.hpp"
#include "planemap/runtime/esdf_lookup.hpp"

namespace planemap::runtime {
namespace {

int cellIndexOf(const Plane& p, const Vec3& world) {
  const Vec3 q = p.world_from_plane.inverse() * world;
  int r, c;
  if (!p.grid.cellOf(q.head<2>(), &r, &c)) return -1;
  return static_cast<int>(p.grid.index(r, c));
}

/// Appends `cells` of `plane` to the result as world points.
void appendCells(const Map& map, int plane, const std::vector<int>& cells, SearchResult* out) {
  const Plane& p = map.planes[static_cast<std::size_t>(plane)];
  for (int cell : cells) {
    const Vec2 xy = p.grid.cellCenter(cell / p.grid.cols, cell % p.grid.cols);
    out->path.push_back(p.world_from_plane * Vec3(xy.x(), xy.y(), 0.0));
    out->path_plane.push_back(plane);
  }
}

}  // namespace

PlanStatus searchPath(const Map& map, const Location& start, const Location& goal, const SearchConfig& config,
                      SearchResult* result, const PlanStop& stop) {
  // The stop condition, looked at every kSearchStopInterval steps of a loop (`tick`) and every
  // kGridSearchStopInterval expansions of an A*; once it has said stop it says so again
  // (deadlines do not come back, a cancel flag stays set).
  PlanStatus stopped = PlanStatus::kOk;
  int steps = 0;
  auto tick = [&]() {
    if (stopped == PlanStatus::kOk && ++steps % kSearchStopInterval == 0) stopped = stop.check();
    return stopped != PlanStatus::kOk;
  };
  const std::function<bool()> stop_astar = [&]() {
    if (stopped == PlanStatus::kOk) stopped = stop.check();
    return stopped != PlanStatus::kOk;
  };
  if ((stopped = stop.check()) != PlanStatus::kOk) return stopped;
  const double inf = std::numeric_limits<double>::infinity();
  const Plane& sp = map.planes[static_cast<std::size_t>(start.plane)];
  const Plane& gp = map.planes[static_cast<std::size_t>(goal.plane)];
  const int s_cell = cellIndexOf(sp, start.world), g_cell = cellIndexOf(gp, goal.world);
  auto clearanceAt = [](const Plane& p, const Vec3& world) {
    return esdfBilinear(p.grid, (p.world_from_plane.inverse() * world).head<2>());
  };
  if (s_cell < 0 || clearanceAt(sp, start.world) < config.endpoint_clearance_m) return PlanStatus::kStartOccupied;
  if (g_cell < 0 || clearanceAt(gp, goal.world) < config.endpoint_clearance_m) return PlanStatus::kGoalOccupied;

  // Nodes: the map's vertices, then the start (V) and the goal (V + 1).
  const int V = static_cast<int>(map.vertices.size());
  const int S = V, G = V + 1;
  struct Arc {
    int to;
    double cost;
    int plane;
  };
  std::vector<std::vector<Arc>> arcs(static_cast<std::size_t>(V + 2));
  for (const GraphEdge& e : map.edges) {
    if (tick()) return stopped;
    arcs[static_cast<std::size_t>(e.vertex_a)].push_back({e.vertex_b, e.cost_m, e.plane});
    arcs[static_cast<std::size_t>(e.vertex_b)].push_back({e.vertex_a, e.cost_m, e.plane});
  }
  // From the start (and to the goal) on their planes: A* to every vertex of the plane (and
  // from the start to the goal if both are on one plane); each leg's cells are kept.
  auto astar = [&](const Plane& p, int from, int to, std::vector<int>* cells) {
    return gridShortestPath(p.grid, from, to, config.clearance_m, cells, stop_astar);
  };
  std::map<int, std::vector<int>> start_legs, goal_legs;  // vertex -> cells (start -> vertex, goal -> vertex)
  auto connectEnd = [&](int node, int plane, int cell, bool incoming, std::map<int, std::vector<int>>* legs) {
    const Plane& p = map.planes[static_cast<std::size_t>(plane)];
    for (int v = 0; v < V && !tick(); ++v) {
      const Connection& c = map.connections[static_cast<std::size_t>(map.vertices[static_cast<std::size_t>(v)].connection)];
      if (c.plane_a != plane && c.plane_b != plane) continue;
      const int vc = cellIndexOf(p, map.vertices[static_cast<std::size_t>(v)].position);
      if (vc < 0) continue;
      std::vector<int> cells;
      const double d = astar(p, cell, vc, &cells);
      if (!std::isfinite(d) || stopped != PlanStatus::kOk) continue;
      (*legs)[v] = std::move(cells);
      if (incoming) arcs[static_cast<std::size_t>(v)].push_back({node, d, plane});
      else arcs[static_cast<std::size_t>(node)].push_back({v, d, plane});
    }
  };
  connectEnd(S, start.plane, s_cell, false, &start_legs);
  connectEnd(G, goal.plane, g_cell, true, &goal_legs);
  std::vector<int> direct;
  if (start.plane == goal.plane && stopped == PlanStatus::kOk) {
    const double d = astar(sp, s_cell, g_cell, &direct);
    if (std::isfinite(d)) arcs[static_cast<std::size_t>(S)].push_back({G, d, start.plane});
  }
  if (stopped != PlanStatus::kOk) return stopped;
  // Dijkstra over the plane graph.
  std::vector<double> dist(static_cast<std::size_t>(V + 2), inf);
  std::vector<int> prev(static_cast<std::size_t>(V + 2), -1), prev_plane(static_cast<std::size_t>(V + 2), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[static_cast<std::size_t>(S)] = 0.0;
  open.emplace(0.0, S);
  while (!open.empty()) {
    if (tick()) return stopped;
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[static_cast<std::size_t>(u)] || u == G) continue;
    for (const Arc& a : arcs[static_cast<std::size_t>(u)]) {
      if (d + a.cost < dist[static_cast<std::size_t>(a.to)]) {
        dist[static_cast<std::size_t>(a.to)] = d + a.cost;
        prev[static_cast<std::size_t>(a.to)] = u;
        prev_plane[static_cast<std::size_t>(a.to)] = a.plane;
        open.emplace(d + a.cost, a.to);
      }
    }
  }
  if (!std::isfinite(dist[static_cast<std::size_t>(G)])) return PlanStatus::kNoValidPath;

  SearchResult out;
  out.cost_m = dist[static_cast<std::size_t>(G)];
  std::vector<int> nodes;
  for (int n = G; n >= 0; n = prev[static_cast<std::size_t>(n)]) nodes.push_back(n);
  std::reverse(nodes.begin(), nodes.end());
  std::vector<int> leg_plane;
  for (std::size_t k = 1; k < nodes.size(); ++k) leg_plane.push_back(prev_plane[static_cast<std::size_t>(nodes[k])]);
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    const int a = nodes[k - 1], b = nodes[k];
    const int plane = leg_plane[k - 1];
    if (out.planes.empty() || out.planes.back() != plane) out.planes.push_back(plane);
    // A vertex is a plane switch only if the next leg is on another plane; a path may pass
    // through a vertex and stay on its plane.
    if (b < V && k < leg_plane.size() && leg_plane[k] != plane) out.vertices.push_back(b);
    const Plane& p = map.planes[static_cast<std::size_t>(plane)];
    const int from = a == S ? s_cell : cellIndexOf(p, map.vertices[static_cast<std::size_t>(a)].position);
    const int to = b == G ? g_cell : cellIndexOf(p, map.vertices[static_cast<std::size_t>(b)].position);
    std::vector<int> cells;
    if (a == S && b == G) {
      cells = direct;
    } else if (a == S) {
      cells = start_legs[b];
    } else if (b == G) {
      cells = goal_legs[a];
      std::reverse(cells.begin(), cells.end());
    } else {  // vertex to vertex on one plane
      astar(p, from, to, &cells);
      if (stopped != PlanStatus::kOk) return stopped;
    }
    appendCells(map, plane, cells, &out);
  }
  *result = std::move(out);
  return PlanStatus::kOk;
}

}  // namespace planemap::runtime
