#pragma once
// Shortest paths on a plane's grid, shared by the compiler (graph edges) and the runtime
// (start and goal legs).
#include <functional>
#include <vector>

#include "planemap/common/map.hpp"

namespace planemap {

/// Shortest 8-connected path length [m] from cell index `from` to every cell of `grid`, through
/// cells whose ESDF is at least `clearance_m`; +inf where unreachable. `parent` (optional)
/// receives each cell's predecessor (-1 at the source and where unreachable).
std::vector<double> gridDistances(const PlaneGrid& grid, int from, double clearance_m, std::vector<int>* parent = nullptr);

/// A* (octile-distance heuristic) from `from` to `to` through cells whose ESDF is at least
/// `clearance_m` (the source and the target themselves are exempt: callers check them): the
/// path length [m] (+inf if unreachable)
/// and, optionally, its cells from `from` to `to`. Reuses a per-thread workspace, so repeated
/// searches on large grids cost only the cells they visit. `stop` (optional) is called every
/// kGridSearchStopInterval expansions; once it returns true the search gives up: +inf, no cells
/// (the caller asks its own condition again to tell that from an unreachable target).
double gridShortestPath(const PlaneGrid& grid, int from, int to, double clearance_m, std::vector<int>* cells,
                        const std::function<bool()>& stop = {});
/// Expansions between two calls of gridShortestPath's `stop` (a few microseconds of search).
constexpr int kGridSearchStopInterval = 256;
/// The cells from the source of `parent` to `to`, source first; empty if unreachable.
std::vector<int> gridPath(const std::vector<int>& parent, int from, int to);

}  // namespace planemap
