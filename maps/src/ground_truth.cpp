// Ground truth of a scene: its traversable planes (floor, ramp, stair), the connection lines
// between them and its vertical obstacles, derived from the scene's elements alone.
#include <cmath>
#include <deque>
#include <sstream>

#include "planemap/common/geometry.hpp"
#include "scene.hpp"
#include "scene_geometry.hpp"

namespace planemap::scenes {
namespace {

/// Index of the slab whose top is at height z and contains xy (within 5 cm), or -1.
int slabAt(const Scene& scene, const Vec3& p) {
  for (std::size_t i = 0; i < scene.slabs.size(); ++i) {
    const SlabSpec& s = scene.slabs[i];
    if (std::abs(s.z_m - p.z()) > 1e-3) continue;
    for (const Vec2& off : {Vec2(0, 0), Vec2(0.05, 0), Vec2(-0.05, 0), Vec2(0, 0.05), Vec2(0, -0.05)}) {
      if (slabCovers(s, p.head<2>() + off)) return static_cast<int>(i);
    }
  }
  return -1;
}

/// The ramp's or stair's connections a robot cannot cross, and why: too steep, or too narrow
/// for it to keep its clearance (the grid's cell on either side too).
std::string whyNotCrossable(double inclination_deg, double width_m, const TruthRobot& robot) {
  std::ostringstream why;
  const double need = 2.0 * (robot.safety_distance_m + robot.grid_resolution_m);
  if (inclination_deg > robot.max_slope_deg) {
    why.precision(3);
    why << "too steep (" << inclination_deg << " deg > " << robot.max_slope_deg << " deg)";
  } else if (width_m < need) {
    why.precision(3);
    why << "too narrow (" << width_m << " m < " << need << " m)";
  }
  return why.str();
}

/// 2D coordinates of a point in a plane (ascent or world x, and the direction across).
Vec2 inPlane(const TruthPlane& p, const Vec3& x) {
  const Vec3 a = p.ascent.isZero() ? (Vec3::UnitX() - p.normal.x() * p.normal).normalized() : p.ascent;
  const Vec3 b = p.normal.cross(a);
  return Vec2(a.dot(x), b.dot(x));
}

bool insideTruthPlane(const TruthPlane& p, const Vec3& x) {
  auto ring = [&](const Vec3List& r) {
    Vec2List out;
    for (const Vec3& v : r) out.push_back(inPlane(p, v));
    return out;
  };
  const Vec2 q = inPlane(p, x);
  if (!pointInPolygon(ring(p.polygon), q)) return false;
  for (const Vec3List& h : p.holes) {
    if (pointInPolygon(ring(h), q)) return false;
  }
  return true;
}

/// A shortest plane sequence from a to b over crossable connections (breadth-first).
std::vector<int> planePath(const GroundTruth& t, int a, int b) {
  std::vector<int> prev(t.planes.size(), -2);
  std::deque<int> queue{a};
  prev[static_cast<std::size_t>(a)] = -1;
  while (!queue.empty()) {
    const int p = queue.front();
    queue.pop_front();
    if (p == b) break;
    for (const TruthConnection& c : t.connections) {
      if (!c.crossable) continue;
      const int q = c.plane_a == p ? c.plane_b : c.plane_b == p ? c.plane_a : -1;
      if (q < 0 || prev[static_cast<std::size_t>(q)] != -2) continue;
      prev[static_cast<std::size_t>(q)] = p;
      queue.push_back(q);
    }
  }
  std::vector<int> path;
  if (prev[static_cast<std::size_t>(b)] == -2) return path;
  for (int p = b; p != -1; p = prev[static_cast<std::size_t>(p)]) path.insert(path.begin(), p);
  return path;
}

TruthPlane inclinedPlane(const std::string& name, const std::string& kind, const Vec3& foot, const Vec3& along,
                         const Vec3& lateral, double width) {
  TruthPlane p;
  p.name = name;
  p.kind = kind;
  const Vec3 a1 = along.normalized();
  p.normal = a1.cross(lateral).normalized();
  p.offset_m = p.normal.dot(foot);
  p.ascent = a1;
  const Vec3 half = lateral * width / 2;
  p.polygon = {foot - half, foot + along - half, foot + along + half, foot + half};
  p.area_m2 = along.norm() * width;
  p.inclination_deg = std::acos(std::min(1.0, std::abs(p.normal.z()))) * 180.0 / M_PI;
  return p;
}

}  // namespace

Vec3List truthPlaneSamples(const TruthPlane& p, double spacing) {
  const Vec3 a = p.ascent.isZero() ? (Vec3::UnitX() - p.normal.x() * p.normal).normalized() : p.ascent;
  const Vec3 b = p.normal.cross(a).normalized();
  const Vec3 a1 = b.cross(p.normal).normalized();
  Eigen::AlignedBox2d box;
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& v : p.polygon) {
    box.extend(Vec2(a1.dot(v), b.dot(v)));
    centroid += v;
  }
  centroid /= static_cast<double>(std::max<std::size_t>(1, p.polygon.size()));
  const Vec3 on = p.normal * p.offset_m;  // the plane's point nearest the origin
  Vec3List out;
  for (double u = box.min().x() + spacing / 2; u < box.max().x(); u += spacing) {
    for (double v = box.min().y() + spacing / 2; v < box.max().y(); v += spacing) {
      const Vec3 x = on - a1.dot(on) * a1 - b.dot(on) * b + u * a1 + v * b;
      if (insideTruthPlane(p, x)) out.push_back(x);
    }
  }
  if (out.empty()) out.push_back(centroid);
  return out;
}

