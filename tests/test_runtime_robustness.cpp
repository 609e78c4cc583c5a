// The runtime against absurd inputs (issue 16, item 5): ESDF lookups at NaN, infinity and
// 1e300 m stay inside the grid; a route that would need more segments than the configured
// bound is refused before its problem is built, also on a map that bypassed the loader; the
// deadline is kept in every phase, serially and on eight threads; ok means every limit holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <thread>
#include <vector>

#include "compiled_scene.hpp"
#include "plan_checks.hpp"
#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/planner.hpp"
#include "planemap/runtime/trajectory_check.hpp"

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

using Clock = std::chrono::steady_clock;

double msBetween(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

/// Where a timed-out plan says its deadline passed ("during the optimisation", "while the
/// problem was built", ...).
std::string phaseOf(const std::string& message) {
  for (const std::string lead : {"the deadline passed ", "the deadline had passed "}) {
    if (message.rfind(lead, 0) == 0) {
      const std::string rest = message.substr(lead.size());
      return rest.substr(0, rest.find(" ("));
    }
  }
  return "? " + message;
}

// Deadlines swept over a plan's whole duration: each result is ok or timed out and back soon
// after its deadline (Ipopt checks it every iteration; nothing is evaluated once it has
// passed), a timed-out one saying where the deadline passed.
TEST(RuntimeRobustness, DeadlinesDuringTheOptimisationAreKept) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  const Query base = queryOf(c.scene.queries.back());
  auto t0 = Clock::now();
  const PlanResult full = planner.plan(base);
  const double total_ms = msBetween(t0, Clock::now());
  ASSERT_EQ(full.status, PlanStatus::kOk) << full.message;
  const double per_iteration_ms = (full.timings.optimize_ms - full.timings.guess_ms - full.timings.build_ms) /
                                  std::max(1, full.iterations);
  std::printf("full plan: %.1f ms (search %.1f, guess %.1f, build %.1f, optimise %.1f), %d segments, %d iterations, "
              "%.2f ms each\n",
              total_ms, full.timings.search_ms, full.timings.guess_ms, full.timings.build_ms, full.timings.optimize_ms,
              full.segments, full.iterations, per_iteration_ms);
  const int steps = 30;
  std::map<std::string, int> where;
  double worst_late_ms = 0.0;
  int ok = 0;
  for (int k = 0; k < steps; ++k) {
    Query q = base;
    q.deadline = Clock::now() + std::chrono::microseconds(static_cast<long>(1e3 * total_ms * k / steps));
    const PlanResult r = planner.plan(q);
    const auto back = Clock::now();
    if (r.status == PlanStatus::kOk) {
      ++ok;
      continue;
    }
    ASSERT_EQ(r.status, PlanStatus::kTimedOut) << r.message;
    ++where[phaseOf(r.message)];
    worst_late_ms = std::max(worst_late_ms, msBetween(q.deadline, back));
  }
  for (const auto& [phase, n] : where) std::printf("  timed out %s: %d\n", phase.c_str(), n);
  std::printf("  ok: %d; the latest timed-out result came %.2f ms after its deadline\n", ok, worst_late_ms);
  // Within two of the solver's iterations and 10 ms for the rest (the machine is shared).
  EXPECT_LT(worst_late_ms, 10.0 + 2.0 * per_iteration_ms);
  EXPECT_GT(where["during the optimisation"], 0);
  for (const auto& [phase, n] : where) EXPECT_EQ(phase.find('?'), std::string::npos) << phase;
}

