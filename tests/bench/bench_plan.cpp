// scripts/bench plan: every named query of every built-in scene, planned REPEATS times on the
// map compiled from the scene; medians of the search and optimisation times, Ipopt iterations,
// length, duration and the largest constraint violation sampled at 50 Hz. Then variants of
// the optimiser on the Multi-layer lowest-to-highest query, and that query beside the paper's
// Table II. Prints a markdown section.
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <string>
#include <vector>

#include "planemap/common/map_io.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/runtime/planner.hpp"
#include "scene.hpp"

namespace rt = planemap::runtime;

namespace {

struct Scene {
  planemap::scenes::Scene scene;
  planemap::Map map;
  double map_mb = 0.0;
};

bool compileScene(const std::string& name, Scene* out) {
  std::string text;
  if (!planemap::scenes::builtinSceneText(name, &text)) return false;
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
  double cpu_ms = 0;  ///< the whole plan's CPU time on the calling thread (the load does not move it)
};

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

Row run(const planemap::Map& map, const rt::PlannerConfig& config, const rt::Query& q, int repeats) {
  const rt::Planner planner(map, config);
  std::vector<double> search, optimize, cpu;
  Row row;
  for (int i = 0; i < repeats; ++i) {
    const double c0 = threadCpuMs();
    row.last = planner.plan(q);
    cpu.push_back(threadCpuMs() - c0);
    search.push_back(row.last.timings.search_ms);
    optimize.push_back(row.last.timings.optimize_ms);
  }
  row.search_ms = median(search);
  row.optimize_ms = median(optimize);
  row.cpu_ms = median(cpu);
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

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const char* names[] = {"multilayer", "platform", "building", "planes", "spiral_stairs"};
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
      {"default: analytic Hessian blocks with negative eigenvalues flipped, 16 Simpson intervals, dynamics rows at every 2nd node (every node if the 50 Hz check finds a limit crossed), 3 % margin", [](rt::PlannerConfig*) {}},
      {"plain Hessian (indefinite; Ipopt corrects its inertia)", [](rt::PlannerConfig* c) { c->optimizer.convex_hessian = false; }},
      {"limited-memory BFGS Hessian", [](rt::PlannerConfig* c) { c->optimizer.exact_hessian = false; }},
      {"no repair solve", [](rt::PlannerConfig* c) { c->optimizer.repair_tolerance = 1.0; }},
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
  return 0;
}
