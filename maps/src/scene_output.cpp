// Writers for the generator's outputs: binary PCD, binary PLY and the ground-truth JSON.
// Every file is written to a temporary name beside the target and renamed into place.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "planemap/common/file_write.hpp"
#include "scene.hpp"

namespace planemap::scenes {
namespace {

Status writeAtomically(const std::string& path, const std::string& header, const void* data, std::size_t bytes) {
  std::string file = header;
  if (bytes) file.append(static_cast<const char*>(data), bytes);
  return writeFileAtomically(path, file);
}

nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

Status writePcdBinary(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  const std::string n = std::to_string(points.size());
  const std::string header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                             "TYPE F F F\nCOUNT 1 1 1\nWIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n +
                             "\nDATA binary\n";
  static_assert(sizeof(Eigen::Vector3f) == 12, "packed xyz");
  return writeAtomically(path, header, points.data(), points.size() * 12);
}

Status writePlyBinary(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment planemap-scenes\nelement vertex " +
                             std::to_string(points.size()) + "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  return writeAtomically(path, header, points.data(), points.size() * 12);
}

Status writeXyzText(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  std::string text;
  text.reserve(points.size() * 32);
  char line[96];
  for (const Eigen::Vector3f& p : points) {
    const int n = std::snprintf(line, sizeof line, "%.3f %.3f %.3f\n", p.x(), p.y(), p.z());
    text.append(line, static_cast<std::size_t>(n));
  }
  return writeAtomically(path, text, nullptr, 0);
}

Status writeTextFile(const std::string& path, const std::string& text) {
  return writeAtomically(path, text, nullptr, 0);
}

std::string groundTruthJson(const Scene& scene, const GroundTruth& truth, const SampleConfig& config,
                            std::size_t num_points) {
  nlohmann::json j;
  j["scene"] = scene.name;
  j["description"] = scene.description;
  j["seed"] = config.seed;
  j["density_per_m2"] = config.density_per_m2;
  j["noise_m"] = config.noise_m;
  j["points"] = num_points;
  j["planes"] = nlohmann::json::array();
  for (const TruthPlane& p : truth.planes) {
    nlohmann::json jp;
    jp["name"] = p.name;
    jp["kind"] = p.kind;
    jp["normal"] = vec(p.normal);
    jp["offset_m"] = p.offset_m;
    jp["polygon"] = nlohmann::json::array();
    for (const Vec3& v : p.polygon) jp["polygon"].push_back(vec(v));
    if (!p.holes.empty()) {
      jp["holes"] = nlohmann::json::array();
      for (const Vec3List& h : p.holes) {
        nlohmann::json ring = nlohmann::json::array();
        for (const Vec3& v : h) ring.push_back(vec(v));
        jp["holes"].push_back(ring);
      }
    }
    jp["ascent"] = p.ascent.isZero() ? nlohmann::json() : vec(p.ascent);
    jp["area_m2"] = p.area_m2;
    jp["inclination_deg"] = p.inclination_deg;
    jp["observed_fraction"] = p.observed_fraction;
    if (p.storey >= 0) jp["storey"] = p.storey;
    j["planes"].push_back(jp);
  }
  j["connections"] = nlohmann::json::array();
  for (const TruthConnection& c : truth.connections) {
    j["connections"].push_back({{"planes", {c.plane_a, c.plane_b}},
                                {"names", {truth.planes[static_cast<std::size_t>(c.plane_a)].name,
                                           truth.planes[static_cast<std::size_t>(c.plane_b)].name}},
                                {"endpoints", {vec(c.endpoint0), vec(c.endpoint1)}},
                                {"crossable", c.crossable}});
    if (!c.crossable) j["connections"].back()["why"] = c.why;
  }
  j["obstacles"] = nlohmann::json::array();
  for (const TruthObstacle& o : truth.obstacles) {
    j["obstacles"].push_back({{"name", o.name},
                              {"kind", o.kind},
                              {"center", vec(o.center)},
                              {"axes", {vec(o.axes.col(0)), vec(o.axes.col(1)), vec(o.axes.col(2))}},
                              {"half_extent_m", vec(o.half_extent_m)}});
  }
  j["queries"] = nlohmann::json::array();
  for (const TruthQuery& q : truth.queries) {
    nlohmann::json jq = {{"name", q.name},
                         {"start", {q.start[0], q.start[1], q.start[2], q.start[3]}},
                         {"goal", {q.goal[0], q.goal[1], q.goal[2], q.goal[3]}},
                         {"reachable", q.reachable},
                         {"planes", q.planes}};
    if (q.start_storey >= 0) jq["start_storey"] = q.start_storey;
    if (q.goal_storey >= 0) jq["goal_storey"] = q.goal_storey;
    j["queries"].push_back(jq);
  }
  if (!scene.storeys.empty()) {
    j["storeys"] = nlohmann::json::array();
    for (const StoreySpec& st : scene.storeys) j["storeys"].push_back({{"name", st.name}, {"z_m", st.z_m}});
  }
  // The cloud's frame against the scene's (gravity along the scene's -z): up in the cloud.
  j["up"] = vec(truth.cloud_from_scene.linear().col(2));
  nlohmann::json m = nlohmann::json::array();
  const Eigen::Matrix4d T = truth.cloud_from_scene.matrix();
  for (int r = 0; r < 4; ++r) m.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  j["cloud_from_scene"] = m;
  return j.dump(1) + "\n";
}

}  // namespace planemap::scenes
