// The soak (issue 16, item 4): THREADS threads plan random queries on one compiled map for
// SECONDS: start and goal on random Safe cells of random planes, random deadlines, cancels set
// from another thread at random times, and warm replans along ok trajectories. Every ok result
// is sampled at 50 Hz against every limit (checkTrajectory) and its ends against the query; an
// ok decided after its deadline or after its cancel is a wrong ok too. A plan back more than
// 5 ms after its deadline is a missed deadline; resident memory is read from /proc/self/statm
// at the start and the end. Prints a markdown section.
//
//   planemap-bench-soak [--seconds 600] [--threads 8] [--seed 1] [--scene multilayer] [--check]
//
// --check: exit 1 unless there is no wrong ok (the short ctest runs it so; no timing is asserted).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <new>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "planemap/common/guarded_main.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/runtime/locate.hpp"
#include "planemap/runtime/planner.hpp"
#include "planemap/runtime/trajectory_check.hpp"
#include "scene.hpp"

namespace rt = planemap::runtime;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  double seconds = 600.0;
  int threads = 8;
  unsigned seed = 1;
  std::string scene = "multilayer";
  bool check = false;
};

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--check") o->check = true;
    else if (a == "--seconds" && (v = value())) o->seconds = std::atof(v);
    else if (a == "--threads" && (v = value())) o->threads = std::atoi(v);
    else if (a == "--seed" && (v = value())) o->seed = static_cast<unsigned>(std::atol(v));
    else if (a == "--scene" && (v = value())) o->scene = v;
    else return false;
  }
  return o->seconds > 0 && o->threads >= 1 && o->threads <= 256;
}

bool compileScene(const std::string& name, planemap::Map* map) {
  std::string text;
  planemap::scenes::Scene scene;
  if (!planemap::scenes::builtinSceneText(name, &text) || !planemap::scenes::parseScene(text, name, &scene).ok())
    return false;
  planemap::scenes::SampleConfig sc;
  sc.density_per_m2 = scene.density_per_m2;
  sc.noise_m = scene.noise_m;
  std::vector<Eigen::Vector3f> pts;
  if (!planemap::scenes::sampleScene(scene, sc, &pts).ok()) return false;
  planemap::compiler::PointCloud cloud;
  cloud.points.assign(pts.begin(), pts.end());
  planemap::compiler::CompileReport report;
  return planemap::compiler::compileCloud(cloud, planemap::compiler::CompilerConfig{}, map, &report).ok();
}

/// Resident memory [MB] (/proc/self/statm's second field, in pages).
double residentMb() {
  std::ifstream f("/proc/self/statm");
  long size = 0, resident = 0;
  f >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}

/// The Safe cells a robot can stand on (ESDF at least the search's clearance), per plane, as
/// world points; planes without any are left out.
std::vector<std::vector<planemap::Vec3>> standingPoints(const planemap::Map& map, double clearance_m) {
  std::vector<std::vector<planemap::Vec3>> out;
  for (const planemap::Plane& p : map.planes) {
    std::vector<planemap::Vec3> pts;
    for (int r = 0; r < p.grid.rows; ++r)
      for (int c = 0; c < p.grid.cols; ++c) {
        const std::size_t k = p.grid.index(r, c);
        if (p.grid.states[k] != static_cast<std::uint8_t>(planemap::CellState::kSafe) || p.grid.esdf_m[k] < clearance_m)
          continue;
        const planemap::Vec2 xy = p.grid.cellCenter(r, c);
        pts.push_back(p.world_from_plane * planemap::Vec3(xy.x(), xy.y(), 0.0));
      }
    if (!pts.empty()) out.push_back(std::move(pts));
  }
  return out;
}

/// Where a stopped plan says it stopped ("during the search", ...): its message up to " (".
std::string whereOf(const std::string& message) {
  for (const std::string lead : {"the deadline passed ", "the deadline had passed ", "cancelled "})
    if (message.rfind(lead, 0) == 0) return message.substr(lead.size(), message.find(" (") - lead.size());
  return "";
}

