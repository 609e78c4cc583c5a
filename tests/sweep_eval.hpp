#pragma once
// The generalisation sweep: a random building is drawn, scanned, written in its drawn format,
// compiled by planemapc's pipeline from that file, compared with the building's ground truth,
// and its queries searched and planned. Used by test_generalise (a fixed set of seeds, rates
// asserted) and planemap-bench-generalise (scripts/bench generalise: the 200-building sweep).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "random_building.hpp"

namespace planemap::testing {

struct SweepOptions {
  bool plan = true;                  ///< plan the reachable queries (else search only)
  double plan_deadline_s = 30.0;     ///< per query
  std::size_t max_points = 2000000;  ///< the random building's point budget
  std::string keep_dir;              ///< if set, the cloud, truth and map are kept there
};

/// One thing that went wrong, with the class it belongs to (for grouping) and the detail.
struct SweepFailure {
  std::string cause;   ///< e.g. "plane missed: stair", "no graph path", "plan: optimization_failed"
  std::string detail;  ///< which element, and the figures
};

struct BuildingResult {
  std::uint64_t seed = 0;
  std::vector<std::string> features;
  std::size_t points = 0;
  bool compiled = false;
  double generate_ms = 0.0, compile_ms = 0.0, plan_ms = 0.0;
  // Planes: the truth's planes of at least 1 m^2 that the scan saw (half of them, 50 points or
  // more), and the map's of at least 1 m^2 Safe.
  int truth_planes = 0, planes_found = 0;
  int map_planes = 0, map_planes_true = 0;
  /// The same per role: floor, landing, yard, platform, roof, stair, ramp.
  std::map<std::string, int> truth_by_role, found_by_role;
  int truthOf(const std::string& role) const { return countOf(truth_by_role, role); }
  int foundOf(const std::string& role) const { return countOf(found_by_role, role); }
  static int countOf(const std::map<std::string, int>& by_role, const std::string& role) {
    const auto it = by_role.find(role);
    return it == by_role.end() ? 0 : it->second;
  }
  // Connections a robot can cross between observed planes, found (a line within 0.15 m) and
  // joined in the graph (with a vertex); joins the truth does not have.
  int truth_connections = 0, connections_found = 0, connections_joined = 0, false_joins = 0;
  // Queries.
  int reachable = 0, with_graph_path = 0, planned_ok = 0;
  int reachable_unseen = 0;  ///< reachable in the building, but only through a plane the scan saw too little of
  int unreachable = 0, unreachable_with_path = 0;
  std::vector<double> plan_ms_each;
  std::vector<SweepFailure> failures;
  Map map;  ///< the compiled map (empty if it did not compile)
};

/// Draws, scans, compiles and checks building `seed`.
BuildingResult evaluateBuilding(std::uint64_t seed, const SweepOptions& options);

/// Rates over many buildings.
struct SweepTotals {
  int buildings = 0, compiled = 0;
  int truth_planes = 0, planes_found = 0, map_planes = 0, map_planes_true = 0;
  int truth_connections = 0, connections_joined = 0, false_joins = 0;
  int reachable = 0, with_graph_path = 0, planned_ok = 0, unreachable = 0, unreachable_with_path = 0, reachable_unseen = 0;
  void add(const BuildingResult& r);
  double planeRecall() const { return ratio(planes_found, truth_planes); }
  double planePrecision() const { return ratio(map_planes_true, map_planes); }
  double connectionRecall() const { return ratio(connections_joined, truth_connections); }
  double graphPathRate() const { return ratio(with_graph_path, reachable); }
  double plannedRate() const { return ratio(planned_ok, reachable); }
  static double ratio(int a, int b) { return b > 0 ? static_cast<double>(a) / b : 1.0; }
};

}  // namespace planemap::testing
