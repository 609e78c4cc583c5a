// planemapc batch: flags in, entries loaded, run, one line per entry, the summary written.
#include "planemapc_batch.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "batch_checks.hpp"
#include "batch_manifest.hpp"
#include "batch_run.hpp"
#include "batch_summary.hpp"
#include "error_hints.hpp"
#include "file_output.hpp"
#include "planemap/common/one_line.hpp"
#include "planemap/compiler/config_yaml.hpp"

namespace fs = std::filesystem;

namespace planemap::compiler {
namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "planemapc: error: %s\n", message.c_str());
  return kBatchExitError;
}

/// One line for a finished entry, e.g. "[ 3/10] compiled    hq  12.3 s  14 planes, 3 storeys (the inputs changed)".
std::string entryLine(const BatchEntryResult& r, int finished, int total) {
  const int width = static_cast<int>(std::to_string(total).size());
  char head[64];
  std::snprintf(head, sizeof head, "[%*d/%d] ", width, finished, total);
  std::string what;
  if (r.map == BatchMapOutcome::kFailed) {
    what = "FAILED       " + r.name + ": " + r.error;
  } else {
    what = std::string(r.passed() ? (r.map == BatchMapOutcome::kCompiled ? "compiled     " : "up to date   ") : "CHECK FAILED ") +
           r.name + ": " + std::to_string(r.planes) + " planes, " + std::to_string(r.storeys.size()) + " storeys";
    if (r.map == BatchMapOutcome::kCompiled) what += " (" + r.reason + ")";
    for (const BatchCheckResult& c : r.checks) {
      if (!c.passed) what += "; check '" + c.check + "' failed: " + c.message;
    }
  }
  char time[32];
  std::snprintf(time, sizeof time, " [%.2f s]", r.time_s);
  return head + oneLine(what) + time;  // a path in a message may hold control characters
}

/// One file under two names (a link, "./x"): equivalent where both exist, else the same
/// weakly canonical path.
bool samePath(const std::string& a, const std::string& b) {
  std::error_code e1, e2, e3;
  if (fs::exists(a, e1) && fs::exists(b, e2)) return fs::equivalent(a, b, e3);
  return fs::weakly_canonical(fs::absolute(a, e1), e1) == fs::weakly_canonical(fs::absolute(b, e2), e2);
}

Status writeOutput(const std::string& path, const std::string& bytes) {
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) return Status(StatusCode::kIoError, "cannot create the folder '" + dir.string() + "': " + ec.message());
  }
  return writeFileAtomically(path, bytes);
}

/// Writes the JSON and the JUnit file, prints the closing line; the exit code.
int finish(const BatchSummary& summary, const BatchCommand& c, const char* what) {
  Status s = writeOutput(c.json_path, batchSummaryJson(summary));
  if (!s.ok()) return fail(s.message());
  s = writeOutput(c.junit_path, batchJunitXml(summary));
  if (!s.ok()) return fail(s.message());
  int compiled = 0, up_to_date = 0, failed = 0, checks_failed = 0;
  for (const BatchEntryResult& e : summary.entries) {
    compiled += e.map == BatchMapOutcome::kCompiled;
    up_to_date += e.map == BatchMapOutcome::kUpToDate;
    failed += e.map == BatchMapOutcome::kFailed;
    checks_failed += e.map != BatchMapOutcome::kFailed && !e.passed();
  }
  if (!c.quiet) {
    std::printf("%s: %zu entries: %d compiled, %d up to date, %d failed, %d with a failed check, in %.2f s; wrote %s and %s\n", what,
                summary.entries.size(), compiled, up_to_date, failed, checks_failed, summary.wall_s, c.json_path.c_str(),
                c.junit_path.c_str());
  }
  return batchExitCode(summary);
}

Status readText(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, "cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return Status::Ok();
}

int mergeMain(const BatchCommand& c) {
  if (c.summaries.empty()) return fail("batch merge: no summaries given (planemapc batch merge A.json B.json ...)");
  if (samePath(c.json_path, c.junit_path)) return fail("batch merge: --json and --junit name the same file '" + c.json_path + "'");
  for (const std::string& in : c.summaries) {
    for (const std::string& out : {c.json_path, c.junit_path}) {
      if (samePath(in, out)) return fail("batch merge: the output '" + out + "' is the summary '" + in + "' to merge: refusing to overwrite it");
    }
  }
  Status s;
  std::vector<BatchSummary> shards;
  for (const std::string& path : c.summaries) {
    std::string text;
    s = readText(path, &text);
    BatchSummary one;
    if (s.ok()) s = parseBatchSummaryJson(text, path, &one);
    if (!s.ok()) return fail(s.message());
    shards.push_back(std::move(one));
  }
  BatchSummary merged;
  s = mergeBatchSummaries(shards, c.summaries, &merged);
  if (!s.ok()) return fail(s.message());
  return finish(merged, c, "batch merge");
}

