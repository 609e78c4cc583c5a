// scripts/bench generalise: random buildings drawn, scanned, compiled from their files and
// checked against their ground truth, their queries searched and planned. Prints a markdown
// section: the rates, the times, the failures grouped by cause, and the worst buildings.
//
//   planemap-bench-generalise [COUNT] [--first SEED] [--no-plan] [--keep DIR] [--verbose]
#include <algorithm>
#include <exception>
#include <new>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "planemap/common/guarded_main.hpp"
#include "sweep_eval.hpp"

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

namespace {

int benchMain(int argc, char** argv) {
  int count = 200;
  std::uint64_t first = 1;
  planemap::testing::SweepOptions options;
  bool verbose = false;
  std::string worst_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--first" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || v.size() > 18) {
        std::fprintf(stderr, "planemap-bench-generalise: error: --first takes a seed (a whole number), not '%s'\n", v.c_str());
        return 2;
      }
      first = std::stoull(v);
    } else if (a == "--no-plan") options.plan = false;
    else if (a == "--keep" && i + 1 < argc) options.keep_dir = argv[++i];
    else if (a == "--worst" && i + 1 < argc) worst_dir = argv[++i];
    else if (a == "--verbose") verbose = true;
    else if (a == "--help") {
      std::printf("usage: planemap-bench-generalise [COUNT] [--first SEED] [--no-plan] [--keep DIR] [--worst FILE] [--verbose]\n");
      return 0;
    } else if (!a.empty() && a.find_first_not_of("0123456789") == std::string::npos && a.size() < 7) {
      count = std::stoi(a);
    } else {
      std::fprintf(stderr, "planemap-bench-generalise: error: unknown argument '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  planemap::testing::SweepTotals totals;
  std::map<std::string, std::vector<std::string>> causes;  // cause -> "seed N: detail"
  std::vector<double> compile_ms, plan_ms, points;
  struct Score {
    std::uint64_t seed;
    int bad;
    std::string summary;
  };
  std::vector<Score> scores;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(k);
    const planemap::testing::BuildingResult r = planemap::testing::evaluateBuilding(seed, options);
    totals.add(r);
    if (r.compiled) compile_ms.push_back(r.compile_ms);
    points.push_back(static_cast<double>(r.points));
    for (double ms : r.plan_ms_each) plan_ms.push_back(ms);
    for (const auto& f : r.failures) causes[f.cause].push_back("seed " + std::to_string(seed) + ": " + f.detail);
    const int lost = (r.reachable - r.planned_ok) + (r.truth_planes - r.planes_found) + (r.truth_connections - r.connections_joined) +
                     r.false_joins + r.unreachable_with_path;
    scores.push_back({seed, lost, r.features.empty() ? "" : r.features.front()});
    std::fprintf(stderr,
                 "seed %llu: %zu points, compile %.1f s, planes %d/%d (map %d, %d true), connections %d/%d, queries %d/%d/%d "
                 "(unreachable %d, with path %d), plan %.1f s\n",
                 static_cast<unsigned long long>(seed), r.points, r.compile_ms / 1000, r.planes_found, r.truth_planes, r.map_planes,
                 r.map_planes_true, r.connections_joined, r.truth_connections, r.planned_ok, r.with_graph_path, r.reachable,
                 r.unreachable, r.unreachable_with_path, r.plan_ms / 1000);
    if (verbose) {
      for (const std::string& f : r.features) std::fprintf(stderr, "    %s\n", f.c_str());
      for (const auto& f : r.failures) std::fprintf(stderr, "    FAIL %s: %s\n", f.cause.c_str(), f.detail.c_str());
    }
  }
  std::sort(scores.begin(), scores.end(), [](const Score& a, const Score& b) { return a.bad > b.bad || (a.bad == b.bad && a.seed < b.seed); });
  if (!worst_dir.empty()) {
    if (FILE* f = std::fopen(worst_dir.c_str(), "w")) {
      for (std::size_t i = 0; i < std::min<std::size_t>(3, scores.size()); ++i) {
        if (scores[i].bad > 0) std::fprintf(f, "%llu\n", static_cast<unsigned long long>(scores[i].seed));
      }
      std::fclose(f);
    }
  }
  auto pct = [](double v) { return 100.0 * v; };
  std::printf("## Any building (`scripts/bench generalise`)\n\n");
  std::printf("%d random buildings (seeds %llu to %llu of `planemap-scenes random`), each scanned along its sensor path, "
              "written in its drawn format, compiled from that file with the default config, compared with its ground truth; "
              "every query searched%s.\n\n",
              totals.buildings, static_cast<unsigned long long>(first), static_cast<unsigned long long>(first + count - 1),
              options.plan ? " and every reachable one planned with the default planner config (50 Hz check, 1 % tolerance)" : "");
  std::printf("| rate | value | target |\n|---|---|---|\n");
  std::printf("| buildings compiled | %d of %d | all |\n", totals.compiled, totals.buildings);
  std::printf("| plane recall (truth planes of >= 1 m^2 the scan saw, half of them and 50 points or more, found with their kind, within 3 deg and 5 cm) | %.1f %% (%d of %d) | >= 98 %% |\n",
              pct(totals.planeRecall()), totals.planes_found, totals.truth_planes);
  std::printf("| plane precision (map planes of >= 1 m^2 Safe lying on a truth plane) | %.1f %% (%d of %d) | |\n",
              pct(totals.planePrecision()), totals.map_planes_true, totals.map_planes);
  std::printf("| connection recall (crossable truth connections found and joined in the graph) | %.1f %% (%d of %d) | >= 97 %% |\n",
              pct(totals.connectionRecall()), totals.connections_joined, totals.truth_connections);
  std::printf("| false joins (graph joins the truth does not have) | %d | 0 |\n", totals.false_joins);
  std::printf("| reachable queries with a graph path | %.1f %% (%d of %d) | >= 97 %% |\n", pct(totals.graphPathRate()),
              totals.with_graph_path, totals.reachable);
  if (options.plan) {
    std::printf("| reachable queries planned `ok` within every limit at 50 Hz | %.1f %% (%d of %d) | >= 95 %% |\n",
                pct(totals.plannedRate()), totals.planned_ok, totals.reachable);
  }
  std::printf("| unreachable queries given a path | %d of %d | 0 |\n", totals.unreachable_with_path, totals.unreachable);
  std::printf("| reachable queries not asked (through a plane the scan put under 50 points on) | %d | |\n\n",
              totals.reachable_unseen);
  std::printf("| figure | median | 90th percentile | max |\n|---|---|---|---|\n");
  std::printf("| points per cloud | %.0f | %.0f | %.0f |\n", median(points), percentile(points, 0.9), percentile(points, 1.0));
  std::printf("| compile [s] | %.1f | %.1f | %.1f |\n", median(compile_ms) / 1000, percentile(compile_ms, 0.9) / 1000,
              percentile(compile_ms, 1.0) / 1000);
  if (options.plan) {
    std::printf("| plan per query [s] | %.2f | %.2f | %.2f |\n", median(plan_ms) / 1000, percentile(plan_ms, 0.9) / 1000,
                percentile(plan_ms, 1.0) / 1000);
  }
  std::printf("\n### Failures by cause\n\n");
  if (causes.empty()) std::printf("None.\n");
  std::vector<std::pair<std::string, std::vector<std::string>>> sorted(causes.begin(), causes.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
  if (!sorted.empty()) std::printf("| cause | count | examples |\n|---|---|---|\n");
  for (const auto& [cause, list] : sorted) {
    std::string ex;
    for (std::size_t i = 0; i < std::min<std::size_t>(3, list.size()); ++i) ex += (i ? "; " : "") + list[i];
    std::printf("| %s | %zu | %s |\n", cause.c_str(), list.size(), ex.c_str());
  }
  std::printf("\n### Worst buildings\n\n| seed | failures | building |\n|---|---|---|\n");
  for (std::size_t i = 0; i < std::min<std::size_t>(5, scores.size()); ++i) {
    std::printf("| %llu | %d | %s |\n", static_cast<unsigned long long>(scores[i].seed), scores[i].bad, scores[i].summary.c_str());
  }
  return 0;
}

}  // namespace

// Any exception becomes one line and exit status 1 (as in planemapc and planemap-plan).
int main(int argc, char** argv) {
  return planemap::guardedMain(benchMain, [](const char* why) {
    std::fprintf(stderr, "planemap-bench-generalise: error: %s\n", why);
    return 1;
  }, argc, argv);
}
