#pragma once
// Locate: a world pose goes to the plane below it and is projected onto it.
#include "planemap/common/map.hpp"
#include "planemap/runtime/plan_status.hpp"

namespace planemap::runtime {

struct LocateConfig {
  double above_tolerance_m = 0.5;  ///< a point may float this far above its plane [m]
  double below_tolerance_m = 0.2;  ///< ... or sink this far below it (noise, the stair sawtooth) [m]
};

struct Location {
  int plane = -1;               ///< index into Map::planes
  Vec2 plane_xy = Vec2::Zero();  ///< the projection in the plane's frame [m]
  Vec3 world = Vec3::Zero();     ///< the projection in the world [m]
  double height_m = 0.0;         ///< how far the pose was above the plane [m]
};

/// The plane under `world`: inside its boundary and its grid, within the tolerances; of
/// several, the one nearest below. False if there is none.
bool locate(const Map& map, const Vec3& world, const LocateConfig& config, Location* out);

}  // namespace planemap::runtime
