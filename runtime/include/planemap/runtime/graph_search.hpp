#pragma once
// Search: in-plane grid searches from the start and the goal to the vertices of their planes,
// then the shortest path over the plane graph (Dijkstra; the paper uses breadth-first search,
// which ignores the edge costs).
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/runtime/locate.hpp"
#include "planemap/runtime/plan_status.hpp"
#include "planemap/runtime/plan_stop.hpp"

namespace planemap::runtime {

struct SearchConfig {
  double clearance_m = 0.3;           ///< cells with ESDF below this are not entered [m]
  double endpoint_clearance_m = 0.27;  ///< the start and the goal are occupied where the (bilinear) ESDF is below this [m]
};

struct SearchResult {
  std::vector<int> planes;       ///< the planes crossed, in order (start plane first)
  std::vector<int> vertices;     ///< the graph vertices crossed (one per plane switch)
  double cost_m = 0.0;           ///< path length [m]
  Vec3List path;                 ///< the grid path in world coordinates, start to goal
  std::vector<int> path_plane;   ///< plane of each path point
};

/// Fills `result`, or returns kStartOccupied, kGoalOccupied or kNoValidPath. The start and the
/// goal are judged by the ESDF at their exact positions against endpoint_clearance_m, so a robot
/// a little inside the clearance (drifted off its plan) can still replan out of it. `stop` is
/// checked inside every loop (the in-plane A* every kGridSearchStopInterval expansions, the
/// vertices, edges and Dijkstra every kSearchStopInterval steps): once it says stop, the search
/// returns its status (kTimedOut or kCancelled) and leaves `result` as it was.
PlanStatus searchPath(const Map& map, const Location& start, const Location& goal, const SearchConfig& config,
                      SearchResult* result, const PlanStop& stop = {});

/// Steps of the search's graph loops between two looks at the stop condition.
constexpr int kSearchStopInterval = 1024;

}  // namespace planemap::runtime
