// Any building (issue 14): the first 20 random buildings of `planemap-scenes random`, drawn,
// scanned, written in their drawn format, compiled from that file and checked against their
// ground truth (tests/sweep_eval.cpp), every reachable query searched and planned.
//
// The seeds are 1 to 20, not picked. The targets (plane recall 98 %, connection recall
// 97 %, graph path 97 %, planned ok 95 %) are not met yet; what is asserted here is the level
// the project has reached on these seeds (docs/benchmarks.md, "Any building"), so that a change
// that loses ground fails. Raise the floors as the figures rise.
#include <gtest/gtest.h>

#include <cstdio>

#include "sweep_eval.hpp"

namespace planemap::testing {
namespace {

// Measured on these seeds (docs/benchmarks.md): on 2026-12-21 plane recall 74.7 %, precision
// 85.2 %, connection recall 48.6 %, 6 false joins, graph path 44.7 %, 127 of the 130 queries
// with a graph path planned ok; with a flight's steps counted per height and scaled to the
// scan's density, and stair lines reaching past a flight's polygon, 82.8 %, 87.5 %, 62.2 %, 5,
// 53.6 %, 150 of 156; with a narrow passage's room taken across slanted lines too (issue 15,
// fourth session: seed 11's slanted door) 152 of 156; with sparse scans' flights found by their
// shape (the shapes stage) 91.2 %, 88.7 %, 77.5 %, 6, 55.7 %, 158 of 162; with the repair solve
// repeated while the clearance is still crossed (issue 15, fifth session: seed 3's
// s4_corridor_to_room1 plans) 159 of 162. A floor sits just
// under its figure; the planned share has more room, since an optimisation near its iteration
// limit may end either way on another machine.
constexpr double kPlaneRecallFloor = 0.89;
constexpr double kPlanePrecisionFloor = 0.86;
constexpr double kConnectionRecallFloor = 0.75;
constexpr int kFalseJoinsCeiling = 8;
constexpr double kGraphPathFloor = 0.54;
constexpr double kPlannedOfPathFloor = 0.93;

TEST(Generalise, TwentyRandomBuildingsKeepTheirRates) {
  SweepOptions options;
  options.plan = true;
  options.plan_deadline_s = 30.0;
  SweepTotals t;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const BuildingResult r = evaluateBuilding(seed, options);
    t.add(r);
    std::printf("seed %2llu: %7zu points, compile %5.1f s, planes %d/%d (map %d, %d true), connections %d/%d, "
                "queries ok %d / path %d / reachable %d, unreachable %d (with a path %d)\n",
                static_cast<unsigned long long>(seed), r.points, r.compile_ms / 1000, r.planes_found, r.truth_planes,
                r.map_planes, r.map_planes_true, r.connections_joined, r.truth_connections, r.planned_ok,
                r.with_graph_path, r.reachable, r.unreachable, r.unreachable_with_path);
  }
  std::printf("plane recall %.1f %%, precision %.1f %%, connection recall %.1f %%, false joins %d, graph path %.1f %%, "
              "planned ok %.1f %% (of reachable), %.1f %% (of those with a graph path)\n",
              100 * t.planeRecall(), 100 * t.planePrecision(), 100 * t.connectionRecall(), t.false_joins,
              100 * t.graphPathRate(), 100 * t.plannedRate(), 100 * SweepTotals::ratio(t.planned_ok, t.with_graph_path));
  EXPECT_EQ(t.compiled, 20) << "every building compiles";
  EXPECT_EQ(t.unreachable_with_path, 0) << "no path to a place the robot cannot reach";
  EXPECT_GE(t.planeRecall(), kPlaneRecallFloor);
  EXPECT_GE(t.planePrecision(), kPlanePrecisionFloor);
  EXPECT_GE(t.connectionRecall(), kConnectionRecallFloor);
  EXPECT_LE(t.false_joins, kFalseJoinsCeiling);
  EXPECT_GE(t.graphPathRate(), kGraphPathFloor);
  EXPECT_GE(SweepTotals::ratio(t.planned_ok, t.with_graph_path), kPlannedOfPathFloor);
}

}  // namespace
}  // namespace planemap::testing
