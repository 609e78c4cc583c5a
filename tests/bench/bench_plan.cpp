// scripts/bench plan: every named query of every built-in scene, planned REPEATS times on the
// map compiled from the scene; medians of the search and optimisation times, Ipopt iterations,
// length, duration and the largest constraint violation sampled at 50 Hz. Then variants of
// the optimiser on the Multi-layer lowest-to-highest query, that query beside the paper's
// Table II, and issue 15's rows: routes of growing length on one plane and over storeys (CPU
// time per segment), the 20 m corridor at 25 segments, a warm replan at 10 Hz along a
// trajectory, eight threads on one map against one. Prints a markdown section.
#include <unistd.h>

#include <algorithm>
#include <exception>
#include <new>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "planemap/common/guarded_main.hpp"
#include "planemap/common/map_io.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/runtime/planner.hpp"
#include "route_scenes.hpp"
#include "scene.hpp"

namespace rt = planemap::runtime;

namespace {

struct Scene {
  planemap::scenes::Scene scene;
  planemap::Map map;
  double map_mb = 0.0;
};

bool compileText(const std::string& name, const std::string& text, Scene* out) {
  if (!planemap::scenes::parseScene(text, name, &out->scene).ok()) return false;
  planemap::scenes::SampleConfig sc;
  sc.density_per_m2 = out->scene.density_per_m2;
  sc.noise_m = out->scene.noise_m;
  std::vector<Eigen::Vector3f> pts;
  if (!planemap::scenes::sampleScene(out->scene, sc, &pts).ok()) return false;
  planemap::compiler::PointCloud cloud;
  cloud.points.assign(pts.begin(), pts.end());
  planemap::compiler::CompileReport report;
  if (!planemap::compiler::compileCloud(cloud, planemap::compiler::CompilerConfig{}, &out->map, &report).ok()) return false;
  const std::string tmp = "/tmp/planemap-bench-plan-" + std::to_string(getpid()) + ".pmap";
  planemap::MapFileSizes sizes;
  if (planemap::writeMap(out->map, tmp).ok() && planemap::mapFileSizes(tmp, &sizes).ok()) out->map_mb = sizes.total / 1e6;
  std::remove(tmp.c_str());
  return true;
}

bool compileScene(const std::string& name, Scene* out) {
  std::string text;
  return planemap::scenes::builtinSceneText(name, &text) && compileText(name, text, out);
}

rt::Query queryOf(const planemap::scenes::QuerySpec& q) {
  rt::Query out;
  out.start.position = q.start.head<3>();
  out.start.yaw_rad = q.start[3];
  out.goal.position = q.goal.head<3>();
  out.goal.yaw_rad = q.goal[3];
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Row {
  rt::PlanResult last;
  double search_ms = 0, optimize_ms = 0;
  double cpu_ms = 0;           ///< the whole plan's CPU time on the calling thread (the load does not move it)
  double optimize_cpu_ms = 0;  ///< the optimisation's CPU time on its thread
};

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

Row run(const planemap::Map& map, const rt::PlannerConfig& config, const rt::Query& q, int repeats) {
  const rt::Planner planner(map, config);
  std::vector<double> search, optimize, cpu, optimize_cpu;
  Row row;
  for (int i = 0; i < repeats; ++i) {
    const double c0 = threadCpuMs();
    row.last = planner.plan(q);
    cpu.push_back(threadCpuMs() - c0);
    search.push_back(row.last.timings.search_ms);
    optimize.push_back(row.last.timings.optimize_ms);
    optimize_cpu.push_back(row.last.timings.optimize_cpu_ms);
  }
  row.search_ms = median(search);
  row.optimize_ms = median(optimize);
  row.cpu_ms = median(cpu);
  row.optimize_cpu_ms = median(optimize_cpu);
  return row;
}

void printRow(const std::string& what, const Row& r) {
  const rt::PlanResult& p = r.last;
  if (p.status != rt::PlanStatus::kOk) {
    std::printf("| %s | %s | %.2f | | | | | | | | %s |\n", what.c_str(), rt::toString(p.status), r.search_ms, p.message.c_str());
    return;
  }
  std::printf("| %s | ok | %.2f | %.1f | %.1f | %d | %d | %.2f | %.2f | %.1e | %.2f %% (%s) |\n", what.c_str(), r.search_ms,
              r.optimize_ms, r.cpu_ms, p.iterations, p.segments, p.length_m, p.duration_s, p.equality_error_m,
              100.0 * p.check.worstViolation(), p.check.worstName());
}

double wallMs(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

rt::Query fromState(const rt::Query& q, const rt::State& s) {
  rt::Query re = q;
  re.start.position = s.position;
  re.start.yaw_rad = s.yaw;
  re.start_v_mps = s.v;
  re.start_omega_radps = s.omega;
  return re;
}

/// One route of a length series: its figures for the table and the series' ratio.
struct RouteRow {
  std::string what;
  Row r;
  bool ok = false;
  double per_segment_ms = 0.0;
};

RouteRow routeRow(const std::string& what, const Scene& s, int repeats) {
  RouteRow out;
  out.what = what;
  out.r = run(s.map, rt::PlannerConfig{}, queryOf(s.scene.queries.front()), repeats);
  const rt::PlanResult& p = out.r.last;
  out.ok = p.status == rt::PlanStatus::kOk;
  out.per_segment_ms = p.segments > 0 ? out.r.optimize_cpu_ms / p.segments : 0.0;
  if (!out.ok) {
    std::printf("| %s | | | | %s | %d | %.1f | | %s |\n", what.c_str(), rt::toString(p.status), p.iterations,
                out.r.optimize_cpu_ms, p.message.c_str());
  } else {
    std::printf("| %s | %.1f | %zu | %d | ok | %d | %.2f | %.1f | %.1f | %.2f | %.2f %% |\n", what.c_str(), p.length_m,
                p.planes.size(), p.segments, p.iterations, out.r.search_ms, out.r.optimize_ms, out.r.optimize_cpu_ms,
                out.per_segment_ms, 100.0 * p.check.worstViolation());
  }
  std::fflush(stdout);
  return out;
}

/// The largest over the smallest CPU time per segment of a series (0 when a route failed).
double seriesSpread(const std::vector<RouteRow>& rows) {
  double lo = 1e300, hi = 0.0;
  for (const RouteRow& r : rows) {
    if (!r.ok) return 0.0;
    lo = std::min(lo, r.per_segment_ms);
    hi = std::max(hi, r.per_segment_ms);
  }
  return rows.empty() || lo <= 0.0 ? 0.0 : hi / lo;
}

const char* yesNo(bool met) { return met ? "met" : "**not met**"; }

/// The warm-replan loop of the benchmark: the robot drives 0.1 s along the plan and replans from
/// the state it reached, `cycles` times; the CPU and wall time and iterations of every replan.
struct ReplanFigures {
  std::vector<double> wall, cpu, iterations, duration;  ///< per replan; duration: the plan's [s]
  int warm = 0, ok = 0;
};

ReplanFigures replanLoop(const rt::Planner& planner, const rt::Query& q, int cycles) {
  ReplanFigures f;
  rt::PlanResult current = planner.plan(q);
  for (int i = 0; i < cycles && current.status == rt::PlanStatus::kOk; ++i) {
    const rt::Query re = fromState(q, current.trajectory.sample(0.1));
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuMs();
    rt::PlanResult next = planner.replan(re, current);
    f.cpu.push_back(threadCpuMs() - c0);
    f.wall.push_back(wallMs(t0));
    f.iterations.push_back(next.iterations);
    f.duration.push_back(next.duration_s);
    f.warm += next.warm_started;
    f.ok += next.status == rt::PlanStatus::kOk;
    current = std::move(next);
  }
  return f;
}

}  // namespace

namespace {

int benchMain(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const char* names[] = {"multilayer", "platform", "building", "planes", "spiral_stairs"};
  // `planemap-bench-plan N replan`: only the warm-replan loop on multilayer low_to_high, N replans
  // with a line each (for profiling them, e.g. under callgrind with --toggle-collect='*replan*').
  if (argc > 2 && std::string(argv[2]) == "replan") {
    Scene m;
    if (!compileScene("multilayer", &m)) return 1;
    // argv[3], if given: optimizer.warm_stall_iterations.
    rt::PlannerConfig c;
    if (argc > 3) c.optimizer.warm_stall_iterations = std::max(1, std::atoi(argv[3]));
    const rt::Planner planner(m.map, c);
    const ReplanFigures f = replanLoop(planner, queryOf(m.scene.queries.front()), repeats);
    for (std::size_t i = 0; i < f.cpu.size(); ++i)
      std::printf("replan %zu: %.0f iterations, %.2f ms CPU, %.2f ms wall, duration %.4f s\n", i, f.iterations[i], f.cpu[i],
                  f.wall[i], f.duration[i]);
    std::printf("%zu replans, %d ok, %d warm; median CPU %.2f ms, wall %.2f ms, iterations %.0f\n", f.cpu.size(), f.ok,
                f.warm, median(f.cpu), median(f.wall), median(f.iterations));
    return 0;
  }
  std::printf("## Planning (`scripts/bench plan`)\n\n");
  std::printf("Every named query of every built-in scene (compiled at its default density with the default\n"
              "compiler config), planned %d times with the default planner config; times are medians\n"
              "(wall clock; the plan's CPU time on its thread beside it, which the machine's load moves less).\n"
              "The violation is the largest excess over any constraint, sampled at 50 Hz, as a fraction of\n"
              "its limit (0 = every constraint holds).\n\n",
              repeats);
  std::printf("| scene/query | status | search [ms] | optimise [ms] | plan CPU [ms] | Ipopt iterations | segments | length [m] | duration [s] | plane-end error [m] | worst violation |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  Scene multilayer;
  for (const char* name : names) {
    Scene s;
    if (!compileScene(name, &s)) {
      std::printf("| %s | compile failed | | | | | | | | |\n", name);
      continue;
    }
    for (const auto& q : s.scene.queries) {
      printRow(std::string(name) + "/" + q.name, run(s.map, rt::PlannerConfig{}, queryOf(q), repeats));
      std::fflush(stdout);
    }
    if (std::string(name) == "multilayer") multilayer = std::move(s);
  }
  if (multilayer.scene.queries.empty()) return 1;
  const rt::Query q = queryOf(multilayer.scene.queries.front());  // low_to_high

  std::printf("\n### Optimiser variants on multilayer/low_to_high (same run)\n\n");
  std::printf("| variant | status | search [ms] | optimise [ms] | plan CPU [ms] | Ipopt iterations | segments | length [m] | duration [s] | plane-end error [m] | worst violation |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  struct Variant {
    const char* name;
    void (*apply)(rt::PlannerConfig*);
  };
  const Variant variants[] = {
      {"default: analytic Hessian blocks with negative eigenvalues flipped, 16 Simpson intervals, dynamics rows at every 2nd node (denser rows if the 50 Hz check finds a limit crossed), 3 % margin, stop after 2 stalled feasible iterates", [](rt::PlannerConfig*) {}},
      {"plain Hessian (indefinite; Ipopt corrects its inertia)", [](rt::PlannerConfig* c) { c->optimizer.convex_hessian = false; }},
      {"limited-memory BFGS Hessian", [](rt::PlannerConfig* c) { c->optimizer.exact_hessian = false; }},
      {"stop after 3 stalled feasible iterates in a row, not 2 (stall_iterations 3, the default before)", [](rt::PlannerConfig* c) { c->optimizer.stall_iterations = 3; }},
      {"no repair solve", [](rt::PlannerConfig* c) { c->optimizer.repair_tolerance = 1.0; }},
      {"the clearance rows' curvature in the Hessian (the ESDF's second derivative over +-2 cells)", [](rt::PlannerConfig* c) { c->optimizer.esdf_curvature_stencil_cells = 2; }},
      {"8 Simpson intervals", [](rt::PlannerConfig* c) { c->optimizer.simpson_intervals = 8; }},
      {"dynamics rows at every node, 1 % margin", [](rt::PlannerConfig* c) { c->optimizer.dynamics_node_stride = 1; c->optimizer.constraint_margin = 0.01; }},
      {"segments of 3 m", [](rt::PlannerConfig* c) { c->optimizer.segment_length_m = 3.0; c->optimizer.max_segment_length_m = 4.0; }},
      {"no constraint margins (dynamics rows at every node)", [](rt::PlannerConfig* c) { c->optimizer.dynamics_node_stride = 1; c->optimizer.constraint_margin = 0.0; c->optimizer.clearance_margin_m = 0.0; }},
  };
  Row def;
  for (const Variant& v : variants) {
    rt::PlannerConfig c;
    v.apply(&c);
    const Row r = run(multilayer.map, c, q, repeats);
    if (&v == &variants[0]) def = r;
    printRow(v.name, r);
    std::fflush(stdout);
  }

  std::printf("\n### Multi-layer lowest-to-highest beside the paper's Table II\n\n");
  std::printf("| | path finding [ms] | optimisation [ms] | length [m] | map [MB] |\n|---|---|---|---|---|\n");
  std::printf("| paper (Table II) | 2.07 | 38.83 | 25.68 | 1.7 |\n");
  std::printf("| planemap, this machine | %.2f | %.1f | %.2f | %.3f |\n", def.search_ms, def.optimize_ms, def.last.length_m,
              multilayer.map_mb);
  std::printf("| target | <= 1 | <= 20 | | <= 0.5 |\n");

  // Issue 15: routes of growing length.
  std::printf("\n### Routes of growing length (issue 15)\n\n");
  std::printf("One plane: a straight corridor 3 m wide with a 1 m pillar midway (`tests/route_scenes.cpp`,\n"
              "`corridorScene`), from 1 m after its start to 1 m before its end. Over storeys: a garage whose\n"
              "floors (20 m x 8 m, 3 m apart) are joined by 12 m ramps in side lanes (`garageScene`), from the\n"
              "ground floor to the top one. Default config, %d plans each, medians; the CPU time is the\n"
              "optimisation's on its thread (`optimize_cpu_ms`), and per segment it is that over the segments.\n\n",
              repeats);
  std::printf("| route | length [m] | planes | segments | status | Ipopt iterations | search [ms] | optimise [ms] | optimise CPU [ms] | CPU per segment [ms] | worst violation |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<RouteRow> corridor, garage;
  for (double L : {10.0, 20.0, 40.0, 80.0, 160.0}) {
    Scene s;
    const std::string name = "corridor " + std::to_string(static_cast<int>(L)) + " m";
    if (!compileText("corridor", planemap::testing::corridorScene(L), &s)) {
      std::printf("| %s | compile failed | | | | | | | | | |\n", name.c_str());
      continue;
    }
    corridor.push_back(routeRow(name, s, repeats));
  }
  for (int storeys : {1, 2, 4, 8}) {
    Scene s;
    const std::string name = "garage, " + std::to_string(storeys) + (storeys == 1 ? " storey" : " storeys");
    if (!compileText("garage", planemap::testing::garageScene(storeys, 20.0), &s)) {
      std::printf("| %s | compile failed | | | | | | | | | |\n", name.c_str());
      continue;
    }
    garage.push_back(routeRow(name, s, repeats));
  }
  const double corridor_spread = seriesSpread(corridor), garage_spread = seriesSpread(garage);
  std::printf("\nCPU per segment, the largest over the smallest: corridor %.2f, garage %.2f (target <= 2).\n",
              corridor_spread, garage_spread);

  // The 20 m corridor at 25 segments (DDR-opt's case): the segment length that lays out 25.
  std::printf("\n### The 20 m corridor at 25 segments\n\n");
  Scene c20;
  Row at25;
  double at25_length = 0.0;
  if (compileText("corridor", planemap::testing::corridorScene(20.0), &c20)) {
    const rt::Query q20 = queryOf(c20.scene.queries.front());
    for (int i = 0; i <= 40 && at25.last.segments != 25; ++i) {
      rt::PlannerConfig c;
      c.optimizer.segment_length_m = 0.60 + 0.01 * i;
      const rt::Planner probe(c20.map, c);
      if (probe.plan(q20).segments != 25) continue;
      at25 = run(c20.map, c, q20, repeats);
      at25_length = c.optimizer.segment_length_m;
    }
  }
  std::printf("`optimizer.segment_length_m` = %.2f lays the route out in %d segments (the default, 1.5 m: %d).\n\n",
              at25_length, at25.last.segments, corridor.size() > 1 ? corridor[1].r.last.segments : 0);
  std::printf("| route | status | Ipopt iterations | segments | optimise [ms] | optimise CPU [ms] | worst violation |\n|---|---|---|---|---|---|---|\n");
  std::printf("| corridor 20 m | %s | %d | %d | %.1f | %.1f | %.2f %% |\n", rt::toString(at25.last.status), at25.last.iterations,
              at25.last.segments, at25.optimize_ms, at25.optimize_cpu_ms, 100.0 * at25.last.check.worstViolation());

  // A control loop at 10 Hz on multilayer low_to_high: drive 0.1 s along the plan, replan.
  std::printf("\n### Warm replanning at 10 Hz (multilayer/low_to_high)\n\n");
  const rt::Planner planner(multilayer.map);
  const ReplanFigures rf = replanLoop(planner, q, 60);
  const std::vector<double>&replan_wall = rf.wall, &replan_cpu = rf.cpu, &replan_it = rf.iterations;
  const int warm = rf.warm, replan_ok = rf.ok;
  auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
  };
  std::printf("The robot drives 0.1 s along the current plan and replans from the state it reached (`Planner::replan`,\n"
              "the previous solution shifted to the new start), %zu times in a row; the default (a warm solve stops\n"
              "after `warm_stall_iterations` = 2 stalled feasible iterates in a row, its barrier held at `warm_mu_init`:\n"
              "`warm_monotone_barrier`) beside 3 stalled iterates and beside the adaptive barrier (before), in the same run.\n\n",
              replan_wall.size());
  std::printf("| variant | replans | ok | warm-started | median wall [ms] | median CPU [ms] | mean CPU [ms] | iterations, median | iterations, mean |\n|---|---|---|---|---|---|---|---|---|\n");
  std::printf("| default (warm_stall_iterations 2, monotone barrier) | %zu | %d | %d | %.2f | %.2f | %.2f | %.0f | %.1f |\n", replan_wall.size(), replan_ok,
              warm, median(replan_wall), median(replan_cpu), mean(replan_cpu), median(replan_it), mean(replan_it));
  {
    rt::PlannerConfig c3;
    c3.optimizer.warm_stall_iterations = 3;
    const rt::Planner planner3(multilayer.map, c3);
    const ReplanFigures f3 = replanLoop(planner3, q, 60);
    std::printf("| warm_stall_iterations 3 | %zu | %d | %d | %.2f | %.2f | %.2f | %.0f | %.1f |\n", f3.wall.size(), f3.ok, f3.warm,
                median(f3.wall), median(f3.cpu), mean(f3.cpu), median(f3.iterations), mean(f3.iterations));
  }
  {
    rt::PlannerConfig adaptive;
    adaptive.optimizer.warm_monotone_barrier = false;
    const rt::Planner planner_adaptive(multilayer.map, adaptive);
    const ReplanFigures fa = replanLoop(planner_adaptive, q, 60);
    std::printf("| adaptive barrier (warm_monotone_barrier false) | %zu | %d | %d | %.2f | %.2f | %.2f | %.0f | %.1f |\n", fa.wall.size(),
                fa.ok, fa.warm, median(fa.wall), median(fa.cpu), mean(fa.cpu), median(fa.iterations), mean(fa.iterations));
  }

  // Eight threads on one map against one: the same plans, serial and from 8 threads at once.
  std::printf("\n### Eight threads on one map\n\n");
  std::vector<rt::Query> queries;
  for (const auto& qs : multilayer.scene.queries) queries.push_back(queryOf(qs));
  const int plans = 16, threads = 8;
  std::vector<double> ratios, serial_ms, parallel_ms, serial_cpu, parallel_cpu;
  for (int rep = 0; rep < repeats; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    double cpu = 0.0;
    for (int i = 0; i < plans; ++i) {
      const double c0 = threadCpuMs();
      planner.plan(queries[static_cast<std::size_t>(i) % queries.size()]);
      cpu += threadCpuMs() - c0;
    }
    serial_ms.push_back(wallMs(t0));
    serial_cpu.push_back(cpu / plans);
    std::vector<double> thread_cpu(static_cast<std::size_t>(threads), 0.0);
    t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        const double c0 = threadCpuMs();
        for (int i = t; i < plans; i += threads) planner.plan(queries[static_cast<std::size_t>(i) % queries.size()]);
        thread_cpu[static_cast<std::size_t>(t)] = threadCpuMs() - c0;
      });
    for (std::thread& t : pool) t.join();
    parallel_ms.push_back(wallMs(t0));
    double sum = 0.0;
    for (double c : thread_cpu) sum += c;
    parallel_cpu.push_back(sum);
    ratios.push_back(serial_ms.back() / parallel_ms.back());
  }
  // How many cores the 8 threads had: their CPU time over the wall clock (2 on an idle 2-core
  // machine; less when other work shares it), and the load average before the runs.
  double load = 0.0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0.0;
    std::fclose(f);
  }
  std::vector<double> cores_used;
  for (std::size_t i = 0; i < parallel_ms.size(); ++i) cores_used.push_back(parallel_cpu[i] / parallel_ms[i]);
  const unsigned cores = std::thread::hardware_concurrency();
  std::printf("%d plans of multilayer's named queries in turn: one after another on one thread, then %d threads at\n"
              "once on one `Planner` (two plans each); wall clock, medians of %d runs, on %u cores (load average\n"
              "%.1f when the runs ended). \"Cores used\" is the threads' CPU time over the wall clock.\n\n",
              plans, threads, repeats, cores, load);
  std::printf("| one thread [ms] | CPU per plan, one thread [ms] | %d threads [ms] | CPU per plan, %d threads [ms] | cores used | throughput ratio |\n|---|---|---|---|---|---|\n",
              threads, threads);
  std::vector<double> parallel_per_plan;
  for (double c : parallel_cpu) parallel_per_plan.push_back(c / plans);
  std::printf("| %.0f | %.1f | %.0f | %.1f | %.2f | %.2f |\n", median(serial_ms), median(serial_cpu), median(parallel_ms),
              median(parallel_per_plan), median(cores_used), median(ratios));

  // Issue 15's "Must hold" rows, from the figures above. The times are judged by the CPU time on
  // the planning thread (the issue's own measure on this shared machine: the load moves the wall
  // clock by several times), the wall clock beside it; the threads' throughput only when they had
  // the cores to show it.
  const double ratio = median(ratios), had = median(cores_used);
  const bool routes_ok = corridor_spread > 0.0 && corridor_spread <= 2.0 && garage_spread > 0.0 && garage_spread <= 2.0;
  std::printf("\n### Issue 15, \"Must hold\" (figures of this run)\n\n");
  std::printf("Times are judged by the CPU time on the planning thread, the wall clock beside it.\n\n");
  std::printf("| row | figure | met? |\n|---|---|---|\n");
  std::printf("| low_to_high: optimisation <= 20 ms median | %.1f ms CPU (%.1f ms wall; instructions: below) | %s |\n",
              def.optimize_cpu_ms, def.optimize_ms, yesNo(def.optimize_cpu_ms <= 20.0));
  std::printf("| low_to_high: search <= 0.5 ms | %.2f ms | %s |\n", def.search_ms, yesNo(def.search_ms <= 0.5));
  std::printf("| low_to_high: no constraint violated | %.2f %% at 50 Hz | %s |\n", 100.0 * def.last.check.worstViolation(),
              yesNo(def.last.status == rt::PlanStatus::kOk && def.last.check.worstViolation() <= 0.0));
  std::printf("| CPU per segment flat within 2x, 10 to 160 m | corridor %.2f, garage %.2f | %s |\n", corridor_spread,
              garage_spread, yesNo(routes_ok));
  std::printf("| 20 m corridor at 25 segments <= 20 ms | %.1f ms CPU (%.1f ms wall) | %s |\n", at25.optimize_cpu_ms,
              at25.optimize_ms, yesNo(at25.last.segments == 25 && at25.last.status == rt::PlanStatus::kOk && at25.optimize_cpu_ms <= 20.0));
  std::printf("| warm replan at 10 Hz <= 5 ms median | %.2f ms CPU (%.2f ms wall) | %s |\n", median(replan_cpu),
              median(replan_wall), yesNo(!replan_cpu.empty() && median(replan_cpu) <= 5.0));
  if (had >= 1.6)
    std::printf("| 8 threads >= 1.6x one thread | %.2f (the threads had %.2f cores) | %s |\n", ratio, had, yesNo(ratio >= 1.6));
  else
    std::printf("| 8 threads >= 1.6x one thread | %.2f, but the threads had only %.2f cores (load average %.1f) | not judged in this run |\n",
                ratio, had, load);
  return 0;
}

}  // namespace

// Any exception becomes one line and exit status 1 (as in planemapc and planemap-plan).
int main(int argc, char** argv) {
  return planemap::guardedMain(benchMain, [](const char* why) {
    std::fprintf(stderr, "planemap-bench-plan: error: %s\n", why);
    return 1;
  }, argc, argv);
}
