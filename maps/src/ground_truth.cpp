// Ground truth of a scene: its traversable planes (floor, ramp, stair), the connection lines
// between them and its vertical obstacles, derived from the scene's elements alone.
#include <cmath>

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
      if (pointInPolygon(s.polygon, p.head<2>() + off)) return static_cast<int>(i);
    }
  }
  return -1;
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
  return p;
}

}  // namespace

Status computeGroundTruth(const Scene& scene, GroundTruth* truth) {
  GroundTruth t;
  for (const SlabSpec& s : scene.slabs) {
    TruthPlane p;
    p.name = s.name;
    p.kind = "floor";
    p.normal = Vec3::UnitZ();
    p.offset_m = s.z_m;
    for (const Vec2& v : s.polygon) p.polygon.emplace_back(v.x(), v.y(), s.z_m);
    p.area_m2 = std::abs(signedArea(s.polygon));
    // Footprints of what stands on the slab are not traversable floor.
    auto standsOn = [&](double z, const Vec2& xy) { return std::abs(z - s.z_m) < 1e-3 && pointInPolygon(s.polygon, xy); };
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
      if (b.min.z() < s.z_m + 1.0 && b.max.z() > s.z_m && pointInPolygon(s.polygon, 0.5 * (b.min + b.max).head<2>())) {
        p.area_m2 -= (b.max.x() - b.min.x()) * (b.max.y() - b.min.y());
      }
    }
    t.planes.push_back(p);
  }
  auto connect = [&](int plane, const Vec3& a, const Vec3& b, const std::string& what) -> Status {
    const int slab = slabAt(scene, 0.5 * (a + b));
    if (slab < 0) return Status(StatusCode::kInvalidArgument, scene.name + ": " + what + " does not rest on any slab");
    t.connections.push_back(TruthConnection{slab, plane, a, b});
    return Status::Ok();
  };
  for (const RampSpec& r : scene.ramps) {
    const Vec3 d = yawDir(r.yaw_deg), l = lateralDir(r.yaw_deg);
    const Vec3 along = r.run_m * d + r.rise_m * Vec3::UnitZ();
    const int index = static_cast<int>(t.planes.size());
    t.planes.push_back(inclinedPlane(r.name, "ramp", r.start, along, l, r.width_m));
    const Vec3 half = l * r.width_m / 2;
    Status s = connect(index, r.start - half, r.start + half, "ramp '" + r.name + "' foot");
    if (!s.ok()) return s;
    s = connect(index, r.start + along - half, r.start + along + half, "ramp '" + r.name + "' top");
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
    const Vec3 half = l * st.width_m / 2;
    // It meets the lower slab half a tread before the first riser and the upper slab half a
    // tread past the last riser.
    const Vec3 bottom = st.start - d * (st.run_m / 2);
    const Vec3 top = st.start + d * ((st.steps - 0.5) * st.run_m) + z * (st.steps * st.rise_m);
    Status s = connect(index, bottom - half, bottom + half, "stair '" + st.name + "' foot");
    if (!s.ok()) return s;
    s = connect(index, top - half, top + half, "stair '" + st.name + "' top");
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
  *truth = std::move(t);
  return Status::Ok();
}

}  // namespace planemap::scenes
