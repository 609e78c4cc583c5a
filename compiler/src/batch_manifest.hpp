#pragma once
// What `planemapc batch` compiles: entries read from a manifest (YAML) or made from a folder
// of scans, sorted by name, and the shard of them one job takes (docs/batch.md).
#include <string>
#include <vector>

#include "planemap/common/status.hpp"

namespace planemap::compiler {

/// One building to compile: its clouds, its config and where its map goes.
struct BatchEntry {
  std::string name;                 ///< unique in the batch; the JUnit test case's name
  std::vector<std::string> inputs;  ///< clouds, merged into one map (paths as given, resolved)
  std::string output;               ///< the map file to write
  std::string config_file;          ///< YAML config applied over the defaults ("" for none)
  std::vector<std::string> sets;    ///< key=value overrides applied after the file, in order
  std::vector<std::string> checks;  ///< e.g. "storey 0 reaches storey 3" (batch_checks.hpp)
};

/// Settings from the command line that apply to every entry.
struct BatchSourceOptions {
  std::string output_dir;           ///< maps of entries without an `output` go here ("" for none)
  std::string config_file;          ///< --config: used by entries and manifests that name none
  std::vector<std::string> sets;    ///< --set: applied after every entry's own, so they win
  std::vector<std::string> checks;  ///< --check: added to every entry
};

/// The extensions a folder's scans are taken by (.txt and .csv, which the cloud reader also
/// reads, are left to manifests: in a folder they are as often notes or tables).
const std::vector<std::string>& batchFolderExtensions();

/// Reads a manifest's YAML text. `manifest_dir` resolves its relative paths; `source` names it
/// in messages. Refuses unknown keys, entries without a name or input, and names that repeat.
Status parseBatchManifest(const std::string& yaml_text, const std::string& source, const std::string& manifest_dir,
                          const BatchSourceOptions& options, std::vector<BatchEntry>* entries);

/// The entries of one source: a manifest file, or a folder whose scans (batchFolderExtensions,
/// not recursive) become an entry each, named by the file's stem.
Status loadBatchSource(const std::string& path, const BatchSourceOptions& options, std::vector<BatchEntry>* entries);

/// Sorts by name and refuses two entries with the same name or the same output map, and an
/// output that is an input of any entry (also by another spelling of the path).
Status finishBatchEntries(std::vector<BatchEntry>* entries);

/// One shard of a batch: 1-based index of count.
struct BatchShard {
  int index = 1;
  int count = 1;
};

/// Parses "I/N" (1 <= I <= N).
Status parseBatchShard(const std::string& text, BatchShard* shard);

/// The entries of the shard: the sorted list's (index-1)-th, then every count-th after it.
std::vector<BatchEntry> selectBatchShard(const std::vector<BatchEntry>& sorted, const BatchShard& shard);

}  // namespace planemap::compiler
