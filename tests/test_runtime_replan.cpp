// Warm-started replanning (Planner::replan): the previous solution shifted to a start on its
// trajectory reproduces that trajectory from there (the oracle: the shifted point's own
// trajectory against the previous one), a control loop replanning at 10 Hz along a plan
// converges in a few iterations each time and every plan holds every constraint, and a replan
// that cannot start from the previous solution plans afresh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <vector>

#include "compiled_scene.hpp"
#include "plan_checks.hpp"
#include "planemap/runtime/planner.hpp"
#include "warm_start.hpp"

namespace planemap::runtime {
namespace {

using planemap::testing::checkPlan;
using planemap::testing::compiledScene;
using planemap::testing::queryOf;

Query fromState(const Query& q, const State& s) {
  Query re = q;
  re.start.position = s.position;
  re.start.yaw_rad = s.yaw;
  re.start_v_mps = s.v;
  re.start_omega_radps = s.omega;
  return re;
}

// The shifted starting point, evaluated as a trajectory of the new problem, is the previous
// trajectory from t0 on: the same states at every time after the cut segment (its knots, hence
// its positions and polynomials, are the old ones), the start state at time 0, and the cut
// segment's end where the old one ended.
TEST(RuntimeReplan, TheShiftedSolutionIsThePreviousTrajectoryFromTheStart) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  const PlanResult first = planner.plan(queryOf(c.scene.queries.front()));
  ASSERT_EQ(first.status, PlanStatus::kOk) << first.message;
  const WarmStart& w = *first.warm_start;
  for (double f : {0.05, 0.37, 0.81}) {
    const double t0 = f * first.duration_s;
    const State s = first.trajectory.sample(t0);
    ShiftedStart at;
    at.t0 = t0;
    const Plane& plane = c.map.planes[static_cast<std::size_t>(s.plane)];
    at.xy = (plane.world_from_plane.inverse() * s.position).head<2>();
    at.theta = s.heading_in_plane + planeYawOffset(plane.world_from_plane);
    // θ is unwrapped along the trajectory: take the old one at t0.
    const TrajectorySegment* seg = nullptr;
    for (const TrajectorySegment& ts : first.trajectory.segments())
      if (ts.t0 <= t0) seg = &ts;
    double th = 0.0;
    for (int j = 5; j >= 0; --j) th = th * (t0 - seg->t0) + seg->theta[j];
    at.theta = th;
    at.omega = s.omega;
    at.v = s.v;
    MsProblemSpec spec;
    Shift shift;
    ASSERT_TRUE(shiftSpec(w, at, planner.config().optimizer.min_segment_duration_s, &spec, &shift)) << f;
    const MsProblem fresh(c.map, spec, planner.config().robot, planner.config().optimizer);
    const IpoptStart x = shiftedPoint(w, shift, at, fresh);
    ASSERT_EQ(static_cast<int>(x.x.size()), fresh.numVariables());
    ASSERT_EQ(static_cast<int>(x.lambda.size()), fresh.numConstraints());
    const Trajectory t = fresh.trajectory(x.x.data());
    const State s0 = t.sample(0.0);
    EXPECT_LT((s0.position - s.position).norm(), 1e-9) << f;
    EXPECT_NEAR(s0.v, s.v, 1e-9) << f;
    EXPECT_NEAR(s0.omega, s.omega, 1e-9) << f;
    const double cut = t.segments().front().duration;
    EXPECT_NEAR(t.duration(), first.duration_s - t0, 1e-9) << f;
    for (double dt = cut; dt <= t.duration(); dt += 0.37) {
      const State a = t.sample(dt), b = first.trajectory.sample(t0 + dt);
      ASSERT_LT((a.position - b.position).norm(), 1e-6) << f << " at " << dt;
      ASSERT_NEAR(a.v, b.v, 1e-9) << f << " at " << dt;
      ASSERT_NEAR(a.omega, b.omega, 1e-9) << f << " at " << dt;
    }
    // Every multiplier of a kept row is the old one (the same kind, node and variant of the
    // same old segment); at least the shooting rows of every kept segment are kept.
    int carried = 0;
    for (double l : x.lambda) carried += l != 0.0;
    EXPECT_GE(carried, 2 * (fresh.numSegments() - 1)) << f;
  }
}

// A control loop at 10 Hz: the robot drives 0.1 s along the current plan, then replans from
// where it is. Every replan starts from the previous solution, holds every constraint and
// converges in a few iterations.
TEST(RuntimeReplan, AControlLoopAtTenHertzConvergesInAFewIterations) {
  for (const char* scene : {"multilayer", "building"}) {
    const auto& c = compiledScene(scene);
    const Planner planner(c.map);
    const Query q = queryOf(c.scene.queries.front());
    PlanResult current = planner.plan(q);
    ASSERT_EQ(current.status, PlanStatus::kOk) << current.message;
    int total = 0, most = 0;
    const int cycles = 30;
    for (int i = 0; i < cycles; ++i) {
      const Query re = fromState(q, current.trajectory.sample(0.1));
      const PlanResult next = planner.replan(re, current);
      const std::string what = std::string(scene) + " replan " + std::to_string(i);
      ASSERT_TRUE(next.warm_started) << what << ": " << next.message;
      checkPlan(c.map, re, next, planner.config(), what);
      const State s0 = next.trajectory.sample(0.0);
      EXPECT_NEAR(s0.v, re.start_v_mps, 1e-6) << what;
      EXPECT_NEAR(s0.omega, re.start_omega_radps, 1e-6) << what;
      total += next.iterations;
      most = std::max(most, next.iterations);
      current = next;
    }
    std::printf("%s: %d replans, %.1f iterations on average, at most %d\n", scene, cycles, double(total) / cycles, most);
    EXPECT_LE(total, 8 * cycles) << scene;
  }
}

// A warm replan stops after warm_stall_iterations stalled feasible iterates (2; the cold solve's
// stall_iterations was 3 until issue 15's fifth session, and is 2 now): along the route each
// replan takes fewer iterations than with 3 in total, none more, and gives the same trajectory to
// 0.5 % of its duration.
TEST(RuntimeReplan, AWarmReplanStopsAfterItsOwnStallCount) {
  const auto& c = compiledScene("multilayer");
  PlannerConfig three;
  three.optimizer.warm_stall_iterations = 3;
  const Planner planner(c.map), planner3(c.map, three);
  ASSERT_EQ(planner.config().optimizer.warm_stall_iterations, 2);
  const Query q = queryOf(c.scene.queries.front());
  const PlanResult first = planner.plan(q);
  ASSERT_EQ(first.status, PlanStatus::kOk) << first.message;
  int total2 = 0, total3 = 0;
  for (double t : {0.1, 2.0, 5.0, 10.0, 20.0}) {
    const Query re = fromState(q, first.trajectory.sample(t));
    const PlanResult a = planner.replan(re, first), b = planner3.replan(re, first);
    const std::string what = "from t = " + std::to_string(t);
    ASSERT_TRUE(a.warm_started && b.warm_started) << what;
    ASSERT_EQ(a.status, PlanStatus::kOk) << what << ": " << a.message;
    ASSERT_EQ(b.status, PlanStatus::kOk) << what << ": " << b.message;
    EXPECT_LE(a.iterations, b.iterations) << what;
    EXPECT_NEAR(a.duration_s, b.duration_s, 0.005 * b.duration_s) << what;
    total2 += a.iterations;
    total3 += b.iterations;
  }
  EXPECT_LT(total2, total3);
}

// A warm replan holds the barrier at warm_mu_init (warm_monotone_barrier) instead of letting the
// adaptive oracle choose it at every iteration: over a control loop at 10 Hz along multilayer's
// low_to_high it takes no more iterations at the median and about as many in total (here 67
// against 68), and each replan gives the adaptive one's trajectory to 0.5 % of its duration and
// keeps every limit.
TEST(RuntimeReplan, AWarmReplanHoldsItsBarrierParameter) {
  const auto& c = compiledScene("multilayer");
  PlannerConfig adaptive_config;
  adaptive_config.optimizer.warm_monotone_barrier = false;
  const Planner planner(c.map), adaptive(c.map, adaptive_config);
  ASSERT_TRUE(planner.config().optimizer.warm_monotone_barrier);
  const Query q = queryOf(c.scene.queries.front());
  PlanResult current = planner.plan(q);
  ASSERT_EQ(current.status, PlanStatus::kOk) << current.message;
  std::vector<int> monotone_iterations, adaptive_iterations;
  for (int i = 0; i < 20; ++i) {
    const Query re = fromState(q, current.trajectory.sample(0.1));
    const PlanResult a = planner.replan(re, current), b = adaptive.replan(re, current);
    const std::string what = "replan " + std::to_string(i);
    ASSERT_TRUE(a.warm_started && b.warm_started) << what;
    ASSERT_EQ(a.status, PlanStatus::kOk) << what << ": " << a.message;
    ASSERT_EQ(b.status, PlanStatus::kOk) << what << ": " << b.message;
    checkPlan(c.map, re, a, planner.config(), what);
    EXPECT_NEAR(a.duration_s, b.duration_s, 0.005 * b.duration_s) << what;
    monotone_iterations.push_back(a.iterations);
    adaptive_iterations.push_back(b.iterations);
    current = a;
  }
  auto median = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto total = [](const std::vector<int>& v) { return std::accumulate(v.begin(), v.end(), 0); };
  std::printf("20 replans: the barrier held %d iterations (median %d), the adaptive one %d (median %d)\n",
              total(monotone_iterations), median(monotone_iterations), total(adaptive_iterations), median(adaptive_iterations));
  EXPECT_LE(median(monotone_iterations), median(adaptive_iterations));
  EXPECT_LE(total(monotone_iterations), total(adaptive_iterations) * 11 / 10);
}

TEST(RuntimeReplan, PlansAfreshWhenThePreviousSolutionDoesNotApply) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  const Query q = queryOf(c.scene.queries.front());
  const PlanResult first = planner.plan(q);
  ASSERT_EQ(first.status, PlanStatus::kOk) << first.message;
  // Another goal.
  Query other = fromState(q, first.trajectory.sample(2.0));
  other.goal = queryOf(c.scene.queries.back()).goal;
  PlanResult r = planner.replan(other, first);
  EXPECT_FALSE(r.warm_started);
  checkPlan(c.map, other, r, planner.config(), "another goal");
  // A start 1 m off the trajectory.
  Query off = fromState(q, first.trajectory.sample(2.0));
  off.start.position += Vec3(0.0, 1.0, 0.0);
  off.start_v_mps = off.start_omega_radps = 0.0;
  r = planner.replan(off, first);
  EXPECT_FALSE(r.warm_started);
  checkPlan(c.map, off, r, planner.config(), "start off the trajectory");
  // No previous solution (a failed plan carries none).
  PlanResult failed;
  r = planner.replan(fromState(q, first.trajectory.sample(2.0)), failed);
  EXPECT_FALSE(r.warm_started);
  EXPECT_EQ(r.status, PlanStatus::kOk) << r.message;
}

}  // namespace
}  // namespace planemap::runtime
