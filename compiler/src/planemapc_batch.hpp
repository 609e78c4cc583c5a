#pragma once
// planemapc batch SOURCES... and planemapc batch merge SUMMARIES...: the flags and the glue
// around batch_manifest, batch_run and batch_summary (docs/batch.md).
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace planemap::compiler {

struct BatchCommand {
  CLI::App* batch = nullptr;
  CLI::App* merge = nullptr;
  std::vector<std::string> sources;  ///< manifests and folders of scans
  std::string output_dir, config_file, shard;
  std::vector<std::string> sets, checks;
  int jobs = 1;
  bool force = false, quiet = false;
  std::string json_path = "batch.json", junit_path = "batch.xml";
  std::vector<std::string> summaries;  ///< merge: the shards' JSON summaries
};

/// Adds `batch` (and its `merge`) to `app`; `command` receives the flags.
void addBatchCommand(CLI::App& app, const std::string& version, BatchCommand* command);

/// Runs whichever of the two was parsed; returns the exit code (batch_summary.hpp).
int runBatchCommand(const BatchCommand& command);

}  // namespace planemap::compiler