/// The lines of a running batch: one per entry as it finishes (failed ones only, on stderr,
/// when quiet); on a terminal also a status line of the entries running and the stage each
/// has done, overwritten in place. Called under runBatch's lock.
class Progress {
 public:
  Progress(bool quiet, std::size_t total) : quiet_(quiet), total_(total), tty_(!quiet && ::isatty(STDOUT_FILENO)) {
    winsize ws{};
    if (tty_ && ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 20) columns_ = ws.ws_col;
  }
  bool tty() const { return tty_; }
  void started(const std::string& name) {
    running_[name] = "";
    redraw();
  }
  void stage(const std::string& name, const StageReport& stage) {
    running_[name] = stage.name;
    redraw();
  }
  void finished(const BatchEntryResult& r, int finished, int total) {
    running_.erase(r.name);
    finished_ = finished;
    clear();
    if (!quiet_) {
      std::printf("%s\n", entryLine(r, finished, total).c_str());
    } else if (!r.passed()) {
      std::fprintf(stderr, "%s\n", entryLine(r, finished, total).c_str());
    }
    redraw();
  }

 private:
  void clear() {
    if (tty_) std::printf("\r\033[K");
  }
  void redraw() {
    clear();
    if (tty_ && !running_.empty()) {
      std::string line = "[" + std::to_string(finished_) + "/" + std::to_string(total_) + " done] running:";
      for (const auto& [name, stage] : running_) line += (line.back() == ':' ? " " : ", ") + name + (stage.empty() ? "" : " (" + stage + " done)");
      if (line.size() >= columns_) line = line.substr(0, columns_ - 4) + "...";  // a wrapped line would not be overwritten
      std::printf("%s", line.c_str());
    }
    std::fflush(stdout);
  }

  bool quiet_;
  std::size_t total_;
  bool tty_;
  std::size_t columns_ = 80;
  int finished_ = 0;
  std::map<std::string, std::string> running_;  // entry -> the stage it has done last
};

/// Every entry of the sources, sorted, each refusal of a flag, manifest or check first.
Status loadEntries(const BatchCommand& c, std::vector<BatchEntry>* all) {
  if (c.sources.empty()) return Status(StatusCode::kInvalidArgument, "batch: give a manifest or a folder of scans (see --help)");
  if (samePath(c.json_path, c.junit_path)) {
    return Status(StatusCode::kInvalidArgument, "batch: --json and --junit name the same file '" + c.json_path + "'");
  }
  if (c.jobs < 0) return Status(StatusCode::kInvalidArgument, "-j " + std::to_string(c.jobs) + " is negative; try -j 1, or -j 0 for one per core");
  // A bad --set would fail every entry: refused before anything is read.
  for (const std::string& a : c.sets) {
    CompilerConfig config;
    const Status s = applyConfigOverride(a, &config);
    if (!s.ok()) return Status(s.code(), withConfigHint(s.message()));
  }
  const BatchSourceOptions options{c.output_dir, c.config_file, c.sets, c.checks};
  for (const std::string& source : c.sources) {
    const Status s = loadBatchSource(source, options, all);
    if (!s.ok()) return s;
  }
  const Status s = finishBatchEntries(all);
  if (!s.ok()) return s;
  // The summaries never overwrite what the batch reads or writes: a scan, a map, a manifest.
  for (const std::string& out : {c.json_path, c.junit_path}) {
    for (const std::string& source : c.sources) {
      if (samePath(out, source)) return Status(StatusCode::kInvalidArgument, "batch: the summary '" + out + "' is the source '" + source + "': refusing to overwrite it");
    }
    for (const BatchEntry& e : *all) {
      for (const std::string& in : e.inputs) {
        if (samePath(out, in)) return Status(StatusCode::kInvalidArgument, "batch: the summary '" + out + "' is an input of entry '" + e.name + "': refusing to overwrite it");
      }
      if (samePath(out, e.output)) return Status(StatusCode::kInvalidArgument, "batch: the summary '" + out + "' is the map of entry '" + e.name + "'");
      if (!e.config_file.empty() && samePath(out, e.config_file)) {
        return Status(StatusCode::kInvalidArgument, "batch: the summary '" + out + "' is the config of entry '" + e.name + "'");
      }
    }
  }
  // A misspelt check fails the batch before anything is compiled.
  for (const BatchEntry& e : *all) {
    for (const std::string& text : e.checks) {
      StoreyCheck check;
      const Status p = parseStoreyCheck(text, &check);
      if (!p.ok()) return Status(p.code(), "entry '" + e.name + "': " + p.message());
    }
  }
  return Status::Ok();
}

