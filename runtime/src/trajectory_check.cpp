#include "planemap/runtime/trajectory_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planemap/runtime/esdf_lookup.hpp"
#include "planemap/runtime/speed_limit.hpp"

namespace planemap::runtime {

double TrajectoryCheck::worstViolation() const {
  return std::max({0.0, max_speed_ratio - 1.0, max_coupling_ratio - 1.0, max_accel_ratio - 1.0, max_stair_ratio - 1.0,
                   1.0 - min_esdf_ratio});
}

const char* TrajectoryCheck::worstName() const {
  const double v[5] = {max_speed_ratio - 1.0, max_coupling_ratio - 1.0, max_accel_ratio - 1.0, max_stair_ratio - 1.0,
                       1.0 - min_esdf_ratio};
  const char* names[5] = {"speed", "coupling", "acceleration", "stair heading", "clearance"};
  return names[std::max_element(v, v + 5) - v];
}

std::string TrajectoryCheck::describeWorst() const {
  const double v = worstViolation();
  if (v <= 0.0) return "every constraint holds";
  char buf[200];
  const std::string name = worstName();
  const std::string what = name == "clearance" ? "the clearance is " + std::to_string(v * 100.0).substr(0, 4) + " % inside d_s"
                                               : "the " + name + " limit is exceeded by " + std::to_string(v * 100.0).substr(0, 4) + " %";
  std::snprintf(buf, sizeof buf, " at t = %.2f s, (%.2f, %.2f, %.2f) on plane %d", worst_time_s, worst_position.x(),
                worst_position.y(), worst_position.z(), worst_plane);
  return what + buf;
}

TrajectoryCheck checkTrajectory(const Trajectory& trajectory, const Map& map, const RobotLimits& limits, double rate_hz) {
  TrajectoryCheck out;
  if (trajectory.empty() || rate_hz <= 0.0) return out;
  const int n = std::max(1, static_cast<int>(std::ceil(trajectory.duration() * rate_hz)));
  double worst = -1e300;
  // A start or goal the planner accepted inside d_s (endpoint_clearance_fraction: a robot that
  // drifted into the zone replans out of it): within d_s of it, the trajectory must keep the
  // clearance it has there, not d_s, which it cannot.
  struct Endpoint {
    Vec3 position;
    double ratio;
  };
  Endpoint ends[2];
  for (int e = 0; e < 2; ++e) {
    const State s = trajectory.sample(e == 0 ? 0.0 : trajectory.duration());
    const Plane& p = map.planes[static_cast<std::size_t>(s.plane)];
    ends[e] = {s.position, esdfBilinear(p.grid, (p.world_from_plane.inverse() * s.position).head<2>()) / limits.safety_distance_m};
  }
  for (int i = 0; i <= n; ++i) {
    const State s = trajectory.sample(trajectory.duration() * i / n);
    const Plane& p = map.planes[static_cast<std::size_t>(s.plane)];
    const double V = speedLimitForMotion(limits, p.inclination_rad, s.heading_in_plane, s.v);
    out.max_speed_ratio = std::max(out.max_speed_ratio, std::abs(s.v) / V);
    out.max_coupling_ratio = std::max(out.max_coupling_ratio, std::abs(s.omega) / limits.omega_max_radps + std::abs(s.v) / V);
    out.max_accel_ratio = std::max(out.max_accel_ratio, std::abs(s.accel) / limits.accel_max_mps2);
    if (p.kind == PlaneKind::kStair) {
      const double off = std::abs(std::remainder(s.heading_in_plane, M_PI));  // distance to 0 or π
      out.max_stair_ratio = std::max(out.max_stair_ratio, off / limits.stair_heading_max_rad);
    }
    const Vec2 xy = (p.world_from_plane.inverse() * s.position).head<2>();
    double required = 1.0;
    for (const Endpoint& end : ends)
      if (end.ratio < 1.0 && (s.position - end.position).norm() < limits.safety_distance_m)
        required = std::min(required, std::max(end.ratio, 1e-3));
    double e = esdfBilinear(p.grid, xy) / limits.safety_distance_m / required;
    if (!std::isfinite(e)) e = -std::numeric_limits<double>::infinity();  // no position: no clearance, never "ok"
    if (e < out.min_esdf_ratio) out.min_esdf_ratio = e, out.min_esdf_time_s = s.t;
    double here = std::max({std::abs(s.v) / V, std::abs(s.omega) / limits.omega_max_radps + std::abs(s.v) / V,
                            std::abs(s.accel) / limits.accel_max_mps2}) - 1.0;
    if (p.kind == PlaneKind::kStair)
      here = std::max(here, std::abs(std::remainder(s.heading_in_plane, M_PI)) / limits.stair_heading_max_rad - 1.0);
    here = std::max(here, 1.0 - e);
    if (here > worst) worst = here, out.worst_time_s = s.t, out.worst_position = s.position, out.worst_plane = s.plane;
    ++out.samples;
  }
  return out;
}

}  // namespace planemap::runtime