/// A plan's outcome as the soak counts it.
struct Tally {
  std::map<std::string, long> status;  // "plan ok", "replan timed_out", ...
  long plans = 0, replans = 0, warm = 0, ok_checked = 0, wrong_ok = 0;
  long with_deadline = 0, missed_deadline = 0, cancels_sent = 0;
  double max_late_ms = 0.0;  // the latest return after a deadline [ms]
  double max_plan_ms = 0.0;  // the longest plan [ms]
  std::vector<std::string> wrong;  // the first few wrong ok, described
  std::map<std::string, std::pair<long, double>> late_by;  // missed deadlines by where: count, latest [ms]

  void add(const Tally& o) {
    for (const auto& [k, n] : o.status) status[k] += n;
    plans += o.plans, replans += o.replans, warm += o.warm, ok_checked += o.ok_checked, wrong_ok += o.wrong_ok;
    with_deadline += o.with_deadline, missed_deadline += o.missed_deadline, cancels_sent += o.cancels_sent;
    max_late_ms = std::max(max_late_ms, o.max_late_ms);
    max_plan_ms = std::max(max_plan_ms, o.max_plan_ms);
    for (const auto& [k, v] : o.late_by) {
      late_by[k].first += v.first;
      late_by[k].second = std::max(late_by[k].second, v.second);
    }
    for (const std::string& w : o.wrong)
      if (wrong.size() < 5) wrong.push_back(w);
  }
};

/// Cancels set at given times, by one thread for all workers.
struct Canceller {
  // The mutex orders a slot's changes: the canceller cannot stamp a plan that has already
  // come back (nor the next one, which the worker arms under the same lock).
  struct Slot {
    std::mutex m;
    std::atomic<bool> flag{false};          // the plan's Query::cancel
    std::atomic<long long> at_ns{-1};       // when to set the flag (steady clock), -1: never
    std::atomic<long long> set_at_ns{-1};   // when it was set (stamped after the flag, so never early)
  };
  explicit Canceller(int n) : slots(static_cast<std::size_t>(n)) {}
  std::vector<Slot> slots;
  std::atomic<bool> done{false};

