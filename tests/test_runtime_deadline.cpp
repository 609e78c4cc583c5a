// Planning bounded by its stop condition (issue 16, item 4): the deadline and the cancel flag
// are looked at inside the search's loops (and its A*), inside the initial guess, while
// waiting for the MUMPS lock, and once more before a plan is called ok, so that a plan is
// never ok after its deadline. Each test fails if its check is missing: a search or a guess
// that never looked would finish and say ok; a wait on Ipopt's own mutex would not say where.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <thread>
#include <vector>

#include "compiled_scene.hpp"
#include "initial_guess.hpp"
#include "mumps_lock.hpp"
#include "plan_checks.hpp"
#include "planemap/common/grid_search.hpp"
#include "planemap/runtime/graph_search.hpp"
#include "planemap/runtime/planner.hpp"

namespace planemap::runtime {
namespace {

using planemap::testing::compiledScene;
using planemap::testing::queryOf;
using Clock = std::chrono::steady_clock;

/// A free square plane `cells` x `cells` at 0.1 m (ESDF 5 m everywhere), frame = world.
Plane openPlane(int cells, const Vec3& origin) {
  Plane p;
  p.world_from_plane = Isometry3::Identity();
  p.world_from_plane.translation() = origin;
  p.grid.rows = p.grid.cols = cells;
  p.grid.resolution_m = 0.1;
  p.grid.origin_m = Vec2::Zero();
  p.grid.states.assign(p.grid.size(), 1);
  p.grid.esdf_m.assign(p.grid.size(), 5.0f);
  const double side = 0.1 * cells;
  p.polygon = {Vec2(0, 0), Vec2(side, 0), Vec2(side, side), Vec2(0, side)};
  return p;
}

/// A graph too big to search in a millisecond: a 60 m plane and a 10 m one beside it, joined
/// along x = 59.5 m by `vertices` vertices (the search runs an A* across the big plane from the
/// start to each, and one on the small plane from the goal to each).
Map hugeGraph(int vertices) {
  Map map;
  map.planes.push_back(openPlane(600, Vec3::Zero()));
  map.planes.push_back(openPlane(100, Vec3(55.0, 0.0, 0.0)));
  Connection c;
  c.plane_a = 0;
  c.plane_b = 1;
  c.endpoint0 = Vec3(59.5, 0.0, 0.0);
  c.endpoint1 = Vec3(59.5, 10.0, 0.0);
  map.connections.push_back(c);
  for (int v = 0; v < vertices; ++v) {
    GraphVertex gv;
    gv.connection = 0;
    gv.position = Vec3(59.5, 1.0 + 8.0 * v / vertices, 0.0);
    map.vertices.push_back(gv);
  }
  return map;
}

Location at(const Map& map, int plane, const Vec3& world) {
  Location l;
  l.plane = plane;
  l.world = world;
  l.plane_xy = (map.planes[static_cast<std::size_t>(plane)].world_from_plane.inverse() * world).head<2>();
  return l;
}

TEST(RuntimeDeadline, TheGridSearchGivesUpWhenItsStopSaysSo) {
  const Plane p = openPlane(1000, Vec3::Zero());
  const int from = 0, to = static_cast<int>(p.grid.size()) - 1;
  std::vector<int> cells;
  ASSERT_TRUE(std::isfinite(gridShortestPath(p.grid, from, to, 0.3, &cells)));
  ASSERT_FALSE(cells.empty());
  int calls = 0;
  const double d = gridShortestPath(p.grid, from, to, 0.3, &cells, [&]() { return ++calls == 3; });
  EXPECT_FALSE(std::isfinite(d));
  EXPECT_TRUE(cells.empty());
  EXPECT_EQ(calls, 3);  // asked every kGridSearchStopInterval expansions, stopped at once
  // The per-thread workspace is clean again: the same search without a stop finds the path.
  EXPECT_TRUE(std::isfinite(gridShortestPath(p.grid, from, to, 0.3, &cells)));
}

TEST(RuntimeDeadline, AHugeGraphWithAMillisecondDeadlineIsTimedOutNotSearched) {
  const Map map = hugeGraph(300);
  const Location s = at(map, 0, Vec3(1.0, 55.0, 0.0)), g = at(map, 1, Vec3(63.0, 5.0, 0.0));
  SearchConfig config;
  PlanStop stop;
  stop.deadline = Clock::now() + std::chrono::milliseconds(1);
  SearchResult r;
  r.cost_m = -1.0;
  EXPECT_EQ(searchPath(map, s, g, config, &r, stop), PlanStatus::kTimedOut);
  EXPECT_EQ(r.cost_m, -1.0);  // left as it was
  std::atomic<bool> cancel{true};
  PlanStop cancelled;
  cancelled.cancel = &cancel;
  EXPECT_EQ(searchPath(map, s, g, config, &r, cancelled), PlanStatus::kCancelled);
  // Unstopped, the same search finds its path (over 600 in-plane legs).
  ASSERT_EQ(searchPath(map, s, g, config, &r), PlanStatus::kOk);
  EXPECT_EQ(r.planes, (std::vector<int>{0, 1}));
}

TEST(RuntimeDeadline, APastDeadlineOrASetCancelStopsThePlanBeforeAnyIteration) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  Query q = queryOf(c.scene.queries.back());
  const PlanResult ok = planner.plan(q);
  ASSERT_EQ(ok.status, PlanStatus::kOk) << ok.message;
  q.deadline = Clock::now() - std::chrono::milliseconds(1);
  for (const PlanResult& r : {planner.plan(q), planner.replan(q, ok)}) {
    EXPECT_EQ(r.status, PlanStatus::kTimedOut) << r.message;
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.message, "the deadline had passed before planning started");
  }
  std::atomic<bool> cancel{true};
  q.deadline = Clock::time_point::max();
  q.cancel = &cancel;
  for (const PlanResult& r : {planner.plan(q), planner.replan(q, ok)}) {
    EXPECT_EQ(r.status, PlanStatus::kCancelled) << r.message;
    EXPECT_EQ(r.iterations, 0);
    EXPECT_STREQ(toString(r.status), "cancelled");
  }
}

