#pragma once
// Alg. 1 end to end: runs every stage in order, times each and reports it as it finishes.
#include <functional>
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/compiler/cloud.hpp"
#include "planemap/compiler/config.hpp"

namespace planemap::compiler {

struct StageReport {
  std::string name;     ///< e.g. "segment"
  double ms = 0.0;      ///< wall time [ms]
  std::string summary;  ///< counts, e.g. "412034 -> 180211 points"
};

struct CompileReport {
  std::vector<StageReport> stages;
  std::size_t input_points = 0;
  std::size_t non_finite_dropped = 0;
  std::size_t analysed_points = 0;
  int stair_flights = 0;
  double total_ms = 0.0;
};

/// Called after each stage, e.g. to print a line.
using StageCallback = std::function<void(const StageReport&)>;

/// Compiles an in-memory cloud into a map (no file I/O).
Status compileCloud(const PointCloud& cloud, const CompilerConfig& config, Map* map, CompileReport* report,
                    const StageCallback& on_stage = {});

/// Loads the clouds (merged into one), then compiles them; the map records their SHA-256.
Status compileFiles(const std::vector<std::string>& paths, const CompilerConfig& config, Map* map,
                    CompileReport* report, const StageCallback& on_stage = {});

}  // namespace planemap::compiler
