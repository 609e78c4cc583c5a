// Routes through passages barely wider than the safety distance allows, on generated
// buildings (maps/src/random_building.hpp, compiled by the sweep's pipeline from the drawn
// cloud). On random buildings 10 and 2 the searched paths through interior doors 0.8-1.2 m wide
// and onto a flight's landing keep exactly d_s = 0.3 m at their narrowest cells (the 10 cm
// ESDF: three cells), while the optimiser's clearance rows asked for d_s + clearance_margin_m
// everywhere: the NLP had no feasible point there and Ipopt stopped at its 500-iteration limit
// (seed 10: s0/s1_corridor_to_room4, s2/s4_corridor_to_room2; seed 2: yard_to_s1, s0_to_s1,
// s2_corridor_to_room0), and seed 10's yard_to_platform, whose start lies 0.293 m from a wall
// (accepted: within endpoint_clearance_fraction of d_s), was constraint_violated at t = 0.
// On random building 11 the door of s3_corridor_to_room0 is a gap between two obstacles offset
// along the path: its cells beside the searched path keep 0.36 m normal to it, so the passage
// was not taken as narrow, but the line joining the obstacles keeps at most 0.32 m, less than
// d_s + margin; Ipopt stopped at 500 iterations. The room is now the least over lines turned
// up to 45 degrees from the normal (initial_guess.cpp, roomAcross).
#include <gtest/gtest.h>

#include <sstream>

#include "sweep_eval.hpp"

namespace {

using planemap::testing::BuildingResult;
using planemap::testing::evaluateBuilding;
using planemap::testing::SweepOptions;

void expectEveryConnectedQueryPlans(std::uint64_t seed, int at_least) {
  SweepOptions options;
  const BuildingResult r = evaluateBuilding(seed, options);
  ASSERT_TRUE(r.compiled) << "building " << seed;
  std::ostringstream why;
  int plan_failures = 0;
  for (const auto& f : r.failures)
    if (f.cause.rfind("plan: ", 0) == 0 || f.cause.rfind("plan ok", 0) == 0) ++plan_failures, why << "\n  " << f.cause << ": " << f.detail;
  EXPECT_EQ(plan_failures, 0) << "building " << seed << why.str();
  EXPECT_EQ(r.planned_ok, r.with_graph_path) << "building " << seed;
  EXPECT_GE(r.planned_ok, at_least) << "building " << seed;  // the queries above are among them
}

TEST(RuntimeNarrowPassage, DoorsKeepingExactlyTheSafetyDistancePlanOnBuilding10) {
  expectEveryConnectedQueryPlans(10, 6);
}

TEST(RuntimeNarrowPassage, FlightsAndDoorsKeepingExactlyTheSafetyDistancePlanOnBuilding2) {
  expectEveryConnectedQueryPlans(2, 12);
}

TEST(RuntimeNarrowPassage, AGapCrossedAtASlantPlansOnBuilding11) {
  expectEveryConnectedQueryPlans(11, 4);
}

}  // namespace
