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

/// Flights, connections and false joins summed over the random buildings among seeds `first`
/// to `last` whose scan density lies in (lo, hi] points/m^2, each printed.
struct StairSweep {
  int buildings = 0, stairs_truth = 0, stairs_found = 0, connections_truth = 0, connections_joined = 0, false_joins = 0;
};
StairSweep sweepStairs(std::uint64_t first, std::uint64_t last, double lo, double hi) {
  SweepOptions options;
  options.plan = false;
  StairSweep t;
  for (std::uint64_t seed = first; seed <= last; ++seed) {
    scenes::RandomBuilding b;
    EXPECT_TRUE(scenes::generateRandomBuilding(seed, {}, &b).ok()) << "seed " << seed;
    if (b.sample.density_per_m2 <= lo || b.sample.density_per_m2 > hi) continue;
    const BuildingResult r = evaluateBuilding(seed, options);
    EXPECT_TRUE(r.compiled) << "seed " << seed;
    ++t.buildings;
    const int nt = r.truthOf("stair"), nf = r.foundOf("stair");
    t.stairs_truth += nt;
    t.stairs_found += nf;
    t.connections_truth += r.truth_connections;
    t.connections_joined += r.connections_joined;
    t.false_joins += r.false_joins;
    std::printf("seed %llu (%.1f points/m^2): %d of %d flights, %d of %d connections joined, %d false joins\n",
                static_cast<unsigned long long>(seed), b.sample.density_per_m2, nf, nt, r.connections_joined,
                r.truth_connections, r.false_joins);
  }
  std::printf("%d buildings at %.0f-%.0f points/m^2: flights %d of %d, connections %d of %d, false joins %d\n", t.buildings,
              lo, hi, t.stairs_found, t.stairs_truth, t.connections_joined, t.connections_truth, t.false_joins);
  return t;
}

TEST(CompilerStairs, FlightsOfModerateDensityScansAreFoundAndJoined) {
  const StairSweep t = sweepStairs(21, 45, 30.0, 150.0);
  ASSERT_GE(t.buildings, 5) << "the seeds hold scans of moderate density";
  ASSERT_GE(t.stairs_truth, 20) << "the seeds hold flights";
  // Floors just under the figures measured (56 of 75 flights, 69 of 110 connections, 11 false
  // joins, mostly to map pieces with no truth plane, the day the test was written; with the
  // shapes stage 66, 72 and 13), not the targets.
  EXPECT_GE(t.stairs_found, 0.8 * t.stairs_truth);
  EXPECT_GE(t.connections_joined, 0.62 * t.connections_truth);
  EXPECT_LE(t.false_joins, 16);
}

// Sparse scans: every random building among seeds 21 to 60 scanned at 5 to 30 points/m^2 (a
// tread holds one to five points; the flights are found by their shape, recoverSparseFlights).
TEST(CompilerStairs, FlightsOfSparseScansAreFoundByTheirShape) {
  const StairSweep t = sweepStairs(21, 60, 5.0, 30.0);
  ASSERT_GE(t.buildings, 5) << "the seeds hold sparse scans";
  ASSERT_GE(t.stairs_truth, 20) << "the seeds hold flights";
  // Floors under the figures of the day the test was written (14 buildings: 25 of 71 flights, 17
  // of 100 connections, 2 false joins; before the shape stage 0 of 71, 12 of 100 and 1, measured on
  // the ten of them that hold flights), not the targets.
  EXPECT_GE(t.stairs_found, 0.3 * t.stairs_truth);
  EXPECT_GE(t.connections_joined, 0.14 * t.connections_truth);
  EXPECT_LE(t.false_joins, 5);
}

}  // namespace
}  // namespace planemap::testing
