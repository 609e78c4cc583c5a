// The entries of a batch: the manifest's YAML (yaml-cpp, as config_yaml.cpp reads configs),
// folders of scans, the sort and the shards.
#include "batch_manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "planemap/common/one_line.hpp"

namespace fs = std::filesystem;

namespace planemap::compiler {
namespace {

Status bad(const std::string& source, const std::string& what) {
  return Status(StatusCode::kInvalidArgument, source + ": " + what);
}

/// `path` as written in the manifest: relative paths from the manifest's folder.
std::string resolve(const std::string& dir, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute() || dir.empty()) return path;
  return (fs::path(dir) / path).lexically_normal().string();
}

/// A scalar or a list of scalars, as strings.
Status stringList(const YAML::Node& node, const std::string& where, std::vector<std::string>* out) {
  if (node.IsScalar()) {
    out->push_back(node.as<std::string>());
    return Status::Ok();
  }
  if (!node.IsSequence()) return Status(StatusCode::kInvalidArgument, where + " must be a text or a list of texts");
  for (const YAML::Node& item : node) {
    if (!item.IsScalar()) return Status(StatusCode::kInvalidArgument, where + " must be a list of texts");
    out->push_back(item.as<std::string>());
  }
  return Status::Ok();
}

Status scalar(const YAML::Node& node, const std::string& where, std::string* out) {
  if (!node.IsScalar()) return Status(StatusCode::kInvalidArgument, where + " must be a text");
  *out = node.as<std::string>();
  return Status::Ok();
}

Status checkName(const std::string& name, const std::string& where) {
  if (name.empty()) return Status(StatusCode::kInvalidArgument, where + " has an empty name");
  for (const char c : name) {
    if (c == '/' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return Status(StatusCode::kInvalidArgument, where + " name '" + oneLine(name) + "' has a '/' or a control character");
    }
  }
  return Status::Ok();
}

/// The output of an entry that names none: <output_dir>/<name>.pmap.
Status defaultOutput(const std::string& output_dir, const std::string& where, BatchEntry* e) {
  if (output_dir.empty()) {
    return Status(StatusCode::kInvalidArgument, where + " ('" + e->name + "') has no output: give it one or pass --output-dir DIR");
  }
  e->output = (fs::path(output_dir) / (e->name + ".pmap")).lexically_normal().string();
  return Status::Ok();
}

const std::set<std::string> kTopKeys = {"output_dir", "config", "set", "checks", "entries"};
const std::set<std::string> kEntryKeys = {"name", "input", "inputs", "output", "config", "set", "checks"};

Status parseEntry(const YAML::Node& node, const std::string& where, const std::string& dir, const std::string& output_dir,
                  const BatchEntry& defaults, BatchEntry* e) {
  if (!node.IsMap()) return Status(StatusCode::kInvalidArgument, where + " must be a map (name:, input:, output:, ...)");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!kEntryKeys.count(key)) {
      return Status(StatusCode::kInvalidArgument, where + " has an unknown key '" + oneLine(key) +
                                                      "' (known: name, input, inputs, output, config, set, checks)");
    }
  }
  *e = defaults;
  if (!node["name"]) return Status(StatusCode::kInvalidArgument, where + " has no name");
  Status s = scalar(node["name"], where + ".name", &e->name);
  if (!s.ok()) return s;
  s = checkName(e->name, where);
  if (!s.ok()) return s;
  const std::string named = where + " ('" + e->name + "')";
  if (node["input"] && node["inputs"]) return Status(StatusCode::kInvalidArgument, named + " has both input and inputs");
  const YAML::Node in = node["input"] ? node["input"] : node["inputs"];
  if (!in) return Status(StatusCode::kInvalidArgument, named + " has no input (input: scan.pcd or inputs: [a.pcd, b.ply])");
  std::vector<std::string> inputs;
  s = stringList(in, named + ".inputs", &inputs);
  if (!s.ok()) return s;
  if (inputs.empty()) return Status(StatusCode::kInvalidArgument, named + " has an empty list of inputs");
  for (const std::string& i : inputs) e->inputs.push_back(resolve(dir, i));
  if (node["output"]) {
    s = scalar(node["output"], named + ".output", &e->output);
    if (!s.ok()) return s;
    e->output = resolve(dir, e->output);
  } else {
    s = defaultOutput(output_dir, named, e);
    if (!s.ok()) return s;
  }
  if (node["config"]) {
    s = scalar(node["config"], named + ".config", &e->config_file);
    if (!s.ok()) return s;
    e->config_file = resolve(dir, e->config_file);
  }
  if (node["set"]) {
    s = stringList(node["set"], named + ".set", &e->sets);
    if (!s.ok()) return s;
  }
  if (node["checks"]) {
    s = stringList(node["checks"], named + ".checks", &e->checks);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

/// --set and --check of the command line come after the manifest's own.
void appendCommandLine(const BatchSourceOptions& options, BatchEntry* e) {
  e->sets.insert(e->sets.end(), options.sets.begin(), options.sets.end());
  e->checks.insert(e->checks.end(), options.checks.begin(), options.checks.end());
}

}  // namespace

