// planemapc explain: why two places of a map are not joined. The CLI's side of
// common/map_explain: reads the map, finds the planes under the two points, and prints (or
// writes as JSON) the nearest pair of planes that touch but are not joined, with the reason.
#include "planemapc_explain.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planemap/common/geometry.hpp"
#include "planemap/common/map_explain.hpp"
#include "planemap/common/map_io.hpp"
#include "planemap/compiler/config_yaml.hpp"

namespace planemap::compiler {
namespace {

nlohmann::json vec3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Status explainCommand(const std::string& map_path, const std::string& from, const std::string& to, bool json,
                      std::string* output, bool* joined) {
  Vec3 a, b;
  if (!parseVec3(from, &a)) return Status(StatusCode::kInvalidArgument, "--from '" + from + "' is not x,y,z");
  if (!parseVec3(to, &b)) return Status(StatusCode::kInvalidArgument, "--to '" + to + "' is not x,y,z");
  Map map;
  Status s = readMap(map_path, &map);
  if (!s.ok()) return s;
  // The robot the map was compiled for (its stored config); the defaults if it has none.
  CompilerConfig config;
  if (!map.meta.config_yaml.empty()) applyConfigYaml(map.meta.config_yaml, map_path, &config);
  ExplainConfig ec;
  ec.safety_distance_m = config.robot.safety_distance_m;
  // The planner's tolerances: a point may float 0.5 m above its plane or sink 0.2 m below it.
  PlaneLocation la, lb;
  if (!locatePlane(map, a, 0.5, 0.2, &la)) return Status(StatusCode::kOutOfRange, "--from " + from + " is on no plane of the map");
  if (!locatePlane(map, b, 0.5, 0.2, &lb)) return Status(StatusCode::kOutOfRange, "--to " + to + " is on no plane of the map");
  const RouteExplanation e = explainRoute(map, la.plane, lb.plane, ec);
  if (joined != nullptr) *joined = e.joined;
  if (json) {
    nlohmann::json j;
    j["from_plane"] = la.plane;
    j["to_plane"] = lb.plane;
    j["joined"] = e.joined;
    j["summary"] = e.summary;
    j["start_side"] = e.start_side;
    j["goal_side"] = e.goal_side;
    j["pairs"] = nlohmann::json::array();
    for (const Disconnection& d : e.pairs) {
      j["pairs"].push_back({{"planes", {d.plane_a, d.plane_b}},
                            {"connection", d.connection},
                            {"reason", d.reason},
                            {"where", vec3(d.where)},
                            {"gap_m", d.gap_m}});
    }
    *output = j.dump(1) + "\n";
    return Status::Ok();
  }
  std::ostringstream out;
  out << e.summary << "\n";
  if (!e.joined) {
    for (std::size_t i = 1; i < e.pairs.size() && i < 6; ++i) {
      out << "  also: planes " << e.pairs[i].plane_a << " and " << e.pairs[i].plane_b << ": " << e.pairs[i].reason << "\n";
    }
  }
  *output = out.str();
  return Status::Ok();
}

}  // namespace planemap::compiler
