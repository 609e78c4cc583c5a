#pragma once
// Reachability through a map's plane graph, for tests that assert what a robot can get to.
#include <set>
#include <vector>

#include "planemap/common/map.hpp"

namespace planemap {

/// The planes reachable through the graph from `from`: from the vertices on its connection
/// lines, along edges, to the planes of the lines reached.
inline std::set<int> reachablePlanes(const Map& map, int from) {
  std::vector<bool> seen(map.vertices.size(), false);
  std::vector<int> stack;
  for (std::size_t v = 0; v < map.vertices.size(); ++v) {
    const Connection& c = map.connections[static_cast<std::size_t>(map.vertices[v].connection)];
    if (c.plane_a == from || c.plane_b == from) seen[v] = true, stack.push_back(static_cast<int>(v));
  }
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (const GraphEdge& e : map.edges) {
      const int w = e.vertex_a == v ? e.vertex_b : e.vertex_b == v ? e.vertex_a : -1;
      if (w >= 0 && !seen[static_cast<std::size_t>(w)]) seen[static_cast<std::size_t>(w)] = true, stack.push_back(w);
    }
  }
  std::set<int> planes{from};
  for (std::size_t v = 0; v < map.vertices.size(); ++v) {
    if (!seen[v]) continue;
    const Connection& c = map.connections[static_cast<std::size_t>(map.vertices[v].connection)];
    planes.insert(c.plane_a);
    planes.insert(c.plane_b);
  }
  return planes;
}

}  // namespace planemap
