// YAML adapter for scene descriptions: the only file of the generator that knows yaml-cpp.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "scene.hpp"

namespace planemap::scenes {
namespace {

struct ParseError {
  std::string message;
};

[[noreturn]] void fail(const std::string& where, const std::string& why) { throw ParseError{where + ": " + why}; }

double num(const YAML::Node& n, const std::string& where) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) fail(where, "must be a finite number");
    return v;
  } catch (const YAML::Exception&) {
    fail(where, "must be a number");
  }
}

double get(const YAML::Node& node, const std::string& key, const std::string& where, double fallback, bool required,
           bool positive) {
  const YAML::Node n = node[key];
  if (!n) {
    if (required) fail(where, "missing '" + key + "'");
    return fallback;
  }
  const double v = num(n, where + "." + key);
  if (positive && !(v > 0.0)) fail(where + "." + key, "must be > 0");
  return v;
}

std::vector<double> vec(const YAML::Node& n, std::size_t size, const std::string& where) {
  if (!n || !n.IsSequence() || n.size() != size) fail(where, "must be a list of " + std::to_string(size) + " numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < size; ++i) out.push_back(num(n[i], where + "[" + std::to_string(i) + "]"));
  return out;
}

std::string name(const YAML::Node& n, const std::string& where) {
  if (!n["name"]) fail(where, "missing 'name'");
  return n["name"].as<std::string>();
}

void checkKeys(const YAML::Node& n, const std::set<std::string>& allowed, const std::string& where) {
  if (!n.IsMap()) fail(where, "must be a mapping");
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) fail(where, "unknown key '" + key + "'");
  }
}

YAML::Node list(const YAML::Node& root, const std::string& key) {
  const YAML::Node n = root[key];
  if (n && !n.IsSequence()) fail(key, "must be a list");
  return n;
}

Eigen::Vector4d pose(const YAML::Node& n, const std::string& where) {
  const auto v = vec(n, 4, where + " (x, y, z, yaw_deg)");
  return Eigen::Vector4d(v[0], v[1], v[2], v[3] * M_PI / 180.0);
}

}  // namespace

