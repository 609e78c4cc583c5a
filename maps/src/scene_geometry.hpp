#pragma once
// Geometry of scene elements shared by the sampler and the ground truth.
#include "scene.hpp"

namespace planemap::scenes {

/// Ascent and lateral unit vectors of a yaw (deg): d = (cos, sin, 0), l = z x d.
inline Vec3 yawDir(double yaw_deg) {
  const double a = yaw_deg * M_PI / 180.0;
  return Vec3(std::cos(a), std::sin(a), 0.0);
}
inline Vec3 lateralDir(double yaw_deg) { return Vec3::UnitZ().cross(yawDir(yaw_deg)); }

struct OrientedBox {
  Vec3 center = Vec3::Zero();
  Mat3 axes = Mat3::Identity();  ///< columns are the unit axes
  Vec3 half = Vec3::Zero();      ///< half extents along the axes [m]
};

OrientedBox wallBox(const WallSpec& w);
OrientedBox boxOf(const BoxSpec& b);
/// Posts and the two rails of a stair's handrails.
std::vector<OrientedBox> handrailBoxes(const StairSpec& s);

/// Height of a stair's steps above its foot at distance d along the ascent [m].
double stairTop(const StairSpec& s, double d);
/// True if the footprint of a flight or ramp (its midpoint, at its foot's height) rests on a
/// slab: then it is solid down to its foot. Otherwise it spans a void and has an inclined
/// underside kUndersideDepthM below its surface line.
bool restsOnSlab(const Scene& scene, const Vec3& foot, const Vec3& footprint_mid);
constexpr double kUndersideDepthM = 0.25;

/// Horizontal length of a stair flight, first to last riser [m].
inline double stairLength(const StairSpec& s) { return (s.steps - 1) * s.run_m; }

}  // namespace planemap::scenes
