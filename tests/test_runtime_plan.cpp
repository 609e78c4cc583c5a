// The planner end to end on compiled synthetic scenes: every named query, its trajectory
// checked at 50 Hz against every constraint, the plane switches against the connection
// lines, continuity, the start and goal poses, replanning, bad queries, threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <thread>

#include "compiled_scene.hpp"
#include "plan_checks.hpp"
#include "planemap/common/geometry.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "shared_data.hpp"
#include "planemap/runtime/planner.hpp"

namespace planemap::runtime {
namespace {

using planemap::testing::compiledScene;

using planemap::testing::checkPlan;
using planemap::testing::queryOf;

const char* const kScenes[] = {"multilayer", "platform", "building", "planes", "spiral_stairs"};

TEST(RuntimePlan, EveryNamedQueryOfEveryScene) {
  PlannerConfig config;
  for (const char* scene : kScenes) {
    const auto& c = compiledScene(scene);
    const Planner planner(c.map, config);
    for (const scenes::QuerySpec& qs : c.scene.queries) {
      const Query q = queryOf(qs);
      const PlanResult r = planner.plan(q);
      const std::string what = std::string(scene) + "/" + qs.name;
      std::printf("%-28s %-20s search %6.2f ms  optimise %7.1f ms  %3d it  %5.2f m  %5.2f s  worst %5.1f%% (%s)\n",
                  what.c_str(), toString(r.status), r.timings.search_ms, r.timings.optimize_ms, r.iterations,
                  r.length_m, r.duration_s, 100 * (1 + r.check.worstViolation()), r.check.worstName());
      checkPlan(c.map, q, r, config, what);
    }
  }
}

TEST(RuntimePlan, ReplanningFromAMidTrajectoryStateContinuesSmoothly) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  const Query q = queryOf(c.scene.queries.back());
  const PlanResult first = planner.plan(q);
  ASSERT_EQ(first.status, PlanStatus::kOk) << first.message;
  for (double f : {0.3, 0.6}) {
    const State mid = first.trajectory.sample(f * first.duration_s);
    ASSERT_GT(std::abs(mid.v), 0.05);
    Query re = q;
    re.start.position = mid.position;
    re.start.yaw_rad = mid.yaw;
    re.start_v_mps = mid.v;
    re.start_omega_radps = mid.omega;
    const PlanResult r = planner.plan(re);
    checkPlan(c.map, re, r, planner.config(), "replan at " + std::to_string(f));
    const State s0 = r.trajectory.sample(0.0);
    EXPECT_LT((s0.position - mid.position).norm(), 0.01);
    EXPECT_NEAR(s0.v, mid.v, 1e-6);
    EXPECT_NEAR(s0.omega, mid.omega, 1e-6);
    // The remaining time is no worse than what the first plan had left, give or take.
    EXPECT_LT(r.duration_s, 1.2 * (1 - f) * first.duration_s + 2.0);
  }
}

TEST(RuntimePlan, BadQueriesGetAStatusAndAMessage) {
  const auto& c = compiledScene("platform");
  const Planner planner(c.map);
  Query ok = queryOf(c.scene.queries.front());
  auto expect = [&](Query q, PlanStatus want, const char* what) {
    const PlanResult r = planner.plan(q);
    EXPECT_EQ(r.status, want) << what << ": " << r.message;
    EXPECT_FALSE(r.message.empty()) << what;
  };
  Query q = ok;
  q.start.position = Vec3(500, 500, 0);
  expect(q, PlanStatus::kStartOutsideMap, "start off every plane");
  q = ok;
  q.goal.position = Vec3(ok.goal.position.x(), ok.goal.position.y(), ok.goal.position.z() + 3.0);
  expect(q, PlanStatus::kGoalOutsideMap, "goal in mid-air");
  q = ok;
  q.start.position = Vec3(15, 1, 0);  // on the divider wall's footprint
  expect(q, PlanStatus::kStartOccupied, "start inside an obstacle");
  q = ok;
  q.goal.position = Vec3(15, 1, 0);
  expect(q, PlanStatus::kGoalOccupied, "goal inside an obstacle");
  q = ok;
  q.start.position.x() = std::nan("");
  expect(q, PlanStatus::kInvalidInput, "NaN start");
  q = ok;
  q.goal.yaw_rad = std::nan("");
  expect(q, PlanStatus::kInvalidInput, "NaN goal yaw");
  q = ok;
  q.deadline = std::chrono::steady_clock::now();
  expect(q, PlanStatus::kTimedOut, "deadline already passed");
  {
    // A deadline during the work: either the plan is timed out, or it was finished (ok) by
    // then. The solver is fast enough that no fixed budget forces the first outcome, and the
    // machine is shared: no timed assertion here.
    q = ok;
    q.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(2);
    const PlanResult r = planner.plan(q);
    EXPECT_TRUE(r.status == PlanStatus::kTimedOut || r.status == PlanStatus::kOk) << r.message;
    EXPECT_FALSE(r.message.empty());
  }
  // Unreachable: the same map without its graph.
  Map cut = c.map;
  cut.edges.clear();
  cut.vertices.clear();
  const Planner cut_planner(cut);
  q = ok;
  q.goal.position = Vec3(28, 5, 0);
  const PlanResult r = cut_planner.plan(q);
  EXPECT_EQ(r.status, PlanStatus::kNoValidPath) << r.message;
  // A plan whose trajectory crosses a limit between the optimiser's nodes is not ok: here the
  // margins are off, the nodes sparse and the repair solve off, so it cuts the corner of the
  // top level's wall; the status names the limit, by how much, when and where.
  {
    const auto& ml = compiledScene("multilayer");
    PlannerConfig loose;
    loose.optimizer.constraint_margin = 0.0;
    loose.optimizer.clearance_margin_m = 0.0;
    loose.optimizer.simpson_intervals = 8;
    loose.optimizer.repair_tolerance = 1.0;
    // With the clearance rows' curvature in the Hessian (optimizer.esdf_curvature_stencil_cells
    // 2) this config does not converge at all (500 iterations, the last iterate inside the top
    // level's wall): not ok either, and named.
    PlannerConfig curved_config = loose;
    curved_config.optimizer.esdf_curvature_stencil_cells = 2;
    const PlanResult curved = Planner(ml.map, curved_config).plan(queryOf(ml.scene.queries.front()));
    EXPECT_NE(curved.status, PlanStatus::kOk) << curved.message;
    EXPECT_FALSE(curved.message.empty());
    // Without it (the default), it converges and cuts the corner between the nodes.
    loose.optimizer.esdf_curvature_stencil_cells = 0;
    const PlanResult v = Planner(ml.map, loose).plan(queryOf(ml.scene.queries.front()));
    EXPECT_EQ(v.status, PlanStatus::kConstraintViolated) << v.message;
    EXPECT_GT(v.check.worstViolation(), loose.optimizer.check_tolerance);
    EXPECT_NE(v.message.find(v.check.worstName()), std::string::npos) << v.message;
    EXPECT_NE(v.message.find(" at t = "), std::string::npos) << v.message;
    EXPECT_NE(v.message.find("on plane"), std::string::npos) << v.message;
  }
  // A bad config is refused at construction.
  PlannerConfig bad;
  bad.robot.v_max_mps = -1;
  EXPECT_THROW(Planner(c.map, bad), Error);
}

// Eight threads plan on one map at once (every named query of two scenes, twice over): each
// result is the serial one, to the last bit of the duration and the iteration count.
TEST(RuntimePlan, EightThreadsOnOneMapGiveTheSerialResults) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  std::vector<Query> queries;
  for (const scenes::QuerySpec& qs : c.scene.queries) queries.push_back(queryOf(qs));
  std::vector<PlanResult> serial;
  for (const Query& q : queries) {
    serial.push_back(planner.plan(q));
    ASSERT_EQ(serial.back().status, PlanStatus::kOk) << serial.back().message;
  }
  const int threads = 8;
  std::vector<PlanResult> parallel(static_cast<std::size_t>(threads));
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i)
    pool.emplace_back([&, i] { parallel[static_cast<std::size_t>(i)] = planner.plan(queries[static_cast<std::size_t>(i) % queries.size()]); });
  for (auto& t : pool) t.join();
  for (int i = 0; i < threads; ++i) {
    const PlanResult& a = parallel[static_cast<std::size_t>(i)];
    const PlanResult& b = serial[static_cast<std::size_t>(i) % queries.size()];
    EXPECT_EQ(a.status, PlanStatus::kOk) << "thread " << i << ": " << a.message;
    EXPECT_EQ(a.iterations, b.iterations) << "thread " << i;
    EXPECT_EQ(a.duration_s, b.duration_s) << "thread " << i;
    EXPECT_EQ(a.length_m, b.length_m) << "thread " << i;
  }
}

