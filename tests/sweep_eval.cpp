#include "sweep_eval.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "planemap/common/geometry.hpp"
#include "planemap/common/map_explain.hpp"
#include "planemap/common/map_io.hpp"
#include "planemap/compiler/pipeline.hpp"
#include "planemap/runtime/graph_search.hpp"
#include "planemap/runtime/locate.hpp"
#include "planemap/runtime/planner.hpp"
#include "scene_geometry.hpp"

namespace planemap::testing {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

constexpr double kDeg = M_PI / 180.0;
constexpr double kMinObserved = 0.5;   // a plane the scan saw less of cannot be asked for
constexpr double kMinAreaM2 = 1.0;     // the compiler keeps planes from 1 m^2
constexpr double kMinPoints = 50.0;    // nor one the scan put fewer points on than a plane fit needs
constexpr double kNormalDeg = 3.0, kOffsetM = 0.05, kLineM = 0.15;

std::string fmt(double v, int precision = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

/// What a truth plane is, for grouping failures: stair, ramp, landing, yard, platform, floor.
std::string role(const scenes::TruthPlane& p) {
  if (p.kind != "floor") return p.kind;
  if (p.name.find("landing") != std::string::npos) return "landing";
  if (p.name == "yard" || p.name == "platform" || p.name == "roof") return p.name;
  return "floor";
}

bool onCell(const Plane& p, const Vec3& world, double tolerance_m) {
  const Vec3 q = p.world_from_plane.inverse() * world;
  if (std::abs(q.z()) > tolerance_m) return false;
  int r, c;
  if (!p.grid.cellOf(q.head<2>(), &r, &c)) return false;
  const CellState s = p.grid.state(r, c);
  return s == CellState::kSafe || s == CellState::kInterline;
}

double safeArea(const Plane& p) {
  std::size_t n = 0;
  for (std::uint8_t s : p.grid.states) n += s == static_cast<std::uint8_t>(CellState::kSafe) ? 1 : 0;
  return static_cast<double>(n) * p.grid.resolution_m * p.grid.resolution_m;
}

double lineDistance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 u = (b - a).normalized();
  return ((x - a) - (x - a).dot(u) * u).norm();
}

/// Where a map plane that matches no truth plane lies: on a slab's underside, on a box's top.
std::string falsePlaneKind(const scenes::Scene& scene, const scenes::GroundTruth& truth, const Plane& p) {
  const Isometry3 scene_from_cloud = truth.cloud_from_scene.inverse();
  const Vec3 c = scene_from_cloud * p.world_from_plane.translation();
  for (const scenes::SlabSpec& s : scene.slabs) {
    if (std::abs(c.z() - (s.z_m - s.thickness_m)) < 0.15 && pointInPolygon(s.polygon, c.head<2>())) return "ceiling or slab underside";
  }
  for (const scenes::BoxSpec& b : scene.boxes) {
    if (std::abs(c.z() - b.max.z()) < 0.15 && c.x() > b.min.x() - 0.3 && c.x() < b.max.x() + 0.3 && c.y() > b.min.y() - 0.3 &&
        c.y() < b.max.y() + 0.3)
      return "furniture top";
  }
  return "other";
}

runtime::Query queryOf(const scenes::TruthQuery& q) {
  runtime::Query out;
  out.start.position = q.start.head<3>();
  out.start.yaw_rad = q.start[3];
  out.goal.position = q.goal.head<3>();
  out.goal.yaw_rad = q.goal[3];
  return out;
}

}  // namespace