  void run() {
    while (!done.load()) {
      const long long now = Clock::now().time_since_epoch().count();
      for (Slot& s : slots) {
        const std::lock_guard<std::mutex> lock(s.m);
        const long long at = s.at_ns.load();
        if (at >= 0 && now >= at && !s.flag.load()) {
          s.flag.store(true);
          s.set_at_ns.store(Clock::now().time_since_epoch().count());
        }
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
};

class Worker {
 public:
  Worker(const planemap::Map& map, const rt::Planner& planner, const std::vector<std::vector<planemap::Vec3>>& points,
         Canceller::Slot* slot, unsigned seed)
      : map_(map), planner_(planner), points_(points), slot_(slot), rng_(seed) {}

  void run(Clock::time_point end) {
    while (Clock::now() < end) {
      rt::Query q = randomQuery();
      rt::PlanResult r = once(q, nullptr);
      // Warm replans along an ok trajectory, 0.1 s apart, towards the same goal.
      const int replans = r.status == rt::PlanStatus::kOk && uniform(0, 1) < 0.5 ? 1 + static_cast<int>(uniform(0, 5)) : 0;
      for (int i = 1; i <= replans && Clock::now() < end && r.status == rt::PlanStatus::kOk; ++i) {
        const rt::State s = r.trajectory.sample(std::min(0.1, 0.5 * r.trajectory.duration()));
        rt::Query next = q;
        next.start.position = s.position;
        next.start.yaw_rad = s.yaw;
        next.start_v_mps = s.v;
        next.start_omega_radps = s.omega;
        rt::PlanResult n = once(next, &r);
        if (n.status != rt::PlanStatus::kOk) break;
        q = next;
        r = std::move(n);
      }
    }
  }

  Tally tally;

 private:
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }

  planemap::Vec3 randomPoint() {
    const auto& plane = points_[static_cast<std::size_t>(uniform(0, 1) * static_cast<double>(points_.size())) % points_.size()];
    return plane[static_cast<std::size_t>(uniform(0, 1) * static_cast<double>(plane.size())) % plane.size()];
  }

  rt::Query randomQuery() {
    rt::Query q;
    q.start.position = randomPoint();
    q.goal.position = randomPoint();
    q.start.yaw_rad = uniform(-M_PI, M_PI);
    q.goal.yaw_rad = uniform(-M_PI, M_PI);
    return q;
  }

  /// Plans (or replans from `previous`) with a random deadline (none in one case of five, else
  /// 2 to 200 ms) and, one time in six, a cancel at a random moment within 100 ms; counts it.
  rt::PlanResult once(rt::Query q, const rt::PlanResult* previous) {
    const auto t0 = Clock::now();
    const bool deadline = uniform(0, 1) < 0.8;
    if (deadline) q.deadline = t0 + std::chrono::microseconds(static_cast<long>(uniform(2e3, 200e3)));
    const bool cancel = uniform(0, 1) < 1.0 / 6.0;
    {
      const std::lock_guard<std::mutex> lock(slot_->m);
      slot_->flag.store(false);
      slot_->set_at_ns.store(-1);
      if (cancel) {
        q.cancel = &slot_->flag;
        slot_->at_ns.store((t0 + std::chrono::microseconds(static_cast<long>(uniform(0, 100e3)))).time_since_epoch().count());
        ++tally.cancels_sent;
      }
    }
    rt::PlanResult r = previous ? planner_.replan(q, *previous) : planner_.plan(q);
    const auto back = Clock::now();
    long long cancelled_at = -1;
    {
      const std::lock_guard<std::mutex> lock(slot_->m);
      slot_->at_ns.store(-1);
      cancelled_at = slot_->set_at_ns.load();
    }
    const double plan_ms = std::chrono::duration<double, std::milli>(back - t0).count();
    tally.max_plan_ms = std::max(tally.max_plan_ms, plan_ms);
    (previous ? tally.replans : tally.plans) += 1;
    if (previous && r.warm_started) ++tally.warm;
    ++tally.status[std::string(previous ? "replan " : "plan ") + rt::toString(r.status)];
    if (deadline) {
      ++tally.with_deadline;
      const double late_ms = std::chrono::duration<double, std::milli>(back - q.deadline).count();
      tally.max_late_ms = std::max(tally.max_late_ms, late_ms);
      if (late_ms > 5.0) {
        ++tally.missed_deadline;
        const std::string where = whereOf(r.message);
        auto& [n, latest] = tally.late_by[std::string(rt::toString(r.status)) + (where.empty() ? "" : " " + where)];
        ++n;
        latest = std::max(latest, late_ms);
      }
    }
    if (r.status == rt::PlanStatus::kOk) {
      std::string why = wrongOk(q, r);
      if (why.empty() && deadline && r.decided_at > q.deadline) why = "ok decided after its deadline";
      if (why.empty() && cancelled_at >= 0 && r.decided_at.time_since_epoch().count() > cancelled_at)
        why = "ok decided after its cancel";
      ++tally.ok_checked;
      if (!why.empty()) {
        ++tally.wrong_ok;
        if (tally.wrong.size() < 5) tally.wrong.push_back(why);
      }
    }
    return r;
  }

  /// Why an ok result is wrong ("" if it is not): a limit crossed by more than the check's
  /// tolerance at 50 Hz, a non-finite sample, or ends away from the query's.
  std::string wrongOk(const rt::Query& q, const rt::PlanResult& r) const {
    const rt::PlannerConfig& config = planner_.config();
    if (r.trajectory.empty()) return "ok without a trajectory";
    const rt::TrajectoryCheck c = rt::checkTrajectory(r.trajectory, map_, config.robot, 50.0);
    if (!(c.worstViolation() <= config.optimizer.check_tolerance)) return "ok but " + c.describeWorst();
    for (double t = 0.0; t <= r.trajectory.duration(); t += 0.02)
      if (!r.trajectory.sample(t).position.allFinite()) return "ok with a non-finite sample";
    rt::Location s, g;
    if (!rt::locate(map_, q.start.position, config.locate, &s) || !rt::locate(map_, q.goal.position, config.locate, &g))
      return "ok for a start or goal that does not locate";
    const rt::State a = r.trajectory.sample(0.0), b = r.trajectory.sample(r.trajectory.duration());
    if ((a.position - s.world).norm() > 0.01) return "ok starting away from the start";
    if ((b.position - g.world).norm() > 0.01) return "ok ending away from the goal";
    if (std::abs(b.v) > 1e-6) return "ok ending in motion";
    return "";
  }

  const planemap::Map& map_;
  const rt::Planner& planner_;
  const std::vector<std::vector<planemap::Vec3>>& points_;
  Canceller::Slot* slot_;
  std::mt19937 rng_;
};

int soak(const Options& o) {
  planemap::Map map;
  if (!compileScene(o.scene, &map)) {
    std::fprintf(stderr, "planemap-bench-soak: error: the scene '%s' does not compile\n", o.scene.c_str());
    return 1;
  }
  const rt::Planner planner(map);
  const auto points = standingPoints(map, planner.config().robot.safety_distance_m + 0.05);
  if (points.empty()) {
    std::fprintf(stderr, "planemap-bench-soak: error: the map has no Safe cell to stand on\n");
    return 1;
  }
  Canceller canceller(o.threads);
  std::vector<Worker> workers;
  workers.reserve(static_cast<std::size_t>(o.threads));
  for (int t = 0; t < o.threads; ++t)
    workers.emplace_back(map, planner, points, &canceller.slots[static_cast<std::size_t>(t)], o.seed * 1000u + static_cast<unsigned>(t));
  const double mb0 = residentMb();
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::microseconds(static_cast<long long>(o.seconds * 1e6));
  std::thread cancel_thread(&Canceller::run, &canceller);
  std::vector<std::thread> pool;
  for (Worker& w : workers) pool.emplace_back(&Worker::run, &w, end);
  // Resident memory once the threads have warmed up (their search workspaces, Ipopt's and
  // malloc's per-thread arenas): growth is measured from there.
  std::this_thread::sleep_until(t0 + (end - t0) / 10);
  const double mb_warm = residentMb();
  for (std::thread& th : pool) th.join();
  canceller.done = true;
  cancel_thread.join();
  const double ran_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double mb1 = residentMb();
  Tally all;
  for (const Worker& w : workers) all.add(w.tally);

  std::printf("## Soak (`planemap-bench-soak`)\n\n");
  std::printf("%d threads on %u cores planned random queries on the %s scene's map for %.0f s (seed %u): start and\n"
              "goal on random Safe cells of random planes, a deadline of 2 to 200 ms on 4 plans in 5, a cancel at a\n"
              "random moment within 100 ms on 1 in 6, and after half the ok plans 1 to 5 warm replans 0.1 s along.\n"
              "Every ok result sampled at 50 Hz against every limit; a missed deadline is a result back more than\n"
              "5 ms after it.\n\n",
              o.threads, std::thread::hardware_concurrency(), o.scene.c_str(), ran_s, o.seed);
  std::printf("| plans | replans (warm) | ok checked at 50 Hz | wrong ok | with a deadline | missed by > 5 ms | latest after its deadline | longest plan | cancels sent | resident: start, after 10 %%, end |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::printf("| %ld | %ld (%ld) | %ld | **%ld** | %ld | %ld | %.1f ms | %.0f ms | %ld | %.1f, %.1f, %.1f MB (%+.1f %% after 10 %%) |\n\n",
              all.plans, all.replans, all.warm, all.ok_checked, all.wrong_ok, all.with_deadline, all.missed_deadline,
              all.max_late_ms, all.max_plan_ms, all.cancels_sent, mb0, mb_warm, mb1, 100.0 * (mb1 - mb_warm) / mb_warm);
  std::printf("| outcome | count |\n|---|---|\n");
  for (const auto& [k, n] : all.status) std::printf("| %s | %ld |\n", k.c_str(), n);
  if (!all.late_by.empty()) std::printf("\n| missed deadline: status, where | count | latest after its deadline |\n|---|---|---|\n");
  for (const auto& [k, v] : all.late_by) std::printf("| %s | %ld | %.1f ms |\n", k.c_str(), v.first, v.second);
  for (const std::string& w : all.wrong) std::printf("\nwrong ok: %s\n", w.c_str());
  std::fflush(stdout);
  if (o.check && all.wrong_ok > 0) return 1;
  if (o.check && all.ok_checked == 0) {
    std::fprintf(stderr, "planemap-bench-soak: error: no ok result to check\n");
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  auto run = [](int n, char** args) {
    Options o;
    if (!parse(n, args, &o)) {
      std::fprintf(stderr, "usage: planemap-bench-soak [--seconds S] [--threads N] [--seed K] [--scene NAME] [--check]\n");
      return 2;
    }
    return soak(o);
  };
  return planemap::guardedMain(run, [](const char* why) {
    std::fprintf(stderr, "planemap-bench-soak: error: %s\n", why);
    return 1;
  }, argc, argv);
}
