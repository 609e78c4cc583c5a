#include <cmath>
#include <string>

#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/planner.hpp"

namespace planemap::runtime {

Status validatePlannerConfig(const PlannerConfig& c) {
  auto bad = [](const std::string& what) { return Status(StatusCode::kInvalidArgument, "planner config: " + what); };
  const RobotLimits& r = c.robot;
  const OptimizerConfig& o = c.optimizer;
  if (!(r.v_max_mps > 0)) return bad("robot.v_max_mps must be > 0");
  if (!(r.omega_max_radps > 0)) return bad("robot.omega_max_radps must be > 0");
  if (!(r.accel_max_mps2 > 0)) return bad("robot.accel_max_mps2 must be > 0");
  if (!(r.min_speed_ratio > 0 && r.min_speed_ratio <= 1)) return bad("robot.min_speed_ratio must be in (0, 1]");
  if (!(r.rising_speed_ratio_at_30deg > 0 && r.rising_speed_ratio_at_30deg <= 1))
    return bad("robot.rising_speed_ratio_at_30deg must be in (0, 1]");
  if (!(r.declining_speed_ratio_at_30deg > 0 && r.declining_speed_ratio_at_30deg <= 1))
    return bad("robot.declining_speed_ratio_at_30deg must be in (0, 1]");
  if (!(r.stair_heading_max_rad > 0 && r.stair_heading_max_rad < M_PI / 2))
    return bad("robot.stair_heading_max_rad must be in (0, pi/2)");
  if (!(r.safety_distance_m > 0)) return bad("robot.safety_distance_m must be > 0");
  if (!(r.endpoint_clearance_fraction > 0 && r.endpoint_clearance_fraction <= 1))
    return bad("robot.endpoint_clearance_fraction must be in (0, 1]");
  if (!(o.segment_length_m > 0)) return bad("optimizer.segment_length_m must be > 0");
  if (!(o.max_segment_length_m >= o.segment_length_m)) return bad("optimizer.max_segment_length_m must be >= segment_length_m");
  if (o.dynamics_node_stride < 1) return bad("optimizer.dynamics_node_stride must be >= 1");
  if (o.esdf_curvature_stencil_cells < 0 || o.esdf_curvature_stencil_cells > 20)
    return bad("optimizer.esdf_curvature_stencil_cells must be in [0, 20]");
  if (o.min_segments_per_plane < 1) return bad("optimizer.min_segments_per_plane must be >= 1");
  if (o.max_segments < 1 || o.max_segments > 1000000) return bad("optimizer.max_segments must be in 1 .. 1e6");
  if (o.simpson_intervals < 2 || o.simpson_intervals % 2 || o.simpson_intervals > kMaxSimpsonIntervals)
    return bad("optimizer.simpson_intervals must be even, >= 2 and <= " + std::to_string(kMaxSimpsonIntervals));
  if (!(o.jerk_weight_yaw >= 0 && o.jerk_weight_arc >= 0 && o.jerk_weight_yaw + o.jerk_weight_arc > 0))
    return bad("optimizer jerk weights must be >= 0 and not both 0");
  if (!(o.time_weight > 0)) return bad("optimizer.time_weight must be > 0");
  if (!(o.clearance_margin_m >= 0)) return bad("optimizer.clearance_margin_m must be >= 0");
  if (!(o.max_switch_gap_m >= 0)) return bad("optimizer.max_switch_gap_m must be >= 0");
  if (!(o.constraint_margin >= 0 && o.constraint_margin < 0.5)) return bad("optimizer.constraint_margin must be in [0, 0.5)");
  if (!(o.min_segment_duration_s > 0 && o.max_segment_duration_s > o.min_segment_duration_s))
    return bad("optimizer segment durations must satisfy 0 < min < max");
  if (!(o.nominal_speed_fraction > 0 && o.nominal_speed_fraction <= 1))
    return bad("optimizer.nominal_speed_fraction must be in (0, 1]");
  // No config makes ok mean less: every sampled limit within 1 % (issue 16, item 8).
  if (!(o.check_tolerance >= 0 && o.check_tolerance <= 0.01)) return bad("optimizer.check_tolerance must be in [0, 0.01]");
  if (!(o.max_turn_per_segment_rad > 0)) return bad("optimizer.max_turn_per_segment_rad must be > 0");
  if (!(o.guess_extra_clearance_m >= 0)) return bad("optimizer.guess_extra_clearance_m must be >= 0");
  if (!(o.guess_max_radius_m > 0)) return bad("optimizer.guess_max_radius_m must be > 0");
  if (!(o.guess_switch_turn_rad > 0)) return bad("optimizer.guess_switch_turn_rad must be > 0");
  if (!(o.narrow_segment_length_m > 0)) return bad("optimizer.narrow_segment_length_m must be > 0");
  if (!(o.narrow_room_reach_m >= 0)) return bad("optimizer.narrow_room_reach_m must be >= 0");
  if (!(o.narrow_floor_reach_m >= 0)) return bad("optimizer.narrow_floor_reach_m must be >= 0");
  if (!(o.narrow_floor_relief >= 0 && o.narrow_floor_relief < 1)) return bad("optimizer.narrow_floor_relief must be in [0, 1)");
  if (o.max_iterations < 1) return bad("optimizer.max_iterations must be >= 1");
  if (!(o.stall_objective_change >= 0) || o.stall_iterations < 1) return bad("optimizer stall settings must be >= 0 and >= 1");
  if (!(o.tolerance > 0 && o.constraint_tolerance > 0)) return bad("optimizer tolerances must be > 0");
  if (o.lbfgs_history < 1) return bad("optimizer.lbfgs_history must be >= 1");
  if (!(o.warm_mu_init > 0)) return bad("optimizer.warm_mu_init must be > 0");
  if (o.warm_stall_iterations < 1) return bad("optimizer.warm_stall_iterations must be >= 1");
  if (!(o.replan_max_offset_m >= 0 && o.replan_max_yaw_offset_rad >= 0)) return bad("optimizer replan offsets must be >= 0");
  if (!(c.locate.above_tolerance_m >= 0 && c.locate.below_tolerance_m >= 0)) return bad("locate tolerances must be >= 0");
  return Status::Ok();
}

}  // namespace planemap::runtime