// A problem at the segment bound's scale (1 cm segments: thousands of them): the deadline
// is checked after the initial guess, after the problem is built and after its starting point
// is computed, so a deadline inside those steps comes back within the longest of them, named
// (before, the first check after the search was at the end of Ipopt's first iteration, which
// at this size takes hundreds of milliseconds).
TEST(RuntimeRobustness, DeadlinesWhileTheProblemIsBuiltAreKept) {
  const auto& c = compiledScene("multilayer");
  PlannerConfig config;
  config.optimizer.segment_length_m = 0.01;
  config.optimizer.max_segment_length_m = 0.02;
  const Planner planner(c.map, config);
  const Query base = queryOf(c.scene.queries.back());
  Query probe = base;
  auto t0 = Clock::now();
  probe.deadline = t0 + std::chrono::seconds(5);
  const PlanResult r0 = planner.plan(probe);
  ASSERT_EQ(r0.status, PlanStatus::kTimedOut) << r0.message;
  ASSERT_EQ(phaseOf(r0.message), "during the optimisation") << r0.message;
  const double before_ms = r0.timings.locate_ms + r0.timings.search_ms;
  const double window_ms = r0.timings.guess_ms + r0.timings.build_ms;
  const double longest_ms = std::max(r0.timings.guess_ms, r0.timings.build_ms);
  std::printf("%d segments, %d variables: search %.1f ms, guess %.1f ms, build and starting point %.1f ms\n", r0.segments,
              r0.variables, r0.timings.search_ms, r0.timings.guess_ms, r0.timings.build_ms);
  const int steps = 16;
  std::map<std::string, int> where;
  double worst_late_ms = 0.0, worst_in_ipopt_ms = 0.0;
  for (int k = 0; k <= steps; ++k) {
    Query q = base;
    q.deadline = Clock::now() + std::chrono::microseconds(static_cast<long>(1e3 * (before_ms + window_ms * k / steps)));
    const PlanResult r = planner.plan(q);
    const auto back = Clock::now();
    ASSERT_EQ(r.status, PlanStatus::kTimedOut) << r.message;
    const std::string phase = phaseOf(r.message);
    ++where[phase];
    // Ipopt looks at the deadline once an iteration; at this size its first (with the
    // initial multipliers) takes hundreds of ms: reported, not bounded here.
    double& worst = phase == "during the optimisation" ? worst_in_ipopt_ms : worst_late_ms;
    worst = std::max(worst, msBetween(q.deadline, back));
  }
  for (const auto& [phase, n] : where) std::printf("  timed out %s: %d\n", phase.c_str(), n);
  std::printf("  the latest before Ipopt came %.2f ms after its deadline (the longest unchecked step %.1f ms); in "
              "Ipopt %.2f ms\n",
              worst_late_ms, longest_ms, worst_in_ipopt_ms);
  // A deadline checked only once Ipopt runs would come back as late as Ipopt's first iteration
  // (the worst in-Ipopt lateness measured here, hundreds of ms); checked after each step it
  // comes back within the longest step. Wall clock on a shared machine: a load spike can add
  // tens of ms to either (22 ms against a 21 ms bound was seen), so the bound is the larger of
  // the step bound and half the in-Ipopt lateness of the same run, which the load scales alike.
  EXPECT_LT(worst_late_ms, std::max(15.0 + longest_ms, 0.5 * worst_in_ipopt_ms));
  EXPECT_GT(where["while the initial guess was made"] + where["while the problem was built"] +
                where["while the problem's starting point was computed"] + where["before the problem was built"],
            0);
  for (const auto& [phase, n] : where) EXPECT_EQ(phase.find('?'), std::string::npos) << phase;
}