Status parseScene(const std::string& yaml_text, const std::string& source, Scene* scene) {
  Scene s;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    checkKeys(root, {"name", "description", "density_per_m2", "noise_m", "slabs", "ramps", "stairs", "walls", "boxes",
                     "queries"},
              "scene");
    s.name = name(root, "scene");
    if (root["description"]) s.description = root["description"].as<std::string>();
    s.density_per_m2 = get(root, "density_per_m2", "scene", s.density_per_m2, false, true);
    s.noise_m = get(root, "noise_m", "scene", s.noise_m, false, false);
    if (s.noise_m < 0.0) fail("scene.noise_m", "must be >= 0");
    std::set<std::string> names;
    auto unique = [&](const std::string& n, const std::string& where) {
      if (!names.insert(n).second) fail(where, "duplicate name '" + n + "'");
    };
    if (const YAML::Node l = list(root, "slabs")) {
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string where = "slabs[" + std::to_string(i) + "]";
        checkKeys(l[i], {"name", "polygon", "z_m", "thickness_m"}, where);
        SlabSpec slab;
        slab.name = name(l[i], where);
        unique(slab.name, where);
        const YAML::Node poly = l[i]["polygon"];
        if (!poly || !poly.IsSequence() || poly.size() < 3) fail(where + ".polygon", "needs at least 3 [x, y] points");
        for (std::size_t k = 0; k < poly.size(); ++k) {
          const auto v = vec(poly[k], 2, where + ".polygon[" + std::to_string(k) + "]");
          slab.polygon.emplace_back(v[0], v[1]);
        }
        slab.z_m = get(l[i], "z_m", where, 0.0, true, false);
        slab.thickness_m = get(l[i], "thickness_m", where, slab.thickness_m, false, true);
        s.slabs.push_back(slab);
      }
    }
    if (const YAML::Node l = list(root, "ramps")) {
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string where = "ramps[" + std::to_string(i) + "]";
        checkKeys(l[i], {"name", "start", "yaw_deg", "run_m", "rise_m", "width_m"}, where);
        RampSpec r;
        r.name = name(l[i], where);
        unique(r.name, where);
        const auto st = vec(l[i]["start"], 3, where + ".start");
        r.start = Vec3(st[0], st[1], st[2]);
        r.yaw_deg = get(l[i], "yaw_deg", where, 0.0, true, false);
        r.run_m = get(l[i], "run_m", where, 0.0, true, true);
        r.rise_m = get(l[i], "rise_m", where, 0.0, true, false);
        r.width_m = get(l[i], "width_m", where, r.width_m, false, true);
        s.ramps.push_back(r);
      }
    }
    if (const YAML::Node l = list(root, "stairs")) {
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string where = "stairs[" + std::to_string(i) + "]";
        checkKeys(l[i], {"name", "start", "yaw_deg", "steps", "rise_m", "run_m", "width_m", "handrails"}, where);
        StairSpec st;
        st.name = name(l[i], where);
        unique(st.name, where);
        const auto p = vec(l[i]["start"], 3, where + ".start");
        st.start = Vec3(p[0], p[1], p[2]);
        st.yaw_deg = get(l[i], "yaw_deg", where, 0.0, true, false);
        const double steps = get(l[i], "steps", where, 0.0, true, true);
        if (steps != std::floor(steps) || steps < 2) fail(where + ".steps", "must be a whole number >= 2");
        st.steps = static_cast<int>(steps);
        st.rise_m = get(l[i], "rise_m", where, st.rise_m, false, true);
        st.run_m = get(l[i], "run_m", where, st.run_m, false, true);
        st.width_m = get(l[i], "width_m", where, st.width_m, false, true);
        if (l[i]["handrails"]) st.handrails = l[i]["handrails"].as<bool>();
        s.stairs.push_back(st);
      }
    }
    if (const YAML::Node l = list(root, "walls")) {
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string where = "walls[" + std::to_string(i) + "]";
        checkKeys(l[i], {"name", "from", "to", "z_m", "height_m", "thickness_m"}, where);
        WallSpec w;
        w.name = l[i]["name"] ? l[i]["name"].as<std::string>() : "wall" + std::to_string(i);
        const auto a = vec(l[i]["from"], 2, where + ".from");
        const auto b = vec(l[i]["to"], 2, where + ".to");
        w.from = Vec2(a[0], a[1]);
        w.to = Vec2(b[0], b[1]);
        if ((w.to - w.from).norm() < 1e-6) fail(where, "'from' and 'to' are the same point");
        w.z_m = get(l[i], "z_m", where, 0.0, false, false);
        w.height_m = get(l[i], "height_m", where, w.height_m, false, true);
        w.thickness_m = get(l[i], "thickness_m", where, w.thickness_m, false, true);
        s.walls.push_back(w);
      }
    }
    if (const YAML::Node l = list(root, "boxes")) {
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string where = "boxes[" + std::to_string(i) + "]";
        checkKeys(l[i], {"name", "min", "max"}, where);
        BoxSpec b;
        b.name = l[i]["name"] ? l[i]["name"].as<std::string>() : "box" + std::to_string(i);
        const auto lo = vec(l[i]["min"], 3, where + ".min");
        const auto hi = vec(l[i]["max"], 3, where + ".max");
        b.min = Vec3(lo[0], lo[1], lo[2]);
        b.max = Vec3(hi[0], hi[1], hi[2]);
        if (!((b.max - b.min).array() > 0.0).all()) fail(where, "max must exceed min on every axis");
        s.boxes.push_back(b);
      }
    }
    if (const YAML::Node l = list(root, "queries")) {
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string where = "queries[" + std::to_string(i) + "]";
        checkKeys(l[i], {"name", "start", "goal"}, where);
        QuerySpec q;
        q.name = name(l[i], where);
        q.start = pose(l[i]["start"], where + ".start");
        q.goal = pose(l[i]["goal"], where + ".goal");
        s.queries.push_back(q);
      }
    }
    if (s.slabs.empty()) fail("scene", "needs at least one slab");
  } catch (const ParseError& e) {
    return Status(StatusCode::kInvalidArgument, source + ": " + e.message);
  } catch (const YAML::Exception& e) {
    return Status(StatusCode::kBadFormat, source + ": YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  *scene = std::move(s);
  return Status::Ok();
}

}  // namespace planemap::scenes
