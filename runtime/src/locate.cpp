#include "planemap/runtime/locate.hpp"

#include <cmath>

#include "planemap/common/geometry.hpp"

namespace planemap::runtime {

bool locate(const Map& map, const Vec3& world, const LocateConfig& config, Location* out) {
  if (!world.allFinite()) return false;
  int best = -1;
  double best_score = 1e300;
  Location found;
  for (std::size_t i = 0; i < map.planes.size(); ++i) {
    const Plane& p = map.planes[i];
    const Vec3 q = p.world_from_plane.inverse() * world;
    if (q.z() > config.above_tolerance_m || q.z() < -config.below_tolerance_m) continue;
    if (!pointInPolygon(p.polygon, q.head<2>())) continue;
    int r, c;
    if (!p.grid.cellOf(q.head<2>(), &r, &c)) continue;
    // Prefer the plane just below; a plane slightly above counts as farther.
    const double score = q.z() >= 0.0 ? q.z() : 2.0 * -q.z();
    if (score >= best_score) continue;
    best_score = score;
    best = static_cast<int>(i);
    found.plane = best;
    found.plane_xy = q.head<2>();
    found.world = p.world_from_plane * Vec3(q.x(), q.y(), 0.0);
    found.height_m = q.z();
  }
  if (best < 0) return false;
  *out = found;
  return true;
}

}  // namespace planemap::runtime
