// planemapc diff: what changed between two maps of one building, for CI jobs that must fail
// when a rescan disconnects a floor. The CLI's side of common/map_diff.
#include "planemapc_diff.hpp"

#include <nlohmann/json.hpp>

#include "planemap/common/map_diff.hpp"
#include "planemap/common/map_io.hpp"

namespace planemap::compiler {
namespace {

nlohmann::json planeJson(const PlaneChange& c) {
  return {{"old_plane", c.old_plane}, {"new_plane", c.new_plane}, {"kind", toString(c.kind)},
          {"old_safe_m2", c.old_area_m2}, {"new_safe_m2", c.new_area_m2}, {"normal_change_deg", c.normal_change_deg},
          {"height_m", c.height_m}};
}

nlohmann::json connectionJson(const ConnectionChange& c) {
  nlohmann::json j = {{"old_connection", c.old_connection}, {"new_connection", c.new_connection}};
  if (c.old_connection >= 0) j["old"] = {{"planes", {c.old_a, c.old_b}}, {"status", toString(c.old_status)}};
  if (c.new_connection >= 0) j["new"] = {{"planes", {c.new_a, c.new_b}}, {"status", toString(c.new_status)}};
  return j;
}

}  // namespace

Status diffCommand(const std::string& old_path, const std::string& new_path, bool json, std::string* output, int* reach_lost) {
  Map old_map, new_map;
  Status s = readMap(old_path, &old_map);
  if (!s.ok()) return s;
  s = readMap(new_path, &new_map);
  if (!s.ok()) return s;
  const MapDiff d = diffMaps(old_map, new_map);
  if (reach_lost != nullptr) *reach_lost = d.reach_lost();
  if (!json) {
    *output = diffText(d);
    return Status::Ok();
  }
  nlohmann::json j;
  j["old"] = old_path;
  j["new"] = new_path;
  auto list = [](const auto& items, auto&& f) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& x : items) a.push_back(f(x));
    return a;
  };
  j["planes"] = {{"same", d.planes_same},
                 {"removed", list(d.planes_removed, planeJson)},
                 {"added", list(d.planes_added, planeJson)},
                 {"changed", list(d.planes_changed, planeJson)}};
  j["connections"] = {{"same", d.connections_same},
                      {"removed", list(d.connections_removed, connectionJson)},
                      {"added", list(d.connections_added, connectionJson)},
                      {"changed", list(d.connections_changed, connectionJson)}};
  j["storeys"] = list(d.storeys, [](const StoreyReach& r) {
    return nlohmann::json{{"old_planes", {r.old_a, r.old_b}}, {"new_planes", {r.new_a, r.new_b}},
                          {"heights_m", {r.height_a_m, r.height_b_m}}, {"old_joined", r.old_joined},
                          {"new_joined", r.new_joined}};
  });
  j["reach_lost"] = d.reach_lost();
  j["reach_gained"] = d.reach_gained();
  j["changed"] = d.any_change();
  *output = j.dump(2) + "\n";
  return Status::Ok();
}

}  // namespace planemap::compiler
