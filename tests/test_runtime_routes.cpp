// Connected routes plan: queries that a slightly different one plans must plan too (goals moved a
// little, every goal heading and start heading around the circle), and long routes on one plane
// and over many storeys, each `ok` with every constraint within 1 % at 50 Hz and in an
// iteration count that does not grow with the route.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "compiled_scene.hpp"
#include "plan_checks.hpp"
#include "route_scenes.hpp"

namespace planemap::runtime {
namespace {

using planemap::testing::compiledScene;
using planemap::testing::compiledSceneText;
using planemap::testing::checkPlan;
using planemap::testing::queryOf;

/// Plans q and checks everything a plan must hold; returns its iterations.
int planAndCheck(const Map& map, const Query& q, const std::string& what) {
  const PlannerConfig config;
  const PlanResult r = Planner(map, config).plan(q);
  std::printf("%-34s %-20s %3d it  %6.1f ms  %6.2f m  worst %5.1f%% (%s)\n", what.c_str(), toString(r.status), r.iterations,
              r.timings.optimize_ms, r.length_m, 100 * (1 + r.check.worstViolation()), r.check.worstName());
  checkPlan(map, q, r, config, what);
  return r.iterations;
}

// Issue 16 saw 4 of 16 goal headings on multilayer low_to_high come back `ok` with the
// clearance at 88.5-96 % of d_s between the nodes: every heading must now be ok within 1 %.
TEST(RuntimeRoutes, EveryGoalHeadingOnTheMultiLayerRoute) {
  const auto& c = compiledScene("multilayer");
  Query q = queryOf(c.scene.queries.front());  // low_to_high
  for (int i = 0; i < 16; ++i) {
    q.goal.yaw_rad = -M_PI + 2.0 * M_PI * i / 16;
    planAndCheck(c.map, q, "low_to_high goal yaw " + std::to_string(i) + "/16");
  }
}

TEST(RuntimeRoutes, EveryStartHeadingAcrossThePlatform) {
  const auto& c = compiledScene("platform");
  Query q = queryOf(c.scene.queries.front());  // across_wall
  for (int i = 0; i < 8; ++i) {
    q.start.yaw_rad = 2.0 * M_PI * i / 8;
    planAndCheck(c.map, q, "across_wall start yaw " + std::to_string(i) + "/8");
  }
}

// Goals moved by up to 0.6 m: the same route class must plan whatever the goal's exact place.
TEST(RuntimeRoutes, GoalsMovedALittle) {
  const double moves[][2] = {{0.3, 0}, {-0.3, 0}, {0, 0.3}, {0, -0.3}, {0.6, 0.2}, {-0.5, -0.4}};
  for (const char* scene : {"multilayer", "building"}) {
    const auto& c = compiledScene(scene);
    for (const auto& m : moves) {
      Query q = queryOf(c.scene.queries.front());
      q.goal.position += Vec3(m[0], m[1], 0.0);
      planAndCheck(c.map, q, std::string(scene) + " goal moved " + std::to_string(m[0]) + "," + std::to_string(m[1]));
    }
  }
}

// Long routes: a corridor of 10 and 80 m and a garage of 1 and 4 storeys (about 50 and 170 m
// over 3 and 9 planes). The iterations stay within a bound that does not depend on the length.
TEST(RuntimeRoutes, LongRoutesOnOnePlaneAndOverStoreys) {
  int most = 0;
  for (double L : {10.0, 80.0}) {
    const auto& c = compiledSceneText("corridor" + std::to_string(static_cast<int>(L)), planemap::testing::corridorScene(L));
    most = std::max(most, planAndCheck(c.map, queryOf(c.scene.queries.front()), "corridor " + std::to_string(L) + " m"));
  }
  for (int storeys : {1, 4}) {
    const auto& c = compiledSceneText("garage" + std::to_string(storeys), planemap::testing::garageScene(storeys, 30.0));
    most = std::max(most, planAndCheck(c.map, queryOf(c.scene.queries.front()), "garage " + std::to_string(storeys) + " storeys"));
  }
  EXPECT_LE(most, 80) << "an iteration count grew with the route";
}

}  // namespace
}  // namespace planemap::runtime
