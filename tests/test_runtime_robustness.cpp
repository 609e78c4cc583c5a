// The runtime against absurd inputs (issue 16, item 5): ESDF lookups at NaN, infinity and
// 1e300 m stay inside the grid; a route that would need more segments than the configured
// bound is refused before its problem is built, also on a map that bypassed the loader.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "compiled_scene.hpp"
#include "plan_checks.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/planner.hpp"

namespace planemap::runtime {
namespace {

using planemap::testing::compiledScene;
using planemap::testing::queryOf;

PlaneGrid smallGrid() {
  PlaneGrid g;
  g.rows = 10;
  g.cols = 20;
  g.resolution_m = 0.1;
  g.origin_m = Vec2(-1.0, -0.5);
  g.states.assign(g.size(), 1);
  g.esdf_m.resize(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) g.esdf_m[k] = 0.01f * static_cast<float>(k % 13);
  return g;
}

TEST(RuntimeRobustness, EsdfLookupAtNonFinitePointsReadsNoCell) {
  const PlaneGrid g = smallGrid();
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const Vec2& p : {Vec2(nan, 0.0), Vec2(0.0, nan), Vec2(inf, 0.0), Vec2(-inf, 0.3), Vec2(0.0, -inf), Vec2(nan, inf),
                      Vec2(0.0, -1e308)}) {  // -1e308 m / 0.1 m overflows to -inf cells
    Vec2 grad(7.0, 7.0);
    const double e = esdfBilinear(g, p, &grad);
    EXPECT_TRUE(std::isnan(e)) << p.transpose();
    EXPECT_EQ(grad, Vec2::Zero()) << p.transpose();
  }
}

TEST(RuntimeRobustness, EsdfLookupFarOutsideFallsWithTheDistance) {
  const PlaneGrid g = smallGrid();
  for (const Vec2& p : {Vec2(1e300, 0.0), Vec2(-1e300, 1e300), Vec2(0.0, -1e306), Vec2(1e12, 3.0)}) {
    Vec2 grad;
    const double e = esdfBilinear(g, p, &grad);
    EXPECT_TRUE(std::isfinite(e)) << p.transpose();
    EXPECT_LT(e, -0.5 * p.cwiseAbs().maxCoeff()) << p.transpose();  // about minus the distance to the grid
    EXPECT_TRUE(grad.allFinite()) << p.transpose();
    EXPECT_GT(grad.dot(-p), 0.0) << p.transpose();  // pulls back towards the grid
  }
  // Inside, the lookup is unchanged: a cell centre reads its own value.
  EXPECT_NEAR(esdfBilinear(g, g.cellCenter(3, 4)), g.esdf_m[g.index(3, 4)], 1e-6);
}

TEST(RuntimeRobustness, RefusesARouteNeedingMoreSegmentsThanTheBound) {
  const auto& c = compiledScene("multilayer");
  const Query q = queryOf(c.scene.queries.back());
  PlannerConfig config;
  const PlanResult fine = Planner(c.map, config).plan(q);
  ASSERT_EQ(fine.status, PlanStatus::kOk) << fine.message;
  config.optimizer.max_segments = 3;
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = Planner(c.map, config).plan(q);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  EXPECT_EQ(r.status, PlanStatus::kProblemTooLarge) << r.message;
  EXPECT_NE(r.message.find("above optimizer.max_segments = 3"), std::string::npos) << r.message;
  EXPECT_STREQ(toString(r.status), "problem_too_large");
}

// 1e-9 m per segment over a route of tens of metres: 3e10 segments, past an int (the knot
// count was an int cast of the measure). Refused up front, at the default bound.
TEST(RuntimeRobustness, ASegmentCountPastAnIntIsRefusedNotOverflowed) {
  const auto& c = compiledScene("multilayer");
  PlannerConfig config;
  config.optimizer.segment_length_m = 1e-9;
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = Planner(c.map, config).plan(queryOf(c.scene.queries.back()));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  EXPECT_EQ(r.status, PlanStatus::kProblemTooLarge) << r.message;
  EXPECT_NE(r.message.find("above optimizer.max_segments = 5000"), std::string::npos) << r.message;
}

// A start at 50 m/s or turning at 1e9 rad/s is refused at once (issue 16: Ipopt took 2-7 s
// to fail), by plan and replan alike; one within the check's tolerance is planned.
TEST(RuntimeRobustness, RefusesAbsurdStartStatesUpFront) {
  const auto& c = compiledScene("platform");
  const Planner planner(c.map);
  Query q = queryOf(c.scene.queries.front());
  const PlanResult fine = planner.plan(q);
  ASSERT_EQ(fine.status, PlanStatus::kOk) << fine.message;
  for (const auto& [v, omega] : {std::pair{50.0, 0.0}, std::pair{-50.0, 0.0}, std::pair{0.0, 1e9}}) {
    Query bad = q;
    bad.start_v_mps = v;
    bad.start_omega_radps = omega;
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = planner.plan(bad);
    const PlanResult w = planner.replan(bad, fine);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(200));
    EXPECT_EQ(r.status, PlanStatus::kInvalidInput) << r.message;
    EXPECT_EQ(w.status, PlanStatus::kInvalidInput) << w.message;
    EXPECT_NE(r.message.find(v != 0.0 ? "robot.v_max_mps" : "robot.omega_max_radps"), std::string::npos) << r.message;
  }
}

}  // namespace
}  // namespace planemap::runtime