// The condensed KKT solver against MUMPS on whole solves: the same iterations and trajectory
// (to 1e-5 of its duration and length: the two solvers round differently, and the solve stops
// once the objective changes by less than 0.1 %); and with every condensed factorisation made
// to fail (a pivot tolerance nothing passes) every matrix goes to MUMPS and the plan is still
// the same.
TEST(RuntimePlan, CondensedKktSolverMatchesMumpsAndFallsBackToIt) {
  for (const char* scene : {"multilayer", "building"}) {
    const auto& c = compiledScene(scene);
    PlannerConfig mumps_config, fallback_config;
    mumps_config.optimizer.condensed_kkt = false;
    fallback_config.optimizer.kkt_pivot_tolerance = 1e30;
    const Planner condensed(c.map), mumps(c.map, mumps_config), fallback(c.map, fallback_config);
    for (const scenes::QuerySpec& qs : c.scene.queries) {
      const std::string what = std::string(scene) + "/" + qs.name;
      const PlanResult a = condensed.plan(queryOf(qs)), b = mumps.plan(queryOf(qs)), f = fallback.plan(queryOf(qs));
      ASSERT_EQ(a.status, PlanStatus::kOk) << what << ": " << a.message;
      ASSERT_EQ(b.status, PlanStatus::kOk) << what << ": " << b.message;
      ASSERT_EQ(f.status, PlanStatus::kOk) << what << ": " << f.message;
      EXPECT_EQ(a.iterations, b.iterations) << what;
      EXPECT_NEAR(a.duration_s, b.duration_s, 1e-5 * b.duration_s) << what;
      EXPECT_NEAR(a.length_m, b.length_m, 1e-5 * b.length_m) << what;
      EXPECT_GT(a.kkt.condensed_factorizations, 0) << what;
      EXPECT_EQ(a.kkt.fallback_factorizations, 0) << what;
      EXPECT_EQ(b.kkt.condensed_factorizations + b.kkt.fallback_factorizations, 0) << what;
      EXPECT_EQ(f.kkt.condensed_factorizations, 0) << what;
      EXPECT_GT(f.kkt.fallback_factorizations, 0) << what;
      EXPECT_EQ(f.iterations, b.iterations) << what;
      EXPECT_NEAR(f.duration_s, b.duration_s, 1e-5 * b.duration_s) << what;
    }
  }
}