TEST(RuntimeDeadline, TheInitialGuessLooksAtItsStop) {
  const auto& c = compiledScene("multilayer");
  const Query q = queryOf(c.scene.queries.back());
  PlannerConfig config;
  const PlanResult r = Planner(c.map, config).plan(q);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  // The guess's input rebuilt from the plan's search, as the planner does (one line a part).
  GuessInput in;
  in.planes = r.search.planes;
  std::size_t i = 0;
  for (std::size_t p = 0; p < in.planes.size(); ++p) {
    const Plane& pl = c.map.planes[static_cast<std::size_t>(in.planes[p])];
    Vec2List line;
    for (; i < r.search.path.size() && r.search.path_plane[i] == in.planes[p]; ++i)
      line.push_back((pl.world_from_plane.inverse() * r.search.path[i]).head<2>());
    in.polylines.push_back(line);
  }
  for (int v : r.search.vertices) {
    in.connections.push_back(c.map.vertices[static_cast<std::size_t>(v)].connection);
    in.eta.push_back(0.5);
  }
  const InitialGuess made = makeInitialGuess(c.map, in, config);
  ASSERT_EQ(made.stopped, PlanStatus::kOk);
  ASSERT_FALSE(made.segments_per_part.empty());
  PlanStop past;
  past.deadline = Clock::now() - std::chrono::milliseconds(1);
  const InitialGuess late = makeInitialGuess(c.map, in, config, past);
  EXPECT_EQ(late.stopped, PlanStatus::kTimedOut);
  EXPECT_TRUE(late.segments_per_part.empty());
  std::atomic<bool> cancel{true};
  PlanStop cancelled;
  cancelled.cancel = &cancel;
  EXPECT_EQ(makeInitialGuess(c.map, in, config, cancelled).stopped, PlanStatus::kCancelled);
}