const std::vector<std::string>& batchFolderExtensions() {
  static const std::vector<std::string> kExtensions = {".pcd", ".ply", ".xyz"};
  return kExtensions;
}

Status parseBatchManifest(const std::string& yaml_text, const std::string& source, const std::string& manifest_dir,
                          const BatchSourceOptions& options, std::vector<BatchEntry>* entries) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return bad(source, "not valid YAML: " + oneLine(e.what()));
  }
  if (!root.IsMap()) return bad(source, "a manifest is a YAML map with an 'entries:' list (docs/batch.md)");
  try {
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (!kTopKeys.count(key)) {
        return bad(source, "unknown key '" + oneLine(key) + "' (known: output_dir, config, set, checks, entries)");
      }
    }
    // The manifest's defaults: --output-dir wins over its output_dir, its config over --config.
    std::string output_dir = options.output_dir, manifest_output_dir;
    BatchEntry defaults;
    defaults.config_file = options.config_file;
    Status s;
    if (root["output_dir"]) s = scalar(root["output_dir"], "output_dir", &manifest_output_dir);
    if (output_dir.empty() && !manifest_output_dir.empty()) output_dir = resolve(manifest_dir, manifest_output_dir);
    if (s.ok() && root["config"]) {
      s = scalar(root["config"], "config", &defaults.config_file);
      defaults.config_file = resolve(manifest_dir, defaults.config_file);
    }
    if (s.ok() && root["set"]) s = stringList(root["set"], "set", &defaults.sets);
    if (s.ok() && root["checks"]) s = stringList(root["checks"], "checks", &defaults.checks);
    if (!s.ok()) return bad(source, s.message());
    const YAML::Node list = root["entries"];
    if (!list || !list.IsSequence()) return bad(source, "no 'entries:' list (docs/batch.md)");
    for (std::size_t i = 0; i < list.size(); ++i) {
      BatchEntry e;
      s = parseEntry(list[i], "entry " + std::to_string(i + 1), manifest_dir, output_dir, defaults, &e);
      if (!s.ok()) return bad(source, s.message());
      appendCommandLine(options, &e);
      entries->push_back(std::move(e));
    }
  } catch (const YAML::Exception& e) {
    return bad(source, oneLine(e.what()));
  }
  return Status::Ok();
}