BuildingResult evaluateBuilding(std::uint64_t seed, const SweepOptions& options) {
  BuildingResult r;
  r.seed = seed;
  auto fail = [&](const std::string& cause, const std::string& detail) { r.failures.push_back({cause, detail}); };
  // Draw and scan.
  auto t0 = Clock::now();
  scenes::RandomBuildingConfig rc;
  rc.max_points = options.max_points;
  scenes::RandomBuilding b;
  Status s = scenes::generateRandomBuilding(seed, rc, &b);
  if (!s.ok()) {
    fail("generator", s.message());
    return r;
  }
  r.features = b.features;
  scenes::GroundTruth truth;
  s = scenes::computeGroundTruth(b.scene, &truth);
  std::vector<Eigen::Vector3f> points;
  if (s.ok()) s = scenes::sampleScene(b.scene, b.sample, &points, &truth);
  if (!s.ok()) {
    fail("generator", s.message());
    return r;
  }
  scenes::transformGroundTruth(b.sample.cloud_from_scene, &truth);
  r.points = points.size();
  const std::string dir = options.keep_dir.empty() ? std::filesystem::temp_directory_path().string() : options.keep_dir;
  const std::string base = dir + "/" + b.scene.name + (options.keep_dir.empty() ? "-" + std::to_string(::getpid()) : "");
  const std::string cloud_path = base + "." + b.format;
  s = b.format == "pcd" ? scenes::writePcdBinary(cloud_path, points)
      : b.format == "ply" ? scenes::writePlyBinary(cloud_path, points)
                          : scenes::writeXyzText(cloud_path, points);
  if (s.ok() && !options.keep_dir.empty()) {
    s = scenes::writeTextFile(base + ".truth.json", scenes::groundTruthJson(b.scene, truth, b.sample, points.size()));
  }
  r.generate_ms = msSince(t0);
  if (!s.ok()) {
    fail("generator", s.message());
    return r;
  }
  // Compile from the file, as planemapc does.
  t0 = Clock::now();
  compiler::CompileReport report;
  s = compiler::compileFiles({cloud_path}, compiler::CompilerConfig{}, &r.map, &report);
  r.compile_ms = msSince(t0);
  if (options.keep_dir.empty()) std::filesystem::remove(cloud_path);
  // Which truth planes count: seen by the scan, big enough.
  std::vector<bool> counted(truth.planes.size(), false);
  for (std::size_t t = 0; t < truth.planes.size(); ++t) {
    const scenes::TruthPlane& tp = truth.planes[t];
    counted[t] = tp.observed_fraction >= kMinObserved && tp.area_m2 >= kMinAreaM2 &&
                 tp.area_m2 * tp.observed_fraction * b.sample.density_per_m2 >= kMinPoints;
    r.truth_planes += counted[t] ? 1 : 0;
    if (counted[t]) ++r.truth_by_role[role(tp)];
  }
  // A query is asked of the map if its goal is reachable through planes the scan saw (a flight
  // with a dozen points on it cannot be found by anything).
  std::vector<bool> asked(truth.queries.size(), false);
  for (std::size_t qi = 0; qi < truth.queries.size(); ++qi) {
    const scenes::TruthQuery& q = truth.queries[qi];
    if (!q.reachable) continue;
    const int a = scenes::truthPlaneAt(truth, q.start.head<3>()), g = scenes::truthPlaneAt(truth, q.goal.head<3>());
    std::vector<bool> seen(truth.planes.size(), false);
    std::vector<int> stack;
    if (a >= 0 && counted[static_cast<std::size_t>(a)]) stack.push_back(a), seen[static_cast<std::size_t>(a)] = true;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      for (const scenes::TruthConnection& c : truth.connections) {
        const int o = c.plane_a == p ? c.plane_b : c.plane_b == p ? c.plane_a : -1;
        if (!c.crossable || o < 0 || seen[static_cast<std::size_t>(o)] || !counted[static_cast<std::size_t>(o)]) continue;
        seen[static_cast<std::size_t>(o)] = true;
        stack.push_back(o);
      }
    }
    asked[qi] = g >= 0 && seen[static_cast<std::size_t>(g)];
    if (!asked[qi]) ++r.reachable_unseen;
  }
  for (const scenes::TruthConnection& c : truth.connections) {
    if (c.crossable && counted[static_cast<std::size_t>(c.plane_a)] && counted[static_cast<std::size_t>(c.plane_b)]) {
      ++r.truth_connections;
    }
  }
  for (std::size_t qi = 0; qi < truth.queries.size(); ++qi) {
    if (asked[qi]) ++r.reachable;
    if (!truth.queries[qi].reachable) ++r.unreachable;
  }
  if (!s.ok()) {
    fail("compile failed", s.message());
    return r;
  }
  r.compiled = true;
  if (!options.keep_dir.empty()) writeMap(r.map, base + ".pmap");
  const Map& map = r.map;

  // Truth planes -> map planes: the map plane most of the truth plane's lattice lies on.
  std::vector<int> match(truth.planes.size(), -1);
  std::vector<int> owner(map.planes.size(), -1);  // map plane -> the truth plane it best matches
  std::vector<int> owner_count(map.planes.size(), 0);
  for (std::size_t t = 0; t < truth.planes.size(); ++t) {
    const scenes::TruthPlane& tp = truth.planes[t];
    const Vec3List samples = scenes::truthPlaneSamples(tp, 0.25);
    int best = -1, best_n = 0;
    for (std::size_t m = 0; m < map.planes.size(); ++m) {
      int n = 0;
      for (const Vec3& x : samples) n += onCell(map.planes[m], x, 0.15) ? 1 : 0;
      if (n > best_n) best_n = n, best = static_cast<int>(m);
    }
    if (best >= 0 && best_n >= std::max(1, static_cast<int>(samples.size()) / 5)) {
      match[t] = best;
      if (best_n > owner_count[static_cast<std::size_t>(best)]) {
        owner_count[static_cast<std::size_t>(best)] = best_n;
        owner[static_cast<std::size_t>(best)] = static_cast<int>(t);
      }
    }
    if (!counted[t]) continue;
    if (match[t] < 0) {
      fail("plane missed: " + role(tp), tp.name + " (" + fmt(tp.area_m2, 1) + " m^2, " + fmt(tp.inclination_deg, 1) + " deg)");
      continue;
    }
    const Plane& p = map.planes[static_cast<std::size_t>(match[t])];
    const double ang = std::acos(std::min(1.0, std::abs(p.normal().dot(tp.normal)))) / kDeg;
    const double off = std::abs(tp.normal.dot(p.world_from_plane.translation()) - tp.offset_m);
    if (std::string(toString(p.kind)) != tp.kind) {
      fail("plane kind: " + tp.kind + " found as " + toString(p.kind), tp.name);
    } else if (ang > kNormalDeg || off > kOffsetM) {
      fail("plane misfit: " + role(tp), tp.name + ": normal " + fmt(ang, 1) + " deg, offset " + fmt(off, 3) + " m");
    } else {
      ++r.planes_found;
      ++r.found_by_role[role(tp)];
    }
  }
  // Map planes: true if most of their Safe cells lie on a truth plane.
  for (std::size_t m = 0; m < map.planes.size(); ++m) {
    const Plane& p = map.planes[m];
    if (safeArea(p) < kMinAreaM2) continue;
    ++r.map_planes;
    int on = 0, n = 0;
    for (std::size_t i = 0; i < p.grid.states.size(); i += 3) {
      if (p.grid.states[i] != static_cast<std::uint8_t>(CellState::kSafe)) continue;
      const int row = static_cast<int>(i) / p.grid.cols, col = static_cast<int>(i) % p.grid.cols;
      const Vec2 xy = p.grid.cellCenter(row, col);
      const Vec3 x = p.world_from_plane * Vec3(xy.x(), xy.y(), 0.0);
      ++n;
      for (const scenes::TruthPlane& tp : truth.planes) {
        if (std::abs(tp.normal.dot(x) - tp.offset_m) < 0.1 && scenes::truthPlaneAt(truth, x - tp.normal * (tp.normal.dot(x) - tp.offset_m)) >= 0) {
          ++on;
          break;
        }
      }
    }
    if (n > 0 && 2 * on >= n) {
      ++r.map_planes_true;
    } else {
      fail("extra plane: " + falsePlaneKind(b.scene, truth, p),
           "map plane " + std::to_string(m) + " (" + toString(p.kind) + ", " + fmt(safeArea(p), 1) + " m^2 Safe, at " +
               fmt(p.world_from_plane.translation().z() - truth.cloud_from_scene.translation().z(), 2) + " m)");
    }
  }
  // Connections.
  std::set<std::pair<int, int>> joined_pairs, truth_pairs;
  for (const GraphVertex& v : map.vertices) {
    const Connection& c = map.connections[static_cast<std::size_t>(v.connection)];
    joined_pairs.insert({std::min(c.plane_a, c.plane_b), std::max(c.plane_a, c.plane_b)});
  }
  for (const scenes::TruthConnection& tc : truth.connections) {
    const int a = match[static_cast<std::size_t>(tc.plane_a)], b2 = match[static_cast<std::size_t>(tc.plane_b)];
    if (a >= 0 && b2 >= 0) truth_pairs.insert({std::min(a, b2), std::max(a, b2)});
    if (!tc.crossable || !counted[static_cast<std::size_t>(tc.plane_a)] || !counted[static_cast<std::size_t>(tc.plane_b)]) continue;
    const scenes::TruthPlane& pa = truth.planes[static_cast<std::size_t>(tc.plane_a)];
    const scenes::TruthPlane& pb = truth.planes[static_cast<std::size_t>(tc.plane_b)];
    const std::string what = role(pa) + "-" + role(pb);
    const std::string name = pa.name + " - " + pb.name;
    if (a < 0 || b2 < 0) {
      fail("connection missing: " + what + " (a plane missed)", name);
      continue;
    }
    if (a == b2) {  // both found as one plane: nothing to cross
      ++r.connections_found;
      ++r.connections_joined;
      continue;
    }
    int found = -1;
    double best = 1e300;
    for (std::size_t ci = 0; ci < map.connections.size(); ++ci) {
      const Connection& c = map.connections[ci];
      if (std::minmax(c.plane_a, c.plane_b) != std::minmax(a, b2)) continue;
      const double d = std::max(lineDistance(c.endpoint0, tc.endpoint0, tc.endpoint1), lineDistance(c.endpoint1, tc.endpoint0, tc.endpoint1));
      if (d < best) best = d, found = static_cast<int>(ci);
    }
    if (found < 0 || best > kLineM) {
      fail("connection missing: " + what, name + (found < 0 ? ": no line" : ": line " + fmt(best, 2) + " m off"));
      continue;
    }
    ++r.connections_found;
    bool has_vertex = false;
    for (const GraphVertex& v : map.vertices) has_vertex = has_vertex || v.connection == found;
    if (has_vertex) {
      ++r.connections_joined;
    } else {
      fail("connection not joined: " + what, name + " (line found, no graph vertex)");
    }
  }
  for (const auto& pr : joined_pairs) {
    if (truth_pairs.count(pr)) continue;
    const int ta = owner[static_cast<std::size_t>(pr.first)], tb = owner[static_cast<std::size_t>(pr.second)];
    ++r.false_joins;
    fail("false join", "map planes " + std::to_string(pr.first) + " (" + (ta >= 0 ? truth.planes[static_cast<std::size_t>(ta)].name : "no truth plane") +
                           ") and " + std::to_string(pr.second) + " (" + (tb >= 0 ? truth.planes[static_cast<std::size_t>(tb)].name : "no truth plane") + ")");
  }
  for (const scenes::TruthConnection& tc : truth.connections) {  // steep flights joined anyway
    if (tc.crossable) continue;
    const int a = match[static_cast<std::size_t>(tc.plane_a)], b2 = match[static_cast<std::size_t>(tc.plane_b)];
    if (a >= 0 && b2 >= 0 && joined_pairs.count({std::min(a, b2), std::max(a, b2)})) {
      ++r.false_joins;
      fail("false join: not crossable", truth.planes[static_cast<std::size_t>(tc.plane_a)].name + " - " +
                                            truth.planes[static_cast<std::size_t>(tc.plane_b)].name + " (" + tc.why + ")");
    }
  }

  // Queries: a path through the graph, then a plan that keeps every limit at 50 Hz.
  runtime::PlannerConfig pc;
  runtime::SearchConfig sc;
  sc.clearance_m = pc.robot.safety_distance_m;
  sc.endpoint_clearance_m = pc.robot.endpoint_clearance_fraction * pc.robot.safety_distance_m;
  const runtime::Planner planner(map, pc);
  for (std::size_t qi = 0; qi < truth.queries.size(); ++qi) {
    const scenes::TruthQuery& q = truth.queries[qi];
    if (q.reachable && !asked[qi]) continue;  // through a plane the scan barely saw
    runtime::Location ls, lg;
    const bool located = runtime::locate(map, q.start.head<3>(), pc.locate, &ls) && runtime::locate(map, q.goal.head<3>(), pc.locate, &lg);
    runtime::SearchResult sr;
    const runtime::PlanStatus st = located ? runtime::searchPath(map, ls, lg, sc, &sr) : runtime::PlanStatus::kStartOutsideMap;
    if (!q.reachable) {
      if (st == runtime::PlanStatus::kOk) {
        ++r.unreachable_with_path;
        fail("path to an unreachable place", q.name);
      }
      continue;
    }
    if (!located) {
      fail("query not on a plane", q.name);
      continue;
    }
    if (st != runtime::PlanStatus::kOk) {
      std::string why;
      if (st == runtime::PlanStatus::kNoValidPath) {  // are the two planes joined (then the loss is inside a plane)?
        ExplainConfig ec;
        ec.safety_distance_m = pc.robot.safety_distance_m;
        if (explainRoute(map, ls.plane, lg.plane, ec).joined) why = ": planes joined, no in-plane path";
      } else {
        why = std::string(": ") + runtime::toString(st);
      }
      fail("no graph path" + why, q.name);
      continue;
    }
    ++r.with_graph_path;
    if (!options.plan) continue;
    runtime::Query query = queryOf(q);
    query.deadline = Clock::now() + std::chrono::milliseconds(static_cast<int>(options.plan_deadline_s * 1000));
    const auto tp = Clock::now();
    const runtime::PlanResult res = planner.plan(query);
    const double ms = msSince(tp);
    r.plan_ms += ms;
    r.plan_ms_each.push_back(ms);
    if (res.status != runtime::PlanStatus::kOk) {
      fail(std::string("plan: ") + runtime::toString(res.status), q.name + ": " + res.message);
    } else if (res.check.worstViolation() > 0.01) {
      fail(std::string("plan ok, limit crossed: ") + res.check.worstName(),
           q.name + ": " + fmt(100 * res.check.worstViolation(), 1) + " %");
    } else {
      ++r.planned_ok;
    }
  }
  return r;
}

void SweepTotals::add(const BuildingResult& r) {
  ++buildings;
  compiled += r.compiled ? 1 : 0;
  truth_planes += r.truth_planes;
  planes_found += r.planes_found;
  map_planes += r.map_planes;
  map_planes_true += r.map_planes_true;
  truth_connections += r.truth_connections;
  connections_joined += r.connections_joined;
  false_joins += r.false_joins;
  reachable += r.reachable;
  reachable_unseen += r.reachable_unseen;
  with_graph_path += r.with_graph_path;
  planned_ok += r.planned_ok;
  unreachable += r.unreachable;
  unreachable_with_path += r.unreachable_with_path;
}

}  // namespace planemap::testing
