// Stair flights on scans of moderate density: every random building among seeds 21 to 45 (not
// the seeds of test_generalise) scanned at 30 to 150 points/m^2 (a 0.28 m by 1.5 m tread holds
// 13 to 60 points there, and noise splits it into several level patches). Below about 60
// points/m^2 flights are still mostly missed (drawn with a budget of 400 000 points, seeds 21 to
// 60 scan at 30 to 80 points/m^2 and give 21 of 149 flights).
// Oracle: the building's ground truth (tests/sweep_eval.cpp): a flight counts as found when a
// map plane of kind stair lies on it within 3 deg and 5 cm.
// Before the median was taken per step (the patches at one height together) and scaled to the
// scan's density, seed 1 (115 points/m^2) gave 10 of its 21 flights, seed 6 (72 points/m^2) none
// of its 5.
#include <gtest/gtest.h>

#include <cstdio>

#include "random_building.hpp"
#include "sweep_eval.hpp"

namespace planemap::testing {
namespace {

TEST(CompilerStairs, FlightsOfModerateDensityScansAreFoundAndJoined) {
  SweepOptions options;
  options.plan = false;
  int buildings = 0, stairs_truth = 0, stairs_found = 0, connections_truth = 0, connections_joined = 0;
  int false_joins = 0;
  for (std::uint64_t seed = 21; seed <= 45; ++seed) {
    scenes::RandomBuilding b;
    ASSERT_TRUE(scenes::generateRandomBuilding(seed, {}, &b).ok());
    if (b.sample.density_per_m2 <= 30.0 || b.sample.density_per_m2 > 150.0) continue;
    const BuildingResult r = evaluateBuilding(seed, options);
    ASSERT_TRUE(r.compiled) << "seed " << seed;
    ++buildings;
    const int nt = r.truthOf("stair"), nf = r.foundOf("stair");
    stairs_truth += nt;
    stairs_found += nf;
    connections_truth += r.truth_connections;
    connections_joined += r.connections_joined;
    false_joins += r.false_joins;
    std::printf("seed %llu (%.0f points/m^2): %d of %d flights, %d of %d connections joined, %d false joins\n",
                static_cast<unsigned long long>(seed), b.sample.density_per_m2, nf, nt, r.connections_joined,
                r.truth_connections, r.false_joins);
  }
  std::printf("%d buildings at 30-150 points/m^2: flights %d of %d, connections %d of %d, false joins %d\n", buildings,
              stairs_found, stairs_truth, connections_joined, connections_truth, false_joins);
  ASSERT_GE(buildings, 5) << "the seeds hold scans of moderate density";
  ASSERT_GE(stairs_truth, 20) << "the seeds hold flights";
  // Floors just under the figures of the day the test was written (56 of 75 flights, 69 of 110
  // connections, 11 false joins: mostly to map pieces with no truth plane), not the issue's
  // targets.
  EXPECT_GE(stairs_found, 0.65 * stairs_truth);
  EXPECT_GE(connections_joined, 0.6 * connections_truth);
  EXPECT_LE(false_joins, 16);
}

}  // namespace
}  // namespace planemap::testing