Status loadBatchSource(const std::string& path, const BatchSourceOptions& options, std::vector<BatchEntry>* entries) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (options.output_dir.empty()) {
      return Status(StatusCode::kInvalidArgument, "the folder '" + path + "' needs --output-dir DIR for its maps");
    }
    std::vector<fs::path> scans;
    for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
      std::string ext = it->path().extension().string();
      for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));  // SCAN.PCD too, as the reader
      const auto& known = batchFolderExtensions();
      if (std::find(known.begin(), known.end(), ext) != known.end() && !it->is_directory(ec)) scans.push_back(it->path());
    }
    if (ec) return Status(StatusCode::kIoError, "cannot list the folder '" + path + "': " + ec.message());
    if (scans.empty()) return Status(StatusCode::kEmptyInput, "the folder '" + path + "' has no scans (.pcd, .ply, .xyz)");
    for (const fs::path& scan : scans) {
      BatchEntry e;
      e.name = scan.stem().string();
      const Status s = checkName(e.name, "the scan '" + scan.string() + "'");
      if (!s.ok()) return s;
      e.inputs = {scan.lexically_normal().string()};
      e.output = (fs::path(options.output_dir) / (e.name + ".pmap")).lexically_normal().string();
      e.config_file = options.config_file;
      appendCommandLine(options, &e);
      entries->push_back(std::move(e));
    }
    return Status::Ok();
  }
  std::ifstream in(path);
  if (!in) {
    return Status(StatusCode::kNotFound, "cannot read '" + path + "' (a batch takes manifests and folders of scans)");
  }
  std::stringstream text;
  text << in.rdbuf();
  return parseBatchManifest(text.str(), path, fs::path(path).parent_path().string(), options, entries);
}

Status finishBatchEntries(std::vector<BatchEntry>* entries) {
  std::sort(entries->begin(), entries->end(), [](const BatchEntry& a, const BatchEntry& b) { return a.name < b.name; });
  // Absolute first: weakly_canonical leaves a relative path none of whose folders exist as it is.
  auto canonical = [](const std::string& path) {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(fs::absolute(path, ec), ec);
    return ec ? fs::path(path).lexically_normal().string() : c.lexically_normal().string();
  };
  std::map<std::string, std::string> inputs;  // canonical input -> entry name
  for (const BatchEntry& e : *entries) {
    for (const std::string& in : e.inputs) inputs.emplace(canonical(in), e.name);
  }
  std::map<std::string, std::string> outputs;  // canonical output -> entry name
  for (std::size_t i = 0; i < entries->size(); ++i) {
    const BatchEntry& e = (*entries)[i];
    if (i > 0 && (*entries)[i - 1].name == e.name) {
      return Status(StatusCode::kInvalidArgument, "two entries are named '" + e.name +
                                                      "' (the names of a batch must differ: rename one in a manifest)");
    }
    const std::string key = canonical(e.output);
    const auto input = inputs.find(key);
    if (input != inputs.end()) {
      return Status(StatusCode::kInvalidArgument, "the entry '" + e.name + "' would write its map over '" + e.output +
                                                      "', an input of '" + input->second + "'");
    }
    const auto [it, fresh] = outputs.emplace(key, e.name);
    if (!fresh) {
      return Status(StatusCode::kInvalidArgument, "the entries '" + it->second + "' and '" + e.name + "' both write '" +
                                                      e.output + "'");
    }
  }
  return Status::Ok();
}

Status parseBatchShard(const std::string& text, BatchShard* shard) {
  const std::size_t slash = text.find('/');
  auto number = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *v = std::stoi(s);
    return true;
  };
  BatchShard sh;
  if (slash == std::string::npos || !number(text.substr(0, slash), &sh.index) || !number(text.substr(slash + 1), &sh.count) ||
      sh.count < 1 || sh.index < 1 || sh.index > sh.count) {
    return Status(StatusCode::kInvalidArgument, "--shard '" + oneLine(text) + "' is not I/N with 1 <= I <= N, e.g. --shard 1/4");
  }
  *shard = sh;
  return Status::Ok();
}

std::vector<BatchEntry> selectBatchShard(const std::vector<BatchEntry>& sorted, const BatchShard& shard) {
  std::vector<BatchEntry> out;
  for (std::size_t i = static_cast<std::size_t>(shard.index - 1); i < sorted.size(); i += static_cast<std::size_t>(shard.count)) {
    out.push_back(sorted[i]);
  }
  return out;
}

}  // namespace planemap::compiler
