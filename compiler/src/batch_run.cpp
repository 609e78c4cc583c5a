// One entry at a time on each of `jobs` threads: config, input digests, the cache rule,
// compileFiles and writeMap, then the checks.
#include "batch_run.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <new>
#include <sstream>
#include <thread>

#include "batch_checks.hpp"
#include "error_hints.hpp"
#include "planemap/common/map_io.hpp"
#include "planemap/compiler/cloud_io.hpp"
#include "planemap/compiler/config_yaml.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/version.hpp"

namespace fs = std::filesystem;

namespace planemap::compiler {
namespace {

/// Map files are read and written one at a time (HDF5 serialises them anyway); compiles run
/// side by side.
std::mutex& mapFileMutex() {
  static std::mutex m;
  return m;
}

/// The SHA-256 of each input's bytes, as compileFiles records them (cloud_io.cpp).
Status hashInputs(const std::vector<std::string>& inputs, std::vector<std::string>* digests) {
  for (const std::string& path : inputs) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return Status(StatusCode::kNotFound, path + ": no such file");
    if (fs::is_directory(path, ec)) return Status(StatusCode::kIoError, path + ": is a folder, not a cloud file");
    // One read of the whole file (a character at a time through istreambuf_iterator took a
    // third of an unchanged batch's time).
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    const std::streamoff size = in ? static_cast<std::streamoff>(in.tellg()) : -1;
    if (size < 0) return Status(StatusCode::kIoError, path + ": cannot be read");
    std::string bytes(static_cast<std::size_t>(size), '\0');
    in.seekg(0);
    if (!in.read(bytes.data(), size)) return Status(StatusCode::kIoError, path + ": cannot be read");
    digests->push_back(sha256Hex(bytes));
  }
  return Status::Ok();
}

void recordMap(const BatchEntry& entry, const Map& map, BatchEntryResult* r) {
  r->planes = static_cast<int>(map.planes.size());
  r->connections = static_cast<int>(map.connections.size());
  r->storeys = batchStoreys(map);
  for (const std::string& text : entry.checks) {
    BatchCheckResult c;
    c.check = text;
    StoreyCheck check;
    const Status s = parseStoreyCheck(text, &check);
    if (!s.ok()) {
      c.message = s.message();
    } else {
      const CheckOutcome o = evaluateStoreyCheck(check, map, r->storeys);
      c.passed = o.passed;
      c.message = o.message;
    }
    r->checks.push_back(std::move(c));
  }
}

/// The entry's map: kept when up to date, else compiled and written.
Status entryMap(const BatchEntry& entry, bool force, const StageCallback& on_stage, Map* map, BatchEntryResult* r) {
  CompilerConfig config;
  Status s = batchEntryConfig(entry, &config);
  if (!s.ok()) return s;
  std::vector<std::string> digests;
  s = hashInputs(entry.inputs, &digests);
  if (!s.ok()) return s;
  const BatchCacheKey key = batchCacheKey(digests, config);
  std::error_code ec;
  if (force) {
    r->reason = "--force";
  } else if (!fs::exists(entry.output, ec)) {
    r->reason = "no map at the output yet";
  } else {
    Status read;
    {
      const std::lock_guard<std::mutex> lock(mapFileMutex());
      read = readMap(entry.output, map);
    }
    r->reason = read.ok() ? batchStaleReason(map->meta, key) : "the map at the output does not load: " + read.message();
    if (r->reason.empty()) {
      r->map = BatchMapOutcome::kUpToDate;
      return Status::Ok();
    }
  }
  s = checkOutputNotInput(entry.inputs, entry.output);
  if (!s.ok()) return s;
  const fs::path dir = fs::path(entry.output).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) return Status(StatusCode::kIoError, "cannot create the output folder '" + dir.string() + "': " + ec.message());
  }
  CompileReport report;
  *map = Map{};
  s = compileFiles(entry.inputs, config, map, &report, on_stage);
  if (!s.ok()) return Status(s.code(), withCompileHint(s.message(), config, report));
  {
    const std::lock_guard<std::mutex> lock(mapFileMutex());
    s = writeMap(*map, entry.output);
  }
  if (!s.ok()) return s;
  r->map = BatchMapOutcome::kCompiled;
  return Status::Ok();
}

