// scripts/bench compile: per scene and per stage wall time, peak memory and map size per group;
// then time and memory against point count on one scene at rising density. Each run is a
// child process, so its peak resident memory is its own. Prints a markdown section.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <exception>
#include <new>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "planemap/common/guarded_main.hpp"
#include "planemap/common/map_io.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "scene.hpp"

namespace {

struct RunResult {
  bool ok = false;
  std::size_t points = 0;
  double total_ms = 0;
  double peak_mb = 0;
  std::vector<std::pair<std::string, double>> stages;
  planemap::MapFileSizes sizes;
  std::size_t planes = 0, connections = 0, vertices = 0, edges = 0;
};

/// Runs one compile in a child process; the result comes back through a pipe.
RunResult runOnce(const std::string& scene_name, double density, const std::string& tmp_map) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    std::string text;
    planemap::scenes::Scene scene;
    planemap::scenes::builtinSceneText(scene_name, &text);
    planemap::scenes::parseScene(text, scene_name, &scene);
    planemap::scenes::SampleConfig sc;
    sc.density_per_m2 = density;
    sc.noise_m = scene.noise_m;
    std::vector<Eigen::Vector3f> pts;
    planemap::scenes::sampleScene(scene, sc, &pts);
    planemap::compiler::PointCloud cloud;
    cloud.points.assign(pts.begin(), pts.end());
    std::vector<Eigen::Vector3f>().swap(pts);
    planemap::Map map;
    planemap::compiler::CompileReport report;
    std::string out;
    const planemap::Status s = planemap::compiler::compileCloud(cloud, planemap::compiler::CompilerConfig{}, &map, &report);
    planemap::MapFileSizes sizes;
    if (s.ok() && planemap::writeMap(map, tmp_map).ok()) planemap::mapFileSizes(tmp_map, &sizes);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    char buf[256];
    std::snprintf(buf, sizeof(buf), "%d %zu %.3f %.1f %zu %zu %zu %zu %zu %zu %zu %zu\n", s.ok() ? 1 : 0,
                  cloud.points.size(), report.total_ms, ru.ru_maxrss / 1024.0, sizes.planes, sizes.connections,
                  sizes.graph, sizes.total, map.planes.size(), map.connections.size(), map.vertices.size(),
                  map.edges.size());
    out += buf;
    for (const auto& st : report.stages) {
      std::snprintf(buf, sizeof(buf), "%s %.3f\n", st.name.c_str(), st.ms);
      out += buf;
    }
    if (write(fd[1], out.data(), out.size()) < 0) _exit(1);
    close(fd[1]);
    _exit(0);
  }
  close(fd[1]);
  std::string text;
  char buf[4096];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof(buf))) > 0) text.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  RunResult r;
  int ok = 0;
  const char* p = text.c_str();
  int used = 0;
  if (std::sscanf(p, "%d %zu %lf %lf %zu %zu %zu %zu %zu %zu %zu %zu\n%n", &ok, &r.points, &r.total_ms, &r.peak_mb,
                  &r.sizes.planes, &r.sizes.connections, &r.sizes.graph, &r.sizes.total, &r.planes, &r.connections,
                  &r.vertices, &r.edges, &used) < 12) {
    return r;
  }
  r.ok = ok == 1;
  p += used;
  char name[64];
  double ms;
  while (std::sscanf(p, "%63s %lf\n%n", name, &ms, &used) == 2) {
    r.stages.emplace_back(name, ms);
    p += used;
  }
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

namespace {

int benchMain(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const std::string tmp = "/tmp/planemap-bench-" + std::to_string(getpid()) + ".pmap";
  std::printf("## Compile (planemapc)\n\nMedians of %d runs per row, each in its own process on this machine "
              "(`nproc` = %ld). Scenes sampled at 400 points/m^2 with their own noise; default config.\n\n",
              repeats, sysconf(_SC_NPROCESSORS_ONLN));
  std::vector<std::string> stage_names;
  std::printf("| scene | points | planes | connections | vertices | edges | total ms | peak MB | map KB | planes KB | connections KB | graph KB |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::map<std::string, std::map<std::string, double>> stage_table;
  for (const char* scene : {"planes", "platform", "multilayer", "building", "spiral_stairs"}) {
    std::vector<double> total, peak;
    std::map<std::string, std::vector<double>> stages;
    RunResult last;
    for (int k = 0; k < repeats; ++k) {
      last = runOnce(scene, 400, tmp);
      if (!last.ok) break;
      total.push_back(last.total_ms);
      peak.push_back(last.peak_mb);
      for (const auto& [n, ms] : last.stages) {
        if (std::find(stage_names.begin(), stage_names.end(), n) == stage_names.end()) stage_names.push_back(n);
        stages[n].push_back(ms);
      }
    }
    if (!last.ok) {
      std::printf("| %s | compile failed | | | | | | | | | | |\n", scene);
      continue;
    }
    for (auto& [n, v] : stages) stage_table[scene][n] = median(v);
    std::printf("| %s | %zu | %zu | %zu | %zu | %zu | %.0f | %.0f | %.1f | %.1f | %.1f | %.1f |\n", scene, last.points,
                last.planes, last.connections, last.vertices, last.edges, median(total), median(peak),
                last.sizes.total / 1024.0, last.sizes.planes / 1024.0, last.sizes.connections / 1024.0,
                last.sizes.graph / 1024.0);
    std::fflush(stdout);
  }
  std::printf("\nPer stage, median ms:\n\n| scene |");
  for (const auto& n : stage_names) std::printf(" %s |", n.c_str());
  std::printf("\n|---|");
  for (std::size_t k = 0; k < stage_names.size(); ++k) std::printf("---|");
  std::printf("\n");
  for (const auto& [scene, st] : stage_table) {
    std::printf("| %s |", scene.c_str());
    for (const auto& n : stage_names) std::printf(" %.0f |", st.count(n) ? st.at(n) : 0.0);
    std::printf("\n");
  }
  std::printf("\nScaling on `multilayer` at rising density (the voxel grid caps the analysed points near "
              "400 per m^2 of surface, so work after preanalyse stops growing):\n\n"
              "| points | total ms | ms per 1k points | peak MB | MB per 1M points |\n|---|---|---|---|---|\n");
  for (double density : {108.0, 432.0, 1730.0}) {
    std::vector<double> total, peak;
    RunResult last;
    for (int k = 0; k < repeats; ++k) {
      last = runOnce("multilayer", density, tmp);
      if (!last.ok) break;
      total.push_back(last.total_ms);
      peak.push_back(last.peak_mb);
    }
    if (!last.ok) continue;
    std::printf("| %zu | %.0f | %.2f | %.0f | %.0f |\n", last.points, median(total), median(total) / (last.points / 1000.0),
                median(peak), median(peak) / (last.points / 1e6));
    std::fflush(stdout);
  }
  std::remove(tmp.c_str());
  return 0;
}

}  // namespace

// Any exception becomes one line and exit status 1 (as in planemapc and planemap-plan).
int main(int argc, char** argv) {
  return planemap::guardedMain(benchMain, [](const char* why) {
    std::fprintf(stderr, "planemap-bench-compile: error: %s\n", why);
    return 1;
  }, argc, argv);
}
