#include "planemap/compiler/trajectory_file.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

namespace planemap::compiler {
namespace {

Status bad(const std::string& path, const std::string& what) {
  return Status(StatusCode::kBadFormat, "trajectory '" + path + "': " + what);
}

Status check(const std::string& path, const Map& map, const TrajectoryFile& t) {
  if (t.samples.size() < 2) return bad(path, "fewer than two samples");
  for (std::size_t i = 0; i < t.samples.size(); ++i) {
    const TrajectorySample& s = t.samples[i];
    const std::string where = "sample " + std::to_string(i);
    if (!std::isfinite(s.t) || !s.position.allFinite() || !std::isfinite(s.yaw) || !std::isfinite(s.v) ||
        !std::isfinite(s.omega) || !std::isfinite(s.v_limit) || !std::isfinite(s.omega_limit))
      return Status(StatusCode::kNonFinite, "trajectory '" + path + "': " + where + " has a non-finite value");
    if (s.plane < 0 || static_cast<std::size_t>(s.plane) >= map.planes.size())
      return Status(StatusCode::kOutOfRange, "trajectory '" + path + "': " + where + " is on plane " + std::to_string(s.plane) +
                                                 ", the map has " + std::to_string(map.planes.size()));
    if (i > 0 && s.t < t.samples[i - 1].t) return bad(path, where + ": time goes backwards");
  }
  for (const Vec3& p : t.search_path)
    if (!p.allFinite()) return Status(StatusCode::kNonFinite, "trajectory '" + path + "': search_path has a non-finite point");
  return Status::Ok();
}

Status readCsv(const std::string& path, std::istream& in, TrajectoryFile* out) {
  std::string line;
  if (!std::getline(in, line)) return bad(path, "empty file");
  std::map<std::string, int> col;
  {
    std::stringstream ss(line);
    std::string name;
    for (int i = 0; std::getline(ss, name, ','); ++i) {
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
      col[name] = i;
    }
  }
  for (const char* need : {"t", "plane", "x", "y", "z", "yaw", "v", "omega"})
    if (!col.count(need)) return bad(path, std::string("the header has no column '") + need + "'");
  std::vector<double> values;
  for (int lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty() || line == "\r") continue;
    values.clear();
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || (*end != '\0' && *end != '\r'))
        return bad(path, "line " + std::to_string(lineno) + ": '" + item + "' is not a number");
      values.push_back(v);
    }
    auto get = [&](const char* name, double fallback) {
      const auto it = col.find(name);
      if (it == col.end()) return fallback;
      return static_cast<std::size_t>(it->second) < values.size() ? values[static_cast<std::size_t>(it->second)] : NAN;
    };
    TrajectorySample s;
    s.t = get("t", NAN);
    const double plane = get("plane", NAN);
    if (!std::isfinite(plane) || plane != std::floor(plane)) return bad(path, "line " + std::to_string(lineno) + ": bad plane index");
    s.plane = static_cast<int>(plane);
    s.position = Vec3(get("x", NAN), get("y", NAN), get("z", NAN));
    s.yaw = get("yaw", NAN);
    s.v = get("v", NAN);
    s.omega = get("omega", NAN);
    s.v_limit = get("v_limit", -1.0);
    s.omega_limit = get("omega_limit", -1.0);
    out->samples.push_back(s);
  }
  return Status::Ok();
}

Status readJson(const std::string& path, std::istream& in, TrajectoryFile* out) {
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (!j.is_object() || !j.contains("samples") || !j["samples"].is_array()) return bad(path, "no 'samples' array");
    std::size_t i = 0;
    for (const auto& e : j["samples"]) {
      TrajectorySample s;
      for (const char* need : {"t", "plane", "x", "y", "z", "yaw", "v", "omega"})
        if (!e.contains(need) || !e[need].is_number()) return bad(path, "sample " + std::to_string(i) + " has no number '" + need + "'");
      s.t = e["t"].get<double>();
      s.plane = e["plane"].get<int>();
      s.position = Vec3(e["x"].get<double>(), e["y"].get<double>(), e["z"].get<double>());
      s.yaw = e["yaw"].get<double>();
      s.v = e["v"].get<double>();
      s.omega = e["omega"].get<double>();
      s.v_limit = e.value("v_limit", -1.0);
      s.omega_limit = e.value("omega_limit", -1.0);
      out->samples.push_back(s);
      ++i;
    }
    if (j.contains("plan") && j["plan"].is_object())
      for (const auto& [k, v] : j["plan"].items()) out->plan_info.emplace_back(k, v.is_string() ? v.get<std::string>() : v.dump());
    if (j.contains("search_path") && j["search_path"].is_array())
      for (const auto& p : j["search_path"]) {
        if (!p.is_array() || p.size() != 3) return bad(path, "search_path points must be [x, y, z]");
        out->search_path.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      }
  } catch (const nlohmann::json::exception& e) {
    return bad(path, std::string("not valid JSON (") + e.what() + ")");
  }
  return Status::Ok();
}

}  // namespace

Status readTrajectoryFile(const std::string& path, const Map& map, TrajectoryFile* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, "trajectory '" + path + "': no such file");
  TrajectoryFile t;
  const bool json = path.size() >= 5 && path.substr(path.size() - 5) == ".json";
  const Status s = json ? readJson(path, in, &t) : readCsv(path, in, &t);
  if (!s.ok()) return s;
  const Status c = check(path, map, t);
  if (!c.ok()) return c;
  *out = std::move(t);
  return Status::Ok();
}

}  // namespace planemap::compiler