int batchMain(const BatchCommand& c) {
  const auto t0 = std::chrono::steady_clock::now();
  BatchShard shard;
  Status s = c.shard.empty() ? Status::Ok() : parseBatchShard(c.shard, &shard);
  std::vector<BatchEntry> all;
  if (s.ok()) s = loadEntries(c, &all);
  if (!s.ok()) return fail(s.message());
  const std::vector<BatchEntry> entries = selectBatchShard(all, shard);

  Progress progress(c.quiet, entries.size());
  BatchRunOptions run;
  run.jobs = c.jobs == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : c.jobs;
  run.force = c.force;
  run.on_started = [&](const std::string& name) { progress.started(name); };
  if (progress.tty()) run.on_stage = [&](const std::string& name, const StageReport& r) { progress.stage(name, r); };
  run.on_finished = [&](const BatchEntryResult& r, int finished, int total) { progress.finished(r, finished, total); };
  BatchSummary summary;
  summary.shard = shard;
  summary.entries_total = static_cast<int>(all.size());
  summary.entries = runBatch(entries, run);
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return finish(summary, c, "batch");
}

}  // namespace

void addBatchCommand(CLI::App& app, const std::string& version, BatchCommand* c) {
  c->batch = app.add_subcommand(
      "batch",
      "compile many buildings for CI: each entry of a manifest (YAML) or each scan of a folder (.pcd .ply .xyz) into its map, "
      "skipping maps whose inputs, config and compiler are unchanged; one JSON and one JUnit summary; exit 0 if every map "
      "is there and every check passed, 2 if a check failed, 3 if an entry got no map, 1 on an error (docs/batch.md)");
  CLI::App* b = c->batch;
  b->add_option("sources", c->sources, "manifests (.yaml) and folders of scans");
  b->add_option("-o,--output-dir", c->output_dir,
                "folder for the maps of scans and of entries that name no output (NAME.pmap; created if missing)");
  b->add_option("--config", c->config_file, "YAML config for entries (and manifests) that name none");
  b->add_option("--set", c->sets, "override one parameter for every entry: key=value (repeatable; wins over the manifest)");
  b->add_option("--check", c->checks, "a check for every entry, e.g. \"storey 0 reaches storey 1\" (repeatable)");
  b->add_option("-j,--jobs", c->jobs, "entries compiled at the same time (0: one per core)")->capture_default_str();
  b->add_option("--shard", c->shard, "I/N: take the I-th of every N entries (sorted by name), for a CI matrix");
  b->add_option("--json", c->json_path, "the JSON summary to write")->capture_default_str();
  b->add_option("--junit", c->junit_path, "the JUnit XML summary to write")->capture_default_str();
  b->add_flag("--force", c->force, "compile every entry, even those whose map is up to date");
  b->add_flag("-q,--quiet", c->quiet, "print only failed entries (on stderr)");
  b->set_version_flag("--version", version);

  c->merge = b->add_subcommand("merge", "merge the JSON summaries of every shard of a batch into one JSON and one JUnit "
                                        "summary; the exit code as for the whole batch");
  c->merge->add_option("summaries", c->summaries, "the shards' JSON summaries")->required();
  c->merge->add_option("--json", c->json_path, "the merged JSON summary to write")->capture_default_str();
  c->merge->add_option("--junit", c->junit_path, "the merged JUnit XML summary to write")->capture_default_str();
  c->merge->add_flag("-q,--quiet", c->quiet, "print nothing on success");
  c->merge->set_version_flag("--version", version);
}

int runBatchCommand(const BatchCommand& c) { return c.merge->parsed() ? mergeMain(c) : batchMain(c); }

}  // namespace planemap::compiler
