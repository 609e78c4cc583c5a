#include "planemap/runtime/locate.hpp"

#include "planemap/common/map_explain.hpp"

namespace planemap::runtime {

bool locate(const Map& map, const Vec3& world, const LocateConfig& config, Location* out) {
  PlaneLocation found;
  if (!locatePlane(map, world, config.above_tolerance_m, config.below_tolerance_m, &found)) return false;
  *out = Location{found.plane, found.plane_xy, found.world, found.height_m};
  return true;
}

}  // namespace planemap::runtime
