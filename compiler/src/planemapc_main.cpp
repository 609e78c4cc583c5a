// planemapc: compile building point clouds into plane-graph maps; inspect and validate maps.
// Thin: parse flags, build a config, call the library, print.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planemap/common/map_io.hpp"
#include "planemap/common/map_layout.hpp"
#include "planemap/common/map_signature.hpp"
#include "planemap/compiler/config_yaml.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/compiler/render.hpp"
#include "planemap/compiler/report_html.hpp"
#include "planemap/compiler/cloud_io.hpp"
#include "file_output.hpp"
#include "planemap/common/version_text.hpp"
#include "error_hints.hpp"
#include "planemapc_batch.hpp"
#include "planemapc_diff.hpp"
#include "planemapc_explain.hpp"
#include "planemap/common/guarded_main.hpp"

namespace pc = planemap::compiler;
using pc::withCompileHint;
using pc::withConfigHint;
using planemap::Status;

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "planemapc: error: %s\n", message.c_str());
  return 1;
}

std::string fmtNum(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double safeAreaM2(const planemap::Plane& p) {
  std::size_t safe = 0;
  for (std::uint8_t s : p.grid.states) safe += s == static_cast<std::uint8_t>(planemap::CellState::kSafe) ? 1 : 0;
  return static_cast<double>(safe) * p.grid.resolution_m * p.grid.resolution_m;
}

nlohmann::json vec3(const planemap::Vec3& v) { return {v.x(), v.y(), v.z()}; }

/// The defaults, then the YAML file if given, then each --set in order.
Status loadConfig(const std::string& config_file, const std::vector<std::string>& sets, pc::CompilerConfig* config) {
  if (!config_file.empty()) {
    std::ifstream in(config_file);
    if (!in) return Status(planemap::StatusCode::kNotFound, "cannot read config file '" + config_file + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    const Status s = pc::applyConfigYaml(ss.str(), config_file, config);
    if (!s.ok()) return s;
  }
  for (const std::string& a : sets) {
    const Status s = pc::applyConfigOverride(a, config);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

int runBuild(const std::vector<std::string>& inputs, const std::string& output, const std::string& config_file,
             const std::vector<std::string>& sets, bool verbose, bool quiet, const std::string& stats_path) {
  // Before anything is read or written: an output over an input would destroy the input.
  const Status paths_ok = pc::checkOutputNotInput(inputs, output);
  if (!paths_ok.ok()) return fail(paths_ok.message());
  if (!stats_path.empty()) {
    std::vector<std::string> taken = inputs;
    taken.push_back(output);
    const Status stats_ok = pc::checkOutputNotInput(taken, stats_path);
    if (!stats_ok.ok()) return fail("--stats: " + stats_ok.message());
  }
  pc::CompilerConfig config;
  const Status config_status = loadConfig(config_file, sets, &config);
  if (!config_status.ok()) return fail(withConfigHint(config_status.message()));
  if (verbose) std::printf("config:\n%s", pc::configToYaml(config).c_str());
  const bool tty = ::isatty(STDOUT_FILENO);
  auto on_stage = [&](const pc::StageReport& r) {
    if (quiet) return;
    std::printf("%s%-11s [%8.1f ms] %s\n", tty ? "\r\033[K" : "", r.name.c_str(), r.ms, r.summary.c_str());
    std::fflush(stdout);
  };
  planemap::Map map;
  pc::CompileReport report;
  Status s = pc::compileFiles(inputs, config, &map, &report, on_stage);
  if (!s.ok()) return fail(withCompileHint(s.message(), config, report));
  s = planemap::writeMap(map, output);
  if (!s.ok()) return fail(s.message());
  if (!stats_path.empty()) {
    nlohmann::json stats = {{"map", output},
                            {"input_points", report.input_points},
                            {"non_finite_dropped", report.non_finite_dropped},
                            {"analysed_points", report.analysed_points},
                            {"total_ms", report.total_ms},
                            {"stages", nlohmann::json::array()}};
    for (const pc::StageReport& r : report.stages) stats["stages"].push_back({{"name", r.name}, {"ms", r.ms}, {"summary", r.summary}});
    s = pc::writeFileAtomically(stats_path, stats.dump(1) + "\n");
    if (!s.ok()) return fail(s.message());
  }
  planemap::MapFileSizes sizes;
  if (!quiet && planemap::mapFileSizes(output, &sizes).ok()) {
    std::printf("wrote %s: %zu planes, %zu connections, %zu vertices, %zu edges, %.1f KB in %.0f ms\n", output.c_str(),
                map.planes.size(), map.connections.size(), map.vertices.size(), map.edges.size(), sizes.total / 1024.0,
                report.total_ms);
  }
  return 0;
}

/// The summary `inspect --json` prints (and the report shows).
nlohmann::json inspectJson(const std::string& path, const planemap::Map& map, const planemap::MapFileSizes& sizes) {
  nlohmann::json j;
  j["file"] = path;
  j["frame_id"] = map.meta.frame_id;
  j["compiler_version"] = map.meta.compiler_version;
  j["input_sha256"] = map.meta.input_sha256;
  j["planes"] = nlohmann::json::array();
  for (const planemap::Plane& p : map.planes) {
    nlohmann::json jp;
    jp["id"] = p.id;
    jp["kind"] = planemap::toString(p.kind);
    jp["normal"] = vec3(p.normal());
    jp["offset"] = p.offset();
    jp["inclination_deg"] = p.inclination_rad * 180.0 / M_PI;
    jp["area_m2"] = safeAreaM2(p);
    jp["polygon_world"] = nlohmann::json::array();
    for (const planemap::Vec2& v : p.polygon) jp["polygon_world"].push_back(vec3(p.world_from_plane * planemap::Vec3(v.x(), v.y(), 0.0)));
    jp["grid"] = {{"rows", p.grid.rows}, {"cols", p.grid.cols}, {"resolution_m", p.grid.resolution_m}};
    j["planes"].push_back(jp);
  }
  j["connections"] = nlohmann::json::array();
  for (const planemap::Connection& c : map.connections) {
    j["connections"].push_back({{"planes", {c.plane_a, c.plane_b}},
                                {"endpoints", {vec3(c.endpoint0), vec3(c.endpoint1)}},
                                {"status", planemap::toString(c.status)}});
  }
  nlohmann::json vertices = nlohmann::json::array(), edges = nlohmann::json::array();
  for (const planemap::GraphVertex& v : map.vertices) vertices.push_back({{"connection", v.connection}, {"position", vec3(v.position)}});
  for (const planemap::GraphEdge& e : map.edges) {
    edges.push_back({{"vertices", {e.vertex_a, e.vertex_b}}, {"plane", e.plane}, {"cost_m", e.cost_m}});
  }
  j["graph"] = {{"vertices", vertices}, {"edges", edges}};
  j["bytes"] = {{"planes", sizes.planes}, {"connections", sizes.connections}, {"graph", sizes.graph}, {"total", sizes.total}};
  return j;
}

/// `planemapc sign MAP --key KEY`.
int runSign(const std::string& map_path, const std::string& key_path) {
  planemap::SecretKey key;
  Status s = planemap::readSecretKeyFile(key_path, &key);
  if (!s.ok()) return fail(s.message());
  s = planemap::signMapFile(map_path, key);
  if (!s.ok()) return fail(s.message());
  std::printf("%s: signed by key %s\n", map_path.c_str(), planemap::keyId(key.publicKey()).c_str());
  return 0;
}

/// `planemapc keygen KEY`: KEY (secret, mode 0600) and KEY.pub.
int runKeygen(const std::string& secret_path, bool force) {
  const std::string public_path = secret_path + ".pub";
  planemap::PublicKey pub;
  const Status s = planemap::generateKeyFiles(secret_path, public_path, force, &pub);
  if (!s.ok()) return fail(s.message());
  std::printf("key %s\n  secret: %s (mode 0600: keep it in the CI's secret store, never on a robot)\n"
              "  public: %s (for planemap-plan --trusted-key on the robots)\n",
              planemap::keyId(pub).c_str(), secret_path.c_str(), public_path.c_str());
  return 0;
}

int runInspect(const std::string& path, bool json) {
  planemap::Map map;
  Status s = planemap::readMap(path, &map);
  if (!s.ok()) return fail(s.message());
  planemap::MapFileSizes sizes;
  s = planemap::mapFileSizes(path, &sizes);
  if (!s.ok()) return fail(s.message());
  planemap::MapSignatureInfo sig;
  s = planemap::readMapSignatureInfo(path, &sig);
  if (!s.ok()) return fail(s.message());
  nlohmann::json j = inspectJson(path, map, sizes);
  j["signature"] = {{"block", sig.has_block}, {"signed", sig.is_signed}};
  if (sig.is_signed) j["signature"]["key_id"] = planemap::keyId(sig.signer);
  if (json) {
    std::printf("%s\n", j.dump(1).c_str());
    return 0;
  }
  std::printf("%s: %zu planes, %zu connections, %zu vertices, %zu edges, %.1f KB (planes %.1f KB)\n", path.c_str(),
              map.planes.size(), map.connections.size(), map.vertices.size(), map.edges.size(), sizes.total / 1024.0,
              sizes.planes / 1024.0);
  std::printf("  %s\n", !sig.has_block  ? "unsigned (format 1.2 or older: no signature block)"
                        : sig.is_signed ? ("signed by key " + planemap::keyId(sig.signer) + " (not checked here: "
                                           "planemapc validate --trusted-key PUB checks it)").c_str()
                                        : "unsigned (planemapc sign signs it)");
  for (const planemap::Plane& p : map.planes) {
    const planemap::Vec3 n = p.normal();
    std::printf("  plane %2d  %-5s  incl %5.1f deg  normal (%6.3f %6.3f %6.3f)  offset %7.3f m  safe %7.1f m^2  grid %dx%d\n",
                p.id, planemap::toString(p.kind), p.inclination_rad * 180.0 / M_PI, n.x(), n.y(), n.z(), p.offset(),
                safeAreaM2(p), p.grid.rows, p.grid.cols);
  }
  for (std::size_t i = 0; i < map.connections.size(); ++i) {
    const planemap::Connection& c = map.connections[i];
    std::printf("  connection %2zu  planes %d-%d  length %.2f m  %s\n", i, c.plane_a, c.plane_b, (c.endpoint1 - c.endpoint0).norm(),
                planemap::toString(c.status));
  }
  return 0;
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app{"planemapc: compile building point clouds into plane-graph maps (.pmap)", "planemapc"};
  app.require_subcommand(1);
  const std::string version = planemap::versionText("planemapc", true, true);
  app.set_version_flag("--version", version);

  std::vector<std::string> inputs, sets;
  std::string output, config_file, map_path;
  bool verbose = false, quiet = false, json = false;
  CLI::App* build = app.add_subcommand("build", "compile clouds (.pcd .ply .xyz .txt .csv) into one map");
  build->add_option("inputs", inputs, "input clouds, merged into one")->required();
  build->add_option("-o,--output", output, "output map file (.pmap)")->required();
  build->add_option("--config", config_file, "YAML config (see docs/parameters.md)");
  build->add_option("--set", sets, "override one parameter: key=value (repeatable)");
  std::string up;
  build->add_option("--up", up, "the cloud's up direction x,y,z (default: estimated from its level surfaces; same as --set gravity.up=x,y,z)");
  build->add_flag("-v,--verbose", verbose, "print the config used");
  build->add_flag("-q,--quiet", quiet, "print nothing on success");
  std::string stats_path;
  build->add_option("--stats", stats_path, "also write the per-stage timings and counts as JSON (for planemapc report)");
  build->set_version_flag("--version", version);

  CLI::App* inspect = app.add_subcommand("inspect", "summarise a map (planes, connections, graph, bytes)");
  inspect->add_option("map", map_path, "map file")->required();
  inspect->add_flag("--json", json, "print JSON");
  inspect->set_version_flag("--version", version);

  std::string explain_from, explain_to;
  CLI::App* explain = app.add_subcommand("explain", "why two places are not joined: the nearest pair of planes on the way "
                                                    "that touch but are not connected, and the reason; exit 0 if the "
                                                    "two are joined, 2 if not, 1 on an error");
  explain->add_option("map", map_path, "map file")->required();
  explain->add_option("--from", explain_from, "a point x,y,z on the map")->required();
  explain->add_option("--to", explain_to, "another point x,y,z")->required();
  explain->add_flag("--json", json, "print JSON");
  explain->set_version_flag("--version", version);

  std::string diff_old, diff_new;
  CLI::App* diff = app.add_subcommand("diff", "what changed from one map of a building to another: planes and connections "
                                              "added, removed or changed, and storeys that no longer reach each other; "
                                              "exit 0 if every pair of storeys the old map joined is still joined, 2 if "
                                              "not, 1 on an error");
  diff->add_option("old", diff_old, "the old map file")->required();
  diff->add_option("new", diff_new, "the new map file")->required();
  diff->add_flag("--json", json, "print JSON");
  diff->set_version_flag("--version", version);

  pc::BatchCommand batch_command;
  pc::addBatchCommand(app, version, &batch_command);

  std::string trusted_key;
  CLI::App* validate = app.add_subcommand("validate", "check a map file; exit 0 if it is good");
  validate->add_option("map", map_path, "map file")->required();
  validate->add_option("--trusted-key", trusted_key, "also require a signature by this public key (planemapc keygen's .pub)");
  validate->set_version_flag("--version", version);

  std::string key_path;
  bool force = false;
  CLI::App* keygen = app.add_subcommand("keygen", "make an Ed25519 key pair for signing maps: KEY (secret, mode 0600) and KEY.pub");
  keygen->add_option("key", key_path, "the secret key file to write; the public key goes to KEY.pub")->required();
  keygen->add_flag("--force", force, "replace existing key files");
  keygen->set_version_flag("--version", version);

  CLI::App* sign = app.add_subcommand("sign", "sign a map in place with a secret key (robots load it with --trusted-key KEY.pub)");
  sign->add_option("map", map_path, "map file (format 1.3, as planemapc build writes it)")->required();
  sign->add_option("--key", key_path, "secret key file from planemapc keygen")->required();
  sign->set_version_flag("--version", version);

  std::string render_dir, trajectory_path;
  CLI::App* render = app.add_subcommand(
      "render", "pictures (per-plane states and ESDF, 3D overview, speed plot) and PLY exports of a map");
  render->add_option("map", map_path, "map file")->required();
  render->add_option("--trajectory", trajectory_path, "a trajectory from planemap-plan -o (.csv or .json)");
  render->add_option("-o,--output-dir", render_dir, "folder for the pictures (created if missing)")->required();
  render->set_version_flag("--version", version);

  bool markdown = false;
  std::string report_out, cloud_path, report_stats, report_traj;
  CLI::App* report = app.add_subcommand("report", "one self-contained HTML page: 3D scene with layer toggles, speed profile, summary, timings");
  report->add_option("map", map_path, "map file")->required();
  report->add_option("--trajectory", report_traj, "a trajectory from planemap-plan -o (.json carries the plan summary and the searched path)");
  report->add_option("--cloud", cloud_path, "an input cloud to show a sample of (.pcd .ply .xyz)");
  report->add_option("--stats", report_stats, "per-stage timings from planemapc build --stats");
  report->add_option("-o,--output", report_out, "the HTML file to write")->required();
  report->set_version_flag("--version", version);

  CLI::App* config_cmd = app.add_subcommand("config", "print the default config as YAML (a template for --config)");
  config_cmd->add_option("--config", config_file, "print this config file merged over the defaults instead");
  config_cmd->add_option("--set", sets, "override one parameter: key=value (repeatable)");
  config_cmd->add_flag("--markdown", markdown, "print the parameter table of docs/parameters.md");
  config_cmd->set_version_flag("--version", version);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(e.what() + std::string(" (see --help)"));
  }
  if (config_cmd->parsed()) {
    if (markdown) {
      std::printf("| key | default | range | meaning |\n|---|---|---|---|\n");
      for (const pc::ParameterInfo& p : pc::compilerParameters()) {
        std::printf("| `%s` | %s | %s | %s |\n", p.key.c_str(), p.default_value.c_str(),
                    p.type == "string" ? "text" : (fmtNum(p.min) + " .. " + fmtNum(p.max)).c_str(), p.help.c_str());
      }
      return 0;
    }
    pc::CompilerConfig config;
    const Status config_status = loadConfig(config_file, sets, &config);
    if (!config_status.ok()) return fail(withConfigHint(config_status.message()));
    std::printf("%s", pc::configToYaml(config).c_str());
    return 0;
  }
  if (render->parsed()) {
    planemap::Map map;
    Status s = planemap::readMap(map_path, &map);
    if (!s.ok()) return fail(s.message());
    pc::TrajectoryFile trajectory;
    if (!trajectory_path.empty()) {
      s = pc::readTrajectoryFile(trajectory_path, map, &trajectory);
      if (!s.ok()) return fail(s.message());
    }
    std::error_code ec;
    std::filesystem::create_directories(render_dir, ec);
    if (ec) return fail("cannot create the output folder '" + render_dir + "': " + ec.message());
    std::vector<std::string> written;
    s = pc::renderAll(map, trajectory_path.empty() ? nullptr : &trajectory, render_dir, pc::RenderConfig{}, &written);
    if (!s.ok()) return fail(s.message());
    for (const std::string& w : written) std::printf("%s\n", w.c_str());
    return 0;
  }
  if (report->parsed()) {
    planemap::Map map;
    Status s = planemap::readMap(map_path, &map);
    if (!s.ok()) return fail(s.message());
    planemap::MapFileSizes sizes;
    s = planemap::mapFileSizes(map_path, &sizes);
    if (!s.ok()) return fail(s.message());
    pc::ReportInputs in;
    in.map = &map;
    in.title = map_path;
    in.inspect_json = inspectJson(map_path, map, sizes).dump();
    pc::TrajectoryFile trajectory;
    if (!report_traj.empty()) {
      s = pc::readTrajectoryFile(report_traj, map, &trajectory);
      if (!s.ok()) return fail(s.message());
      in.trajectory = &trajectory;
    }
    if (!report_stats.empty()) {
      std::ifstream f(report_stats);
      if (!f) return fail("cannot read stats file '" + report_stats + "'");
      std::stringstream ss;
      ss << f.rdbuf();
      if (!nlohmann::json::accept(ss.str())) return fail("stats file '" + report_stats + "' is not JSON");
      in.build_stats_json = ss.str();
    }
    if (!cloud_path.empty()) {
      pc::PointCloud cloud;
      pc::CloudLoadStats info;
      s = pc::loadCloudFile(cloud_path, &cloud, &info);
      if (!s.ok()) return fail(s.message());
      const std::size_t step = std::max<std::size_t>(1, cloud.points.size() / 100000);
      for (std::size_t i = 0; i < cloud.points.size(); i += step) in.cloud_sample.push_back(cloud.points[i]);
    }
    in.threejs_dir = pc::findThreejsDir();
    s = pc::writeReportHtml(in, report_out);
    if (!s.ok()) return fail(s.message());
    std::printf("%s\n", report_out.c_str());
    return 0;
  }
  if (build->parsed()) {
    if (!up.empty()) sets.push_back("gravity.up=" + up);  // after the file and the --sets: the flag wins
    return runBuild(inputs, output, config_file, sets, verbose, quiet, stats_path);
  }
  if (inspect->parsed()) return runInspect(map_path, json);
  if (explain->parsed()) {
    std::string text;
    bool joined = false;
    const Status s = pc::explainCommand(map_path, explain_from, explain_to, json, &text, &joined);
    if (!s.ok()) return fail(s.message());
    std::printf("%s", text.c_str());
    return joined ? 0 : 2;  // like diff: 0 joined, 2 not joined, 1 an error
  }
  if (diff->parsed()) {
    std::string text;
    int lost = 0;
    const Status s = pc::diffCommand(diff_old, diff_new, json, &text, &lost);
    if (!s.ok()) return fail(s.message());
    std::printf("%s", text.c_str());
    return lost > 0 ? 2 : 0;
  }
  if (batch_command.batch->parsed()) return pc::runBatchCommand(batch_command);
  if (keygen->parsed()) return runKeygen(key_path, force);
  if (sign->parsed()) return runSign(map_path, key_path);
  if (validate->parsed()) {
    planemap::MapReadOptions options;
    if (!trusted_key.empty()) {
      planemap::PublicKey key;
      const Status k = planemap::readPublicKeyFile(trusted_key, &key);
      if (!k.ok()) return fail(k.message());
      options.trusted_key = key;
    }
    planemap::Map map;
    const Status s = planemap::readMap(map_path, &map, options);
    if (!s.ok()) return fail(s.message());
    std::printf("%s: valid planemap map (this build reads up to v%d.%d), %zu planes%s\n", map_path.c_str(),
                planemap::kFormatVersionMajor, planemap::kFormatVersionMinor, map.planes.size(),
                options.trusted_key ? (", signed by the trusted key " + planemap::keyId(*options.trusted_key)).c_str() : "");
    return 0;
  }
  return 1;
}

int main(int argc, char** argv) { return planemap::guardedMain(run, fail, argc, argv); }