// Deadlines swept densely over the end of a plan (Ipopt's last iterations, the evaluation of
// the solution, its 50 Hz check and any repair solve): an ok result was decided before its
// deadline, every other one is timed out.
TEST(RuntimeDeadline, NoPlanIsOkAfterItsDeadline) {
  const auto& c = compiledScene("multilayer");
  const Planner planner(c.map);
  const Query base = queryOf(c.scene.queries.back());
  const auto t0 = Clock::now();
  const PlanResult full = planner.plan(base);
  const double total_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  ASSERT_EQ(full.status, PlanStatus::kOk) << full.message;
  std::map<std::string, int> statuses;
  const int steps = 40;
  for (int k = 0; k < steps; ++k) {
    Query q = base;
    q.deadline = Clock::now() + std::chrono::microseconds(static_cast<long>(total_us * (0.6 + 0.6 * k / steps)));
    const PlanResult r = planner.plan(q);
    ++statuses[toString(r.status)];
    ASSERT_TRUE(r.status == PlanStatus::kOk || r.status == PlanStatus::kTimedOut) << r.message;
    if (r.status == PlanStatus::kOk) {
      EXPECT_LE(r.decided_at, q.deadline) << r.message;
    }
    EXPECT_NE(r.decided_at, Clock::time_point{}) << r.message;
  }
  for (const auto& [s, n] : statuses) std::printf("  %s: %d\n", s.c_str(), n);
}

TEST(RuntimeDeadline, AThreadWaitingForTheMumpsLockStopsAtItsDeadlineOrCancel) {
  auto held = std::make_unique<MumpsLock>(PlanStop{});
  ASSERT_TRUE(held->owns());
  std::thread waiter([] {
    PlanStop stop;
    stop.deadline = Clock::now() + std::chrono::milliseconds(20);
    const MumpsLock lock(stop);
    EXPECT_FALSE(lock.owns());
    EXPECT_EQ(lock.stopped(), PlanStatus::kTimedOut);
  });
  waiter.join();
  std::atomic<bool> cancel{false};
  std::thread cancelled([&] {
    PlanStop stop;
    stop.cancel = &cancel;
    const MumpsLock lock(stop);  // no deadline: waits until the flag is set
    EXPECT_FALSE(lock.owns());
    EXPECT_EQ(lock.stopped(), PlanStatus::kCancelled);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  cancel = true;
  cancelled.join();
  held.reset();
  PlanStop stop;
  stop.deadline = Clock::now() + std::chrono::seconds(10);
  EXPECT_TRUE(MumpsLock(stop).owns());
}

// Every KKT system to MUMPS (a pivot tolerance no condensed pivot meets) while another thread
// holds the MUMPS lock: the plan waits there and comes back timed out, saying so, instead of
// waiting for the lock past its deadline (Ipopt's own mutex cannot be waited on that way).
TEST(RuntimeDeadline, APlanWaitingForMumpsIsTimedOutAtItsDeadline) {
  const auto& c = compiledScene("multilayer");
  PlannerConfig config;
  config.optimizer.kkt_pivot_tolerance = 1e300;
  const Planner planner(c.map, config);
  Query q = queryOf(c.scene.queries.back());
  const PlanResult free_run = planner.plan(q);
  EXPECT_GT(free_run.kkt.fallback_factorizations, 0) << free_run.message;
  // The lock is held by another thread (a mutex's owner may not try_lock it), until the plan
  // is back; the deadline leaves the search and the guess seconds to reach the first MUMPS call.
  std::atomic<bool> locked{false}, release{false};
  std::thread holder([&] {
    const MumpsLock held{PlanStop{}};
    locked.store(true);
    while (!release.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  while (!locked.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  q.deadline = Clock::now() + std::chrono::seconds(3);
  const PlanResult r = planner.plan(q);
  release.store(true);
  holder.join();
  EXPECT_EQ(r.status, PlanStatus::kTimedOut) << r.message;
  EXPECT_NE(r.message.find("while waiting for the MUMPS lock"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace planemap::runtime