BatchEntryResult runEntry(const BatchEntry& entry, bool force, const StageCallback& on_stage) {
  const auto t0 = std::chrono::steady_clock::now();
  BatchEntryResult r;
  r.name = entry.name;
  r.inputs = entry.inputs;
  r.output = entry.output;
  Map map;
  // A worker thread must not end the batch: what escapes one entry (a cloud too large for
  // memory) fails that entry alone, and the others and the summaries still come.
  Status s;
  try {
    s = entryMap(entry, force, on_stage, &map, &r);
  } catch (const std::bad_alloc&) {
    s = Status(StatusCode::kInvalidArgument, "out of memory compiling '" + entry.name + "'");
  } catch (const std::exception& e) {
    s = Status(StatusCode::kInternal, "compiling '" + entry.name + "' failed: " + e.what());
  }
  if (s.ok()) {
    recordMap(entry, map, &r);
  } else {
    r.map = BatchMapOutcome::kFailed;
    r.error = s.message();
  }
  r.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

BatchCacheKey batchCacheKey(const std::vector<std::string>& input_sha256, const CompilerConfig& config) {
  return BatchCacheKey{input_sha256, configToYaml(config), std::string("planemapc ") + PLANEMAP_VERSION_STRING};
}

std::string batchStaleReason(const MapMetadata& meta, const BatchCacheKey& key) {
  if (meta.input_sha256 != key.input_sha256) return "the inputs changed";
  if (meta.config_yaml != key.config_yaml) return "the config changed";
  if (meta.compiler_version != key.compiler_version) return "built by " + meta.compiler_version + ", this is " + key.compiler_version;
  return "";
}

Status batchEntryConfig(const BatchEntry& entry, CompilerConfig* config) {
  *config = CompilerConfig{};
  if (!entry.config_file.empty()) {
    std::ifstream in(entry.config_file);
    if (!in) return Status(StatusCode::kNotFound, "cannot read config file '" + entry.config_file + "'");
    std::stringstream text;
    text << in.rdbuf();
    const Status s = applyConfigYaml(text.str(), entry.config_file, config);
    if (!s.ok()) return Status(s.code(), withConfigHint(s.message()));
  }
  for (const std::string& a : entry.sets) {
    const Status s = applyConfigOverride(a, config);
    if (!s.ok()) return Status(s.code(), withConfigHint(s.message()));
  }
  return Status::Ok();
}

std::vector<BatchEntryResult> runBatch(const std::vector<BatchEntry>& entries, const BatchRunOptions& options) {
  std::vector<BatchEntryResult> results(entries.size());
  std::atomic<std::size_t> next{0};
  std::mutex report_mutex;
  int finished = 0;
  auto work = [&] {
    for (std::size_t i = next++; i < entries.size(); i = next++) {
      if (options.on_started) {
        const std::lock_guard<std::mutex> lock(report_mutex);
        options.on_started(entries[i].name);
      }
      StageCallback on_stage;
      if (options.on_stage) {
        on_stage = [&, i](const StageReport& stage) {
          const std::lock_guard<std::mutex> lock(report_mutex);
          options.on_stage(entries[i].name, stage);
        };
      }
      results[i] = runEntry(entries[i], options.force, on_stage);
      const std::lock_guard<std::mutex> lock(report_mutex);
      ++finished;
      if (options.on_finished) options.on_finished(results[i], finished, static_cast<int>(entries.size()));
    }
  };
  const std::size_t jobs = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, options.jobs)), entries.size());
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < jobs; ++t) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  return results;
}

}  // namespace planemap::compiler
