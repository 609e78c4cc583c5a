#pragma once
// The one summary of a batch: what happened to each entry, as JSON (read back to merge the
// shards of a CI matrix) and as JUnit XML (which CI systems display), and the exit code it
// means (docs/batch.md).
#include <string>
#include <vector>

#include "batch_checks.hpp"
#include "batch_manifest.hpp"
#include "planemap/common/status.hpp"

namespace planemap::compiler {

/// Exit codes of `planemapc batch` and `planemapc batch merge`.
constexpr int kBatchExitOk = 0;            ///< every map compiled or up to date, every check passed
constexpr int kBatchExitError = 1;         ///< the batch itself failed (bad manifest, flags, summary not written)
constexpr int kBatchExitCheckFailed = 2;   ///< every map there, but a check failed
constexpr int kBatchExitEntryFailed = 3;   ///< an entry got no map (a bad input, config or compile)

/// What became of an entry's map.
enum class BatchMapOutcome {
  kCompiled,  ///< compiled and written
  kUpToDate,  ///< the map at the output was built from the same inputs, config and compiler: kept
  kFailed,    ///< no map: the cause is in `error`
};
const char* toString(BatchMapOutcome outcome);

struct BatchCheckResult {
  std::string check;    ///< as written in the manifest
  bool passed = false;
  std::string message;  ///< one line: what was found
};

struct BatchEntryResult {
  std::string name;
  std::vector<std::string> inputs;
  std::string output;
  BatchMapOutcome map = BatchMapOutcome::kFailed;
  std::string reason;  ///< why it was compiled (e.g. "the inputs changed"); empty otherwise
  std::string error;   ///< kFailed: the one-line cause
  double time_s = 0.0; ///< wall time of the entry: hashing, cache check, compile, write, checks [s]
  int planes = 0, connections = 0;
  std::vector<BatchStorey> storeys;  ///< the map's storeys, lowest first (batch_checks.hpp)
  std::vector<BatchCheckResult> checks;
  /// A map and every check passed.
  bool passed() const;
};

struct BatchSummary {
  BatchShard shard;       ///< the shard this summary covers (1/1 for a whole batch or a merge)
  int entries_total = 0;  ///< entries of the whole batch, before sharding
  double wall_s = 0.0;    ///< wall time of the run (a merge: the sum of its shards') [s]
  std::vector<BatchEntryResult> entries;  ///< sorted by name
};

/// kBatchExitEntryFailed if any entry got no map, else kBatchExitCheckFailed if any check
/// failed, else kBatchExitOk.
int batchExitCode(const BatchSummary& summary);

/// The summary as JSON (format "planemapc-batch-summary", version 1; docs/batch.md).
std::string batchSummaryJson(const BatchSummary& summary);

/// Reads a summary written by batchSummaryJson; `source` names it in messages.
Status parseBatchSummaryJson(const std::string& text, const std::string& source, BatchSummary* summary);

/// JUnit XML: one <testsuite>, one <testcase> per entry with its time, a <failure> for an
/// entry without a map (type "compile") or with failed checks (type "check").
std::string batchJunitXml(const BatchSummary& summary);

/// `text` for an XML attribute value (or, `attribute` false, an element's text): & < > " '
/// escaped; in attributes tabs and line breaks as character references (a parser would turn
/// them into spaces); other control characters and invalid UTF-8 as U+FFFD.
std::string xmlEscape(const std::string& text, bool attribute = true);

/// The shards' summaries as one: every shard of the same count once, and no entry twice.
Status mergeBatchSummaries(const std::vector<BatchSummary>& shards, const std::vector<std::string>& sources,
                           BatchSummary* merged);

}  // namespace planemap::compiler
