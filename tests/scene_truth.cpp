#include "scene_truth.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "planemap/common/geometry.hpp"

namespace planemap::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;

double safeArea(const Plane& p) {
  std::size_t n = 0;
  for (std::uint8_t s : p.grid.states) n += s == static_cast<std::uint8_t>(CellState::kSafe) ? 1 : 0;
  return static_cast<double>(n) * p.grid.resolution_m * p.grid.resolution_m;
}

double angleDeg(const Vec3& a, const Vec3& b) { return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) / kDeg; }

Vec3 centroid(const Vec3List& poly) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : poly) c += v;
  return c / static_cast<double>(poly.size());
}

bool insidePlanePolygon(const Plane& p, const Vec3& x) {
  const Vec3 q = p.world_from_plane.inverse() * x;
  return pointInPolygon(p.polygon, q.head<2>());
}

double lineDistance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 u = (b - a).normalized();
  return ((x - a) - (x - a).dot(u) * u).norm();
}

}  // namespace

TruthComparison compareToTruth(const scenes::Scene& scene, const scenes::GroundTruth& truth, const Map& map) {
  constexpr double kAreaFraction = 0.15, kLineM = 0.10;  // issue 3's thresholds
  TruthComparison out;
  std::ostringstream rep;
  auto fail = [&](const std::string& s) { out.failures.push_back(scene.name + ": " + s); };
  out.match.assign(truth.planes.size(), -1);
  std::vector<bool> used(map.planes.size(), false);
  rep << "truth plane          kind   found  normal_err_deg  offset_err_m  area_truth  area_found\n";
  for (std::size_t t = 0; t < truth.planes.size(); ++t) {
    const scenes::TruthPlane& tp = truth.planes[t];
    const Vec3 c = centroid(tp.polygon);
    int best = -1;
    double best_err = 1e9;
    for (std::size_t m = 0; m < map.planes.size(); ++m) {
      const Plane& p = map.planes[m];
      const double ang = angleDeg(p.normal(), tp.normal);
      // Offset error measured where the found plane is: the truth plane's distance from its origin.
      const double off = std::abs(tp.normal.dot(p.world_from_plane.translation()) - tp.offset_m);
      const double dist_c = std::abs(p.normal().dot(c) - p.offset());
      if (ang > 10.0 || dist_c > 0.3 || !insidePlanePolygon(p, c)) continue;
      const double err = ang / 3.0 + off / 0.05;
      if (err < best_err) best_err = err, best = static_cast<int>(m);
    }
    char line[256];
    if (best < 0) {
      std::snprintf(line, sizeof(line), "%-20s %-6s  -\n", tp.name.c_str(), tp.kind.c_str());
      rep << line;
      if (tp.area_m2 >= 1.0) fail("truth plane '" + tp.name + "' not found");
      continue;
    }
    const Plane& p = map.planes[static_cast<std::size_t>(best)];
    out.match[t] = best;
    used[static_cast<std::size_t>(best)] = true;
    const double ang = angleDeg(p.normal(), tp.normal);
    const double off = std::abs(tp.normal.dot(p.world_from_plane.translation()) - tp.offset_m);
    const double area = safeArea(p);
    std::snprintf(line, sizeof(line), "%-20s %-6s %5d  %14.2f  %12.3f  %10.1f  %10.1f\n", tp.name.c_str(), tp.kind.c_str(),
                  best, ang, off, tp.area_m2, area);
    rep << line;
    if (tp.area_m2 < 1.0) continue;
    if (std::string(toString(p.kind)) != tp.kind) fail("'" + tp.name + "' found as " + toString(p.kind) + ", truth " + tp.kind);
    if (ang > 3.0) fail("'" + tp.name + "' normal off by " + std::to_string(ang) + " deg");
    if (off > 0.05) fail("'" + tp.name + "' offset off by " + std::to_string(off) + " m");
    if (std::abs(area - tp.area_m2) > kAreaFraction * tp.area_m2) {
      fail("'" + tp.name + "' Safe area " + std::to_string(area) + " m^2, truth " + std::to_string(tp.area_m2));
    }
    if (tp.kind == "stair") {
      const double asc = std::acos(std::clamp(p.world_from_plane.linear().col(0).dot(tp.ascent), -1.0, 1.0)) / kDeg;
      if (asc > 5.0) fail("'" + tp.name + "' ascent off by " + std::to_string(asc) + " deg");
    }
  }
  for (std::size_t m = 0; m < map.planes.size(); ++m) {
    if (!used[m] && safeArea(map.planes[m]) >= 1.0) {
      fail("extra plane " + std::to_string(m) + " (" + toString(map.planes[m].kind) + ", offset " +
           std::to_string(map.planes[m].offset()) + ", Safe " + std::to_string(safeArea(map.planes[m])) + " m^2)");
    }
  }
  // Connections: each truth line found between the matched planes, within 10 cm.
  std::set<std::pair<int, int>> truth_pairs;
  for (const scenes::TruthConnection& tc : truth.connections) {
    const int a = out.match[static_cast<std::size_t>(tc.plane_a)], b = out.match[static_cast<std::size_t>(tc.plane_b)];
    const std::string name = truth.planes[static_cast<std::size_t>(tc.plane_a)].name + "-" + truth.planes[static_cast<std::size_t>(tc.plane_b)].name;
    if (a < 0 || b < 0) {
      fail("connection " + name + ": a plane is missing");
      continue;
    }
    truth_pairs.insert({std::min(a, b), std::max(a, b)});
    double best_line = 1e300;
    for (const Connection& c : map.connections) {
      if (std::min(c.plane_a, c.plane_b) != std::min(a, b) || std::max(c.plane_a, c.plane_b) != std::max(a, b)) continue;
      const double d0 = lineDistance(c.endpoint0, tc.endpoint0, tc.endpoint1);
      const double d1 = lineDistance(c.endpoint1, tc.endpoint0, tc.endpoint1);
      rep << "connection " << name << ": endpoints " << d0 << " m and " << d1 << " m off the truth line, length "
          << (c.endpoint1 - c.endpoint0).norm() << " m (truth " << (tc.endpoint1 - tc.endpoint0).norm() << ")\n";
      best_line = std::min(best_line, std::max(d0, d1));
    }
    if (best_line > 1e299) fail("connection " + name + " not found");
    else if (best_line > kLineM) fail("connection " + name + " " + std::to_string(best_line) + " m off its truth line");
  }
  // The graph joins exactly the plane pairs the truth joins.
  std::set<std::pair<int, int>> graph_pairs;
  for (const GraphVertex& v : map.vertices) {
    const Connection& c = map.connections[static_cast<std::size_t>(v.connection)];
    graph_pairs.insert({std::min(c.plane_a, c.plane_b), std::max(c.plane_a, c.plane_b)});
  }
  for (const auto& p : truth_pairs) {
    if (!graph_pairs.count(p)) fail("graph does not join planes " + std::to_string(p.first) + " and " + std::to_string(p.second));
  }
  for (const auto& p : graph_pairs) {
    if (!truth_pairs.count(p)) fail("graph joins planes " + std::to_string(p.first) + " and " + std::to_string(p.second) + ", the truth does not");
  }
  // Walls standing on a plane are Occupied along their base.
  for (const scenes::TruthObstacle& o : truth.obstacles) {
    if (o.kind != "wall") continue;
    const Vec3 base = o.center - o.axes.col(2) * o.half_extent_m.z();
    for (std::size_t m = 0; m < map.planes.size(); ++m) {
      const Plane& p = map.planes[m];
      if (p.kind != PlaneKind::kFloor) continue;
      const Vec3 q = p.world_from_plane.inverse() * (base + Vec3(0, 0, 0.05));
      if (std::abs(q.z()) > 0.15) continue;
      int checked = 0, blocked = 0;
      for (double s = -0.8; s <= 0.8; s += 0.1) {
        const Vec3 x = base + o.axes.col(0) * (s * o.half_extent_m.x());
        const Vec3 qx = p.world_from_plane.inverse() * x;
        int r, c;
        if (!p.grid.cellOf(qx.head<2>(), &r, &c)) continue;
        ++checked;
        blocked += isObstacle(p.grid.state(r, c)) ? 1 : 0;
      }
      if (checked > 0 && blocked < checked) {
        fail("wall '" + o.name + "': " + std::to_string(checked - blocked) + " of " + std::to_string(checked) +
             " cells along its base are not obstacles");
      }
    }
  }
  out.report = rep.str();
  return out;
}

}  // namespace planemap::testing
