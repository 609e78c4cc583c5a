#pragma once
// The slope-dependent speed limit of the paper's Eq. vmax: two half-ellipses over the heading
// in the plane frame, whose x axis is the ascent direction.
#include <cmath>

#include "planemap/runtime/planner_config.hpp"

namespace planemap::runtime {

/// r(ψ) of Eq. vmax for the given speed ratio at 30° (the squared speed fraction straight
/// along the slope).
double slopeRatio(double ratio_at_30deg, double min_ratio, double inclination_rad);

/// Speed limit [m/s] when moving in direction `motion_heading_rad` of the plane frame on a plane
/// of inclination ψ: v_max sqrt(r cos² + sin²), r = r_rising where the motion climbs (cos ≥ 0),
/// r_declining elsewhere. C¹ in the heading; `d_heading` (optional) receives dV/dheading and
/// `d2_heading` (optional) d²V/dheading² (which jumps where r does, at cos = 0).
double speedLimit(const RobotLimits& limits, double inclination_rad, double motion_heading_rad,
                  double* d_heading = nullptr, double* d2_heading = nullptr);

/// The speed limit in force for a robot heading `heading_in_plane_rad` and driving at v: the
/// direction of motion is the heading, or its opposite when reversing (v < 0).
inline double speedLimitForMotion(const RobotLimits& limits, double inclination_rad, double heading_in_plane_rad, double v) {
  return speedLimit(limits, inclination_rad, v >= 0.0 ? heading_in_plane_rad : heading_in_plane_rad + M_PI);
}

}  // namespace planemap::runtime
