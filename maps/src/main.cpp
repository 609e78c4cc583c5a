// planemap-scenes: writes a synthetic scene's point cloud (PCD and PLY) and ground truth (JSON).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "planemap/common/version_text.hpp"
#include "random_building.hpp"
#include "scene.hpp"
#include "planemap/common/guarded_main.hpp"

namespace ps = planemap::scenes;

namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

int fail(const std::string& message) {
  std::fprintf(stderr, "planemap-scenes: error: %s\n", message.c_str());
  return 2;
}

std::string pose(const Eigen::Vector4d& p) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g", p[0], p[1], p[2], p[3]);
  return buf;
}

int writeRandom(std::uint64_t seed, const std::string& out_dir, const std::string& format, double density, double noise,
                const CLI::App& app, bool quiet, bool list_queries) {
  ps::RandomBuilding b;
  planemap::Status st = ps::generateRandomBuilding(seed, ps::RandomBuildingConfig{}, &b);
  if (!st.ok()) return fail(st.message());
  if (app.count("--density")) {
    if (!(density > 0.0))
      return fail("--density must be > 0 points/m^2 (got " + num(density) + "); this building's own is " +
                  num(b.sample.density_per_m2) + ", e.g. --density " + num(b.sample.density_per_m2));
    b.sample.density_per_m2 = density;
  }
  if (app.count("--noise-m")) {
    if (!(noise >= 0.0))
      return fail("--noise-m must be >= 0 (got " + num(noise) + "); this building's own is " + num(b.sample.noise_m) +
                  ", e.g. --noise-m " + num(b.sample.noise_m));
    b.sample.noise_m = noise;
  }
  if (!format.empty()) b.format = format;
  ps::GroundTruth truth;
  st = ps::computeGroundTruth(b.scene, &truth);
  if (!st.ok()) return fail(st.message());
  if (list_queries) {
    ps::transformGroundTruth(b.sample.cloud_from_scene, &truth);
    for (const ps::TruthQuery& q : truth.queries)
      std::printf("%s %s %s %s\n", q.name.c_str(), pose(q.start).c_str(), pose(q.goal).c_str(),
                  q.reachable ? "reachable" : "unreachable");
    return 0;
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(out_dir, ec)) return fail("output folder '" + out_dir + "' does not exist; create it, or give an existing one with -o");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3f> points;
  ps::SampleStats stats;
  st = ps::sampleScene(b.scene, b.sample, &points, &truth, &stats);
  if (!st.ok()) return fail(st.message());
  ps::transformGroundTruth(b.sample.cloud_from_scene, &truth);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const std::string base = (std::filesystem::path(out_dir) / b.scene.name).string();
  const std::string cloud = base + "." + b.format, json = base + ".truth.json";
  st = b.format == "pcd" ? ps::writePcdBinary(cloud, points)
       : b.format == "ply" ? ps::writePlyBinary(cloud, points)
                           : ps::writeXyzText(cloud, points);
  if (st.ok()) st = ps::writeTextFile(json, ps::groundTruthJson(b.scene, truth, b.sample, points.size()));
  if (!st.ok()) {
    std::filesystem::remove(cloud, ec);
    return fail(st.message());
  }
  if (!quiet) {
    int reachable = 0;
    for (const ps::TruthQuery& q : truth.queries) reachable += q.reachable ? 1 : 0;
    std::printf("%s: %zu points in %.0f ms (%zu surface points, %zu occluded, %zu outliers); %zu planes, %zu connections, "
                "%zu queries (%d reachable)\n",
                b.scene.name.c_str(), points.size(), ms, stats.candidates, stats.occluded, stats.outliers,
                truth.planes.size(), truth.connections.size(), truth.queries.size(), reachable);
    for (const std::string& f : b.features) std::printf("  %s\n", f.c_str());
    std::printf("  %s\n  %s\n", cloud.c_str(), json.c_str());
  }
  return 0;
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app{"Write a synthetic building scene as a point cloud with ground truth.\n"
               "Outputs DIR/NAME.pcd (binary), DIR/NAME.ply (binary) and DIR/NAME.truth.json.\n"
               "'planemap-scenes random --seed N' draws a random building instead, scanned along a sensor path\n"
               "(occlusion, noise, outliers, a tilted cloud far from the origin) and written as DIR/random_N.pcd,\n"
               ".ply or .xyz (the format drawn too, unless --format says) with DIR/random_N.truth.json.",
               "planemap-scenes"};
  std::string scene_name, scene_file, out_dir = ".", format;
  std::uint64_t seed = 1;
  double density = -1.0, noise = -1.0;
  bool list = false, version = false, quiet = false, queries = false;
  app.add_option("scene", scene_name, "built-in scene name (see --list), or 'random' with --seed");
  app.add_option("--scene-file", scene_file, "a scene description YAML instead of a built-in scene");
  app.add_option("-o,--output-dir", out_dir, "folder for the outputs (must exist)")->capture_default_str();
  app.add_option("--seed", seed, "random seed; the same seed gives the same bytes")->capture_default_str();
  app.add_option("--density", density, "surface sampling density [points/m^2] (default: the scene's)");
  app.add_option("--noise-m", noise, "Gaussian noise sigma [m] (default: the scene's)");
  app.add_option("--format", format, "random buildings: the cloud's format (pcd, ply or xyz; default: drawn)")
      ->check(CLI::IsMember({"pcd", "ply", "xyz"}));
  app.add_flag("--list", list, "list the built-in scenes and exit");
  app.add_flag("--queries", queries, "print the scene's named queries (name start goal, as planemap-plan takes them) and exit");
  app.add_flag("-q,--quiet", quiet, "print nothing on success");
  app.add_flag("--version", version, "print the version and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(e.what() + std::string(" (see --help)"));
  }
  if (version) {
    std::printf("%s\n", planemap::versionText("planemap-scenes", false, false).c_str());
    return 0;
  }
  if (list) {
    for (const std::string& n : ps::builtinSceneNames()) {
      std::string text;
      ps::builtinSceneText(n, &text);
      ps::Scene s;
      const planemap::Status st = ps::parseScene(text, n, &s);
      std::printf("%-14s %s\n", n.c_str(), st.ok() ? s.description.c_str() : st.message().c_str());
    }
    return 0;
  }
  if (scene_name == "random") return writeRandom(seed, out_dir, format, density, noise, app, quiet, queries);
  std::string text, source;
  if (!scene_file.empty()) {
    std::ifstream in(scene_file);
    if (!in) return fail("cannot read scene file '" + scene_file + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    source = scene_file;
  } else if (scene_name.empty()) {
    return fail("no scene given: name a built-in scene (--list) or pass --scene-file");
  } else if (!ps::builtinSceneText(scene_name, &text)) {
    std::string names;
    for (const std::string& n : ps::builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
    return fail("unknown scene '" + scene_name + "' (built-in: " + names + ")");
  } else {
    source = scene_name;
  }
  ps::Scene scene;
  planemap::Status st = ps::parseScene(text, source, &scene);
  if (!st.ok()) return fail(st.message());
  if (queries) {
    for (const ps::QuerySpec& q : scene.queries)
      std::printf("%s %s %s\n", q.name.c_str(), pose(q.start).c_str(), pose(q.goal).c_str());
    return 0;
  }

  ps::SampleConfig cfg;
  cfg.seed = seed;
  cfg.density_per_m2 = density < 0.0 && !app.count("--density") ? scene.density_per_m2 : density;
  cfg.noise_m = !app.count("--noise-m") ? scene.noise_m : noise;
  if (!(cfg.density_per_m2 > 0.0))
    return fail("--density must be > 0 points/m^2 (got " + num(cfg.density_per_m2) + "); the scene's own is " +
                num(scene.density_per_m2) + ", e.g. --density " + num(scene.density_per_m2));
  if (!(cfg.noise_m >= 0.0))
    return fail("--noise-m must be >= 0 (got " + num(cfg.noise_m) + "); the scene's own is " + num(scene.noise_m) +
                ", e.g. --noise-m " + num(scene.noise_m));
  std::error_code ec;
  if (!std::filesystem::is_directory(out_dir, ec)) return fail("output folder '" + out_dir + "' does not exist; create it, or give an existing one with -o");

  ps::GroundTruth truth;
  st = ps::computeGroundTruth(scene, &truth);
  if (!st.ok()) return fail(st.message());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3f> points;
  st = ps::sampleScene(scene, cfg, &points);
  if (!st.ok()) return fail(st.message());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const std::string base = (std::filesystem::path(out_dir) / scene.name).string();
  const std::string pcd = base + ".pcd", ply = base + ".ply", json = base + ".truth.json";
  st = ps::writePcdBinary(pcd, points);
  if (st.ok()) st = ps::writePlyBinary(ply, points);
  if (st.ok()) st = ps::writeTextFile(json, ps::groundTruthJson(scene, truth, cfg, points.size()));
  if (!st.ok()) {
    std::filesystem::remove(pcd, ec);
    std::filesystem::remove(ply, ec);
    return fail(st.message());
  }
  if (!quiet) {
    std::printf("scene %s: %zu points (%.0f points/m^2, noise %.3f m, seed %llu) in %.0f ms; %zu planes, %zu connections, "
                "%zu queries\n  %s\n  %s\n  %s\n",
                scene.name.c_str(), points.size(), cfg.density_per_m2, cfg.noise_m,
                static_cast<unsigned long long>(cfg.seed), ms, truth.planes.size(), truth.connections.size(),
                scene.queries.size(), pcd.c_str(), ply.c_str(), json.c_str());
  }
  return 0;
}

int main(int argc, char** argv) { return planemap::guardedMain(run, fail, argc, argv); }