int truthPlaneAt(const GroundTruth& truth, const Vec3& x) {
  int best = -1;
  double best_d = 0.05;
  for (std::size_t i = 0; i < truth.planes.size(); ++i) {
    const TruthPlane& p = truth.planes[i];
    const double d = std::abs(p.normal.dot(x) - p.offset_m);
    if (d <= best_d && insideTruthPlane(p, x)) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

void transformGroundTruth(const Isometry3& T, GroundTruth* truth) {
  const Mat3 R = T.linear();
  auto yawAfter = [&](double yaw) {
    const Vec3 h = R * Vec3(std::cos(yaw), std::sin(yaw), 0.0);
    return std::atan2(h.y(), h.x());
  };
  for (TruthPlane& p : truth->planes) {
    const Vec3 on = p.normal * p.offset_m;
    p.normal = R * p.normal;
    p.offset_m = p.normal.dot(T * on);
    for (Vec3& v : p.polygon) v = T * v;
    for (Vec3List& h : p.holes)
      for (Vec3& v : h) v = T * v;
    if (!p.ascent.isZero()) p.ascent = R * p.ascent;
  }
  for (TruthConnection& c : truth->connections) {
    c.endpoint0 = T * c.endpoint0;
    c.endpoint1 = T * c.endpoint1;
  }
  for (TruthObstacle& o : truth->obstacles) {
    o.center = T * o.center;
    o.axes = R * o.axes;
  }
  for (TruthQuery& q : truth->queries) {
    for (Eigen::Vector4d* pose : {&q.start, &q.goal}) {
      const Vec3 x = T * Vec3(pose->head<3>());
      *pose << x, yawAfter((*pose)[3]);
    }
  }
  truth->cloud_from_scene = T * truth->cloud_from_scene;
}

Status computeGroundTruth(const Scene& scene, GroundTruth* truth, const TruthRobot& robot) {
  GroundTruth t;
  for (const SlabSpec& s : scene.slabs) {
    TruthPlane p;
    p.name = s.name;
    p.kind = "floor";
    p.storey = s.storey;
    p.normal = Vec3::UnitZ();
    p.offset_m = s.z_m;
    for (const Vec2& v : s.polygon) p.polygon.emplace_back(v.x(), v.y(), s.z_m);
    for (const Vec2List& hole : s.holes) {
      p.holes.emplace_back();
      for (const Vec2& v : hole) p.holes.back().emplace_back(v.x(), v.y(), s.z_m);
    }
    p.area_m2 = slabArea(s);
    // Footprints of what stands on the slab are not traversable floor.
    auto standsOn = [&](double z, const Vec2& xy) { return std::abs(z - s.z_m) < 1e-3 && slabCovers(s, xy); };
    for (const WallSpec& w : scene.walls) {
      if (standsOn(w.z_m, 0.5 * (w.from + w.to))) p.area_m2 -= (w.to - w.from).norm() * w.thickness_m;
    }
    for (const RampSpec& r : scene.ramps) {
      if (standsOn(r.start.z(), (r.start + yawDir(r.yaw_deg) * r.run_m / 2).head<2>())) p.area_m2 -= r.run_m * r.width_m;
    }
    for (const StairSpec& st : scene.stairs) {
      const double len = stairLength(st);
      const Vec3 d = yawDir(st.yaw_deg);
      if (standsOn(st.start.z(), (st.start + d * len / 2).head<2>())) p.area_m2 -= len * st.width_m;
      // The stair plane reaches half a tread onto the slab at its foot and at its top (its
      // connection lines lie there): that strip is the stair's, beyond the slab's line.
      const Vec3 foot_strip = st.start - d * (st.run_m / 4);
      const Vec3 top_strip = st.start + d * ((st.steps - 1) * st.run_m + st.run_m / 4) + Vec3::UnitZ() * (st.steps * st.rise_m);
      if (standsOn(foot_strip.z(), foot_strip.head<2>())) p.area_m2 -= st.run_m / 2 * st.width_m;
      if (standsOn(top_strip.z(), top_strip.head<2>())) p.area_m2 -= st.run_m / 2 * st.width_m;
    }
    for (const BoxSpec& b : scene.boxes) {
      if (b.min.z() < s.z_m + 1.0 && b.max.z() > s.z_m && slabCovers(s, 0.5 * (b.min + b.max).head<2>())) {
        p.area_m2 -= (b.max.x() - b.min.x()) * (b.max.y() - b.min.y());
      }
    }
    t.planes.push_back(p);
  }
  auto connect = [&](int plane, const Vec3& a, const Vec3& b, const std::string& what, const std::string& why) -> Status {
    const int slab = slabAt(scene, 0.5 * (a + b));
    if (slab < 0) return Status(StatusCode::kInvalidArgument, scene.name + ": " + what + " does not rest on any slab");
    t.connections.push_back(TruthConnection{slab, plane, a, b, why.empty(), why});
    return Status::Ok();
  };
  for (const RampSpec& r : scene.ramps) {
    const Vec3 d = yawDir(r.yaw_deg), l = lateralDir(r.yaw_deg);
    const Vec3 along = r.run_m * d + r.rise_m * Vec3::UnitZ();
    const int index = static_cast<int>(t.planes.size());
    t.planes.push_back(inclinedPlane(r.name, "ramp", r.start, along, l, r.width_m));
    const std::string why = whyNotCrossable(t.planes.back().inclination_deg, r.width_m, robot);
    const Vec3 half = l * r.width_m / 2;
    Status s = connect(index, r.start - half, r.start + half, "ramp '" + r.name + "' foot", why);
    if (!s.ok()) return s;
    s = connect(index, r.start + along - half, r.start + along + half, "ramp '" + r.name + "' top", why);
    if (!s.ok()) return s;
  }
  for (const StairSpec& st : scene.stairs) {
    const Vec3 d = yawDir(st.yaw_deg), l = lateralDir(st.yaw_deg), z = Vec3::UnitZ();
    // The stair plane runs through the middle of every riser: the least-squares plane of
    // treads and risers together. Its polygon spans the first to the last riser.
    const double slope = st.rise_m / st.run_m;
    const double len = stairLength(st);
    const Vec3 foot = st.start + z * (st.rise_m / 2);
    const int index = static_cast<int>(t.planes.size());
    TruthPlane p = inclinedPlane(st.name, "stair", foot, d * len + z * (slope * len), l, st.width_m);
    // Traversable between its two connection lines: steps * run along the ascent.
    p.area_m2 = st.steps * st.run_m * std::sqrt(1.0 + slope * slope) * st.width_m;
    t.planes.push_back(p);
    const std::string why = whyNotCrossable(p.inclination_deg, st.width_m, robot);
    const Vec3 half = l * st.width_m / 2;
    // It meets the lower slab half a tread before the first riser and the upper slab half a
    // tread past the last riser.
    const Vec3 bottom = st.start - d * (st.run_m / 2);
    const Vec3 top = st.start + d * ((st.steps - 0.5) * st.run_m) + z * (st.steps * st.rise_m);
    Status s = connect(index, bottom - half, bottom + half, "stair '" + st.name + "' foot", why);
    if (!s.ok()) return s;
    s = connect(index, top - half, top + half, "stair '" + st.name + "' top", why);
    if (!s.ok()) return s;
    int rail = 0;
    for (const OrientedBox& b : handrailBoxes(st)) {
      t.obstacles.push_back(TruthObstacle{st.name + "_rail" + std::to_string(rail++), "handrail", b.center, b.axes, b.half});
    }
  }
  for (const WallSpec& w : scene.walls) {
    const OrientedBox b = wallBox(w);
    t.obstacles.push_back(TruthObstacle{w.name, "wall", b.center, b.axes, b.half});
  }
  for (const BoxSpec& bs : scene.boxes) {
    const OrientedBox b = boxOf(bs);
    t.obstacles.push_back(TruthObstacle{bs.name, "box", b.center, b.axes, b.half});
  }
  for (const QuerySpec& q : scene.queries) {
    TruthQuery tq;
    tq.name = q.name;
    tq.start = q.start;
    tq.goal = q.goal;
    tq.start_storey = q.start_storey;
    tq.goal_storey = q.goal_storey;
    const int a = truthPlaneAt(t, q.start.head<3>()), b = truthPlaneAt(t, q.goal.head<3>());
    if (a < 0 || b < 0) {
      return Status(StatusCode::kInvalidArgument, scene.name + ": query '" + q.name + "' " + (a < 0 ? "start" : "goal") +
                                                      " does not stand on a traversable plane");
    }
    tq.planes = planePath(t, a, b);
    tq.reachable = !tq.planes.empty();
    t.queries.push_back(tq);
  }
  *truth = std::move(t);
  return Status::Ok();
}

}  // namespace planemap::scenes
