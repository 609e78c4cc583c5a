#pragma once
// How well a trajectory keeps the constraints, sampled densely (independent of the optimiser's
// nodes). Used by the planner's report, the tests and the benchmark.
#include <string>

#include "planemap/common/map.hpp"
#include "planemap/runtime/planner_config.hpp"
#include "planemap/runtime/trajectory.hpp"

namespace planemap::runtime {

struct TrajectoryCheck {
  int samples = 0;
  double max_speed_ratio = 0.0;     ///< |v| / V(heading of motion, plane inclination)
  double max_coupling_ratio = 0.0;  ///< |ω|/ω_M + |v|/V (≤ 1 is the differential-drive diamond)
  double max_accel_ratio = 0.0;     ///< |s̈| / a_max
  double max_stair_ratio = 0.0;     ///< on stairs: |heading off the ascent line| / θ_s
  double min_esdf_ratio = 1e9;      ///< min E / d_s (within d_s of a start or goal that lies inside d_s: E / its E there)
  double min_esdf_time_s = 0.0;     ///< where it is
  double worst_time_s = 0.0;        ///< when the largest violation (or the closest approach to a limit) happens [s]
  Vec3 worst_position = Vec3::Zero();  ///< where [m, world]
  int worst_plane = -1;             ///< on which plane
  /// The largest violation as a fraction of its limit (0 when every constraint holds).
  double worstViolation() const;
  /// Which constraint that is, e.g. "coupling".
  const char* worstName() const;
  /// "the clearance is 6.2 % inside d_s at t = 12.30 s, (3.10, 4.00, 0.00) on plane 2", or
  /// "every constraint holds".
  std::string describeWorst() const;
};

TrajectoryCheck checkTrajectory(const Trajectory& trajectory, const Map& map, const RobotLimits& limits, double rate_hz);

}  // namespace planemap::runtime
