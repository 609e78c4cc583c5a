#include "scene_geometry.hpp"

#include <cmath>

#include "planemap/common/geometry.hpp"

namespace planemap::scenes {

OrientedBox wallBox(const WallSpec& w) {
  const Vec2 dir2 = (w.to - w.from).normalized();
  const Vec3 a1(dir2.x(), dir2.y(), 0.0);
  const Vec3 a2 = Vec3::UnitZ().cross(a1);
  const double len = (w.to - w.from).norm() + w.thickness_m;  // corners of joined walls close
  const double embed = 0.05;                                   // walls stand slightly into the slab
  OrientedBox b;
  b.axes.col(0) = a1;
  b.axes.col(1) = a2;
  b.axes.col(2) = Vec3::UnitZ();
  b.half = Vec3(len / 2, w.thickness_m / 2, (w.height_m + embed) / 2);
  const Vec2 mid = 0.5 * (w.from + w.to);
  b.center = Vec3(mid.x(), mid.y(), w.z_m - embed + (w.height_m + embed) / 2);
  return b;
}

OrientedBox boxOf(const BoxSpec& bs) {
  OrientedBox b;
  b.center = 0.5 * (bs.min + bs.max);
  b.half = 0.5 * (bs.max - bs.min);
  return b;
}

bool restsOnSlab(const Scene& scene, const Vec3& foot, const Vec3& footprint_mid) {
  for (const SlabSpec& s : scene.slabs) {
    if (std::abs(s.z_m - foot.z()) < 1e-3 && slabCovers(s, footprint_mid.head<2>())) return true;
  }
  return false;
}

double stairTop(const StairSpec& s, double d) {
  if (d < 0.0) return 0.0;
  const int k = static_cast<int>(std::floor(d / s.run_m));
  return std::min(k + 1, s.steps) * s.rise_m;
}

std::vector<OrientedBox> handrailBoxes(const StairSpec& s) {
  std::vector<OrientedBox> out;
  if (!s.handrails) return out;
  const Vec3 d = yawDir(s.yaw_deg), l = lateralDir(s.yaw_deg);
  const double length_d = (s.steps - 1) * s.run_m;
  const double rail_h = 0.9, post = 0.04;
  for (double side : {-1.0, 1.0}) {
    const Vec3 lat = l * side * (s.width_m / 2 + post);
    const int posts = std::max(2, static_cast<int>(std::ceil(length_d / 1.0)) + 1);
    for (int i = 0; i < posts; ++i) {
      const double dd = std::min(length_d - post, std::max(post, length_d * i / (posts - 1)));
      const double z0 = stairTop(s, dd);
      OrientedBox b;
      b.axes.col(0) = d;
      b.axes.col(1) = l;
      b.axes.col(2) = Vec3::UnitZ();
      b.half = Vec3(post / 2, post / 2, rail_h / 2);
      b.center = s.start + d * dd + lat + Vec3::UnitZ() * (z0 + rail_h / 2);
      out.push_back(b);
    }
    // The rail follows the line of the nosings, rail_h above it.
    const Vec3 p0 = s.start + lat + Vec3::UnitZ() * (s.rise_m + rail_h);
    const Vec3 p1 = s.start + d * length_d + lat + Vec3::UnitZ() * (s.steps * s.rise_m + rail_h);
    const Vec3 a1 = (p1 - p0).normalized();
    OrientedBox rail;
    rail.axes.col(0) = a1;
    rail.axes.col(1) = l;
    rail.axes.col(2) = a1.cross(l);
    rail.half = Vec3((p1 - p0).norm() / 2, 0.025, 0.025);
    rail.center = 0.5 * (p0 + p1);
    out.push_back(rail);
  }
  return out;
}

}  // namespace planemap::scenes
