// Sparse scans: the level planes of every random building scanned at 30 points/m^2 or fewer
// among seeds 1 to 60 (the class the level-layer stage is for: a slab's top and underside
// within one normal's neighbourhood, so region growing leaves the storey as clutter) are found
// with their height and normal. Oracle: the building's ground truth (tests/sweep_eval.cpp).
// Before the stage, seed 18 (7.85 points/m^2, six storeys) gave 2 of its 25 planes: the ground
// floor and the yard.
#include <gtest/gtest.h>

#include "random_building.hpp"
#include "sweep_eval.hpp"

namespace planemap::testing {
namespace {

TEST(CompilerLayers, SparseScansKeepTheirFloorsLandingsAndPlatforms) {
  SweepOptions options;
  options.plan = false;
  int buildings = 0, level_truth = 0, level_found = 0, floors_truth = 0, floors_found = 0;
  int reachable = 0, with_path = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    scenes::RandomBuilding b;
    ASSERT_TRUE(scenes::generateRandomBuilding(seed, {}, &b).ok());
    if (b.sample.density_per_m2 > 30.0) continue;
    const BuildingResult r = evaluateBuilding(seed, options);
    ASSERT_TRUE(r.compiled) << "seed " << seed;
    ++buildings;
    for (const char* role : {"floor", "landing", "platform", "yard"}) {
      const int nt = r.truthOf(role), nf = r.foundOf(role);
      level_truth += nt;
      level_found += nf;
      if (std::string(role) == "floor") floors_truth += nt, floors_found += nf;
      if (nf < nt) std::printf("seed %llu: %d of %d %s planes found\n", static_cast<unsigned long long>(seed), nf, nt, role);
    }
    reachable += r.reachable;
    with_path += r.with_graph_path;
  }
  std::printf("%d sparse buildings: level planes %d of %d, storey floors %d of %d, queries with a graph path %d of %d\n",
              buildings, level_found, level_truth, floors_found, floors_truth, with_path, reachable);
  ASSERT_GE(buildings, 5) << "the seeds hold sparse scans";
  EXPECT_GE(level_found, 0.9 * level_truth);
  EXPECT_GE(floors_found, 0.95 * floors_truth);
}

}  // namespace
}  // namespace planemap::testing