// The stretch case of ../shared/data: a 0.2 m voxel map of two helical ramp towers. The robot
// drives from the yard up the east tower to the top level (20.2 m), which its outer lane meets
// only through a parapet gap narrower than the robot's clearance: the way up is the inner
// lane, a tight helix whose pieces are steeper and trimmed (compiler, terrace stage).
TEST(RuntimePlanRealData, SpiralRampsFromTheYardOntoTheTopLevel) {
  REQUIRE_SHARED_DATA("spiral_ramps.pcd");
  const std::string file = testing::dataFile("spiral_ramps.pcd");
  Map map;
  compiler::CompileReport report;
  const Status s = compiler::compileFiles({file}, compiler::CompilerConfig{}, &map, &report);
  ASSERT_TRUE(s.ok()) << s.toString();
  Query q;
  q.start.position = Vec3(-15.0, -10.0, 0.2);  // the yard
  q.start.yaw_rad = 0.0;
  q.goal.position = Vec3(-20.0, -27.0, 20.2);  // the top level, between the towers
  q.goal.yaw_rad = M_PI;
  const PlannerConfig config;
  const PlanResult r = Planner(map, config).plan(q);
  std::printf("spiral_ramps yard -> top: %s, %zu planes, %.1f m, %.1f s, optimise %.0f ms, worst %.1f%% (%s)\n", toString(r.status),
              r.planes.size(), r.length_m, r.duration_s, r.timings.optimize_ms, 100 * (1 + r.check.worstViolation()),
              r.check.worstName());
  checkPlan(map, q, r, config, "spiral_ramps yard -> top");
  ASSERT_FALSE(r.planes.empty());
  EXPECT_GT(map.planes[static_cast<std::size_t>(r.planes.back())].world_from_plane.translation().z(), 20.0);
}

}  // namespace
}  // namespace planemap::runtime