// Eight threads plan at once, first without a deadline (how fast a plan and an iteration run
// when the threads share the cores), then with deadlines inside their plans: every result is
// ok or timed out, and the timed-out ones come back within two of those iterations (and 20 ms)
// of their deadlines at the median, all within half a plan. The planner holds no lock; Ipopt serialises its calls into MUMPS with a
// process-wide mutex, which the condensed KKT solver's fallback alone uses (counted).
TEST(RuntimeRobustness, EightThreadsKeepTheirDeadlines) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  const Query base = queryOf(c.scene.queries.back());
  const int threads = 8, rounds = 5;
  auto onThreads = [&](auto&& body) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(body, t);
    for (std::thread& th : pool) th.join();
  };
  std::vector<double> plan_ms(threads), iteration_ms(threads);
  long fallbacks = 0;
  std::vector<long> fallback(threads, 0);
  onThreads([&](int t) {
    const auto t0 = Clock::now();
    const PlanResult r = planner.plan(base);
    plan_ms[static_cast<std::size_t>(t)] = msBetween(t0, Clock::now());
    iteration_ms[static_cast<std::size_t>(t)] = r.timings.optimize_ms / std::max(1, r.iterations);
    fallback[static_cast<std::size_t>(t)] = r.kkt.fallback_factorizations;
    EXPECT_EQ(r.status, PlanStatus::kOk) << r.message;
  });
  const double shared_plan_ms = *std::max_element(plan_ms.begin(), plan_ms.end());
  const double shared_iteration_ms = *std::max_element(iteration_ms.begin(), iteration_ms.end());
  for (long f : fallback) fallbacks += f;
  std::vector<double> late(static_cast<std::size_t>(threads * rounds), 0.0);
  std::vector<PlanStatus> status(late.size(), PlanStatus::kInvalidInput);
  onThreads([&](int t) {
    for (int k = 0; k < rounds; ++k) {
      Query q = base;
      q.deadline = Clock::now() + std::chrono::microseconds(static_cast<long>(1e3 * shared_plan_ms * (0.1 + 0.2 * k)));
      const PlanResult r = planner.plan(q);
      const std::size_t i = static_cast<std::size_t>(t * rounds + k);
      late[i] = msBetween(q.deadline, Clock::now());
      status[i] = r.status;
    }
  });
  std::vector<double> timed_out_late;
  for (std::size_t i = 0; i < late.size(); ++i) {
    EXPECT_TRUE(status[i] == PlanStatus::kOk || status[i] == PlanStatus::kTimedOut) << toString(status[i]);
    if (status[i] == PlanStatus::kTimedOut) timed_out_late.push_back(late[i]);
  }
  ASSERT_FALSE(timed_out_late.empty());
  std::sort(timed_out_late.begin(), timed_out_late.end());
  const double median = timed_out_late[timed_out_late.size() / 2], worst = timed_out_late.back();
  std::printf("8 threads on %u cores: a plan %.1f ms, an iteration %.2f ms (shared), %ld MUMPS fallbacks; %zu plans with "
              "deadlines: %zu timed out, %.2f ms after the deadline at the median, the latest %.2f ms\n",
              std::thread::hardware_concurrency(), shared_plan_ms, shared_iteration_ms, fallbacks, late.size(),
              timed_out_late.size(), median, worst);
  // Typically within two iterations; the latest within half a plan (a thread preempted on a
  // loaded machine waits for a core, not for other threads' plans: a lock held over a solve,
  // as before 1bf54f0, made threads wait for several).
  EXPECT_LT(median, 20.0 + 2.0 * shared_iteration_ms);
  EXPECT_LT(worst, 20.0 + 0.5 * shared_plan_ms);
}

// ok means every limit sampled at 50 Hz holds within 1 % (issue 16, item 8): no config can
// widen that (a wider check_tolerance is refused), and a plan that crosses a limit by more is
// constraint_violated (RuntimePlan.StatusesAreNamed has one).
TEST(RuntimeRobustness, NoConfigLetsOkMeanALimitCrossedByMoreThanOnePercent) {
  PlannerConfig config;
  EXPECT_TRUE(validatePlannerConfig(config).ok());
  config.optimizer.check_tolerance = 0.01;
  EXPECT_TRUE(validatePlannerConfig(config).ok());
  config.optimizer.check_tolerance = 0.011;
  const Status s = validatePlannerConfig(config);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("optimizer.check_tolerance must be in [0, 0.01]"), std::string::npos) << s.message();
  const auto& c = compiledScene("multilayer");
  EXPECT_THROW(Planner(c.map, config), Error);
  // Every named query of the scene planned ok keeps every sampled limit within 1 %.
  const Planner planner(c.map);
  for (const auto& named : c.scene.queries) {
    const PlanResult r = planner.plan(queryOf(named));
    ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
    EXPECT_LE(checkTrajectory(r.trajectory, c.map, planner.config().robot, 50.0).worstViolation(), 0.01);
  }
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
