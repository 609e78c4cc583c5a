#pragma once
// Running a batch: each entry's map compiled with the pipeline `planemapc build` uses
// (compileFiles), or kept when the map at its output was built from the same inputs, config
// and compiler (the cache rule, docs/batch.md); then the entry's checks on the map.
#include <functional>
#include <string>
#include <vector>

#include "batch_manifest.hpp"
#include "batch_summary.hpp"
#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/compiler/config.hpp"
#include "planemap/compiler/pipeline.hpp"

namespace planemap::compiler {

/// What a map must have been built from to be kept: the map file stores all three.
struct BatchCacheKey {
  std::vector<std::string> input_sha256;  ///< each input file's bytes, in order
  std::string config_yaml;                ///< configToYaml of the entry's config
  std::string compiler_version;           ///< "planemapc <version>", as compileCloud writes it
};

/// The key of this build for an entry's inputs' digests and config.
BatchCacheKey batchCacheKey(const std::vector<std::string>& input_sha256, const CompilerConfig& config);

/// Why a map with metadata `meta` is out of date for `key` ("the inputs changed", ...), or ""
/// when it is up to date.
std::string batchStaleReason(const MapMetadata& meta, const BatchCacheKey& key);

/// The defaults, then the entry's config file if any, then its --set overrides in order.
Status batchEntryConfig(const BatchEntry& entry, CompilerConfig* config);

struct BatchRunOptions {
  int jobs = 1;        ///< entries compiled at the same time (each compile also uses 2 threads in preanalyse)
  bool force = false;  ///< compile every entry, up to date or not
  /// Called as an entry starts, with its name (one call at a time, under the same lock as
  /// on_finished).
  std::function<void(const std::string&)> on_started;
  /// Called as a stage of an entry's compile finishes, with the entry's name (under the same lock).
  std::function<void(const std::string&, const StageReport&)> on_stage;
  /// Called as each entry finishes (one call at a time, in finishing order), with how many
  /// have finished.
  std::function<void(const BatchEntryResult&, int finished, int total)> on_finished;
};

/// Runs every entry, `jobs` at a time; the results in the entries' order. Never fails as a
/// whole: an entry's failure is in its result.
std::vector<BatchEntryResult> runBatch(const std::vector<BatchEntry>& entries, const BatchRunOptions& options);

}  // namespace planemap::compiler
