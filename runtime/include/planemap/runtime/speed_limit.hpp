#pragma once
// The slope-dependent speed limit of the paper's Eq. vmax: two half-ellipses over the heading
// in the plane frame, whose x axis is the ascent direction.
#include "planemap/runtime/planner_config.hpp"

namespace planemap::runtime {

/// r(ψ) of Eq. vmax for the given speed ratio at 30° (the squared speed fraction straight
/// along the slope).
double slopeRatio(double ratio_at_30deg, double min_ratio, double inclination_rad);

/// Speed limit [m/s] when moving in direction `motion_heading_rad` of the plane frame on a plane
/// of inclination ψ: v_max sqrt(r cos² + sin²), r = r_rising where the motion climbs (cos ≥ 0),
/// r_declining elsewhere. C¹ in the heading; `d_heading` (optional) receives dV/dheading.
double speedLimit(const RobotLimits& limits, double inclination_rad, double motion_heading_rad,
                  double* d_heading = nullptr);

}  // namespace planemap::runtime
