#pragma once
// Everything the planner can be told, with defaults and units in the names. The YAML adapter
// for these structs lives with the planemap-plan CLI (runtime/tools), so the library itself
// needs no YAML parser.
#include "planemap/runtime/locate.hpp"

namespace planemap::runtime {

/// What the robot can do (Sec. IV-D of the paper).
struct RobotLimits {
  double v_max_mps = 1.0;          ///< forward speed limit on level ground [m/s]
  double omega_max_radps = 1.0;    ///< turn rate limit when turning in place, ω_M [rad/s]
  double accel_max_mps2 = 1.0;     ///< tangential acceleration limit |dv/dt| [m/s^2]
  /// Speed ratios r(ψ) of Eq. vmax, as the fraction of v_max allowed straight up (rising) or
  /// straight down (declining) a plane of 30° inclination; linear in the inclination ψ between
  /// 1 on level ground and this value at 30°, clamped to [min_speed_ratio, 1].
  double rising_speed_ratio_at_30deg = 0.6;
  double declining_speed_ratio_at_30deg = 0.5;
  double min_speed_ratio = 0.1;
  double stair_heading_max_rad = 0.1745;  ///< θ_s: on stairs the heading stays this close to the ascent line [rad]
  double safety_distance_m = 0.3;         ///< d_s: ESDF at the robot's centre stays above this [m]
  /// A start or goal this fraction of d_s from an obstacle is still accepted (a robot that
  /// drifted off its plan can replan out of the zone); closer is start/goal occupied.
  double endpoint_clearance_fraction = 0.9;
};

/// How the MS trajectory is laid out and solved.
struct OptimizerConfig {
  double segment_length_m = 1.5;    ///< about this much path per polynomial segment [m]
  int dynamics_node_stride = 2;     ///< speed, coupling, acceleration and stair rows at every this-th node
  double repair_tolerance = 0.005;  ///< a 50 Hz check finding a limit crossed by more than this fraction
                                    ///< solves again from that solution with the crossed rows twice as
                                    ///< dense, up to three times (Planner::optimise)
  double check_tolerance = 0.01;    ///< a plan is ok only if every limit holds at 50 Hz to this fraction;
                                    ///< beyond it the result is constraint_violated, naming which and where
  double max_segment_length_m = 2.0;  ///< no segment may grow longer than this [m]
  int min_segments_per_plane = 2;   ///< each plane's part has at least this many segments
  int max_segments = 5000;          ///< a route needing more segments than this is refused (problem_too_large)
                                    ///< before its problem is built: it bounds the planner's memory and time
  int simpson_intervals = 16;       ///< Simpson intervals per segment (even); constraints are imposed at its nodes
  double jerk_weight_yaw = 0.33;    ///< W_θθ of the objective [s^5/rad^2]
  double jerk_weight_arc = 1.0;     ///< W_ss of the objective [s^5/m^2]
  double time_weight = 20.0;        ///< ε_T, weight of the duration [1/s]
  double constraint_margin = 0.03;  ///< constraints are imposed this fraction inside the limits, so that
                                    ///< the trajectory between the nodes stays within them
  double clearance_margin_m = 0.03; ///< the nodes keep d_s plus this from obstacles, for the same reason [m]
  double max_switch_gap_m = 0.005;  ///< the robot switches planes where the two lie at most this apart (all of a crease, a stretch of a seam) [m]
  double min_segment_duration_s = 0.2;  ///< [s]
  double max_segment_duration_s = 4.0;  ///< [s]; with max_segment_length_m it bounds the node spacing
  double nominal_speed_fraction = 0.5;  ///< the initial guess drives at this fraction of the limit
  double max_turn_per_segment_rad = 2.0;  ///< the initial layout gives a segment at most this much turning
                                           ///< (and at most segment_length_m of travel) [rad]
  double guess_extra_clearance_m = 0.1;   ///< the initial path keeps d_s + clearance_margin_m + this where the
                                           ///< searched path has that much room [m]
  double guess_max_radius_m = 1.0;        ///< the initial path's corners are arcs of at most this radius [m]
  /// Narrow passages: where the initial path has less room than d_s + clearance_margin_m within
  /// narrow_floor_reach_m (a door or landing whose best cells keep barely d_s: no point there
  /// keeps d_s + margin from both sides), its segments are at most narrow_segment_length_m long,
  /// with knots where such a stretch begins and ends [m] ...
  double narrow_segment_length_m = 0.5;
  double narrow_floor_reach_m = 0.3;
  /// The room a point of the initial path has: the largest ESDF within this to either side of
  /// it, normal to the path (a grid path hugging a corner at d_s has room beside it) [m]
  double narrow_room_reach_m = 0.2;
  /// ... and a segment whose path has less room than d_s + clearance_margin_m within half the
  /// reach asks its clearance rows only for that room (at least d_s, except next to a
  /// start or goal inside d_s), less this × check_tolerance × d_s (Ipopt's interior; the 50 Hz
  /// check still wants d_s within check_tolerance). Its arc length is bounded by
  /// narrow_segment_length_m (or its guess's), so that its knots stay where the rows are dense.
  double narrow_floor_relief = 0.25;
  /// Where a part's initial path leaves its crossing point more than this off the heading the
  /// part before arrives with, the initial guess stops there and turns in place [rad]
  double guess_switch_turn_rad = 0.5;
  int max_iterations = 500;
  double stall_objective_change = 1e-3;  ///< stop once the objective changes by less than this fraction ...
  int stall_iterations = 2;              ///< ... for this many feasible iterates in a row
  double tolerance = 1e-5;              ///< Ipopt's tol
  double constraint_tolerance = 1e-5;   ///< Ipopt's constr_viol_tol [m, normalised constraints]
  /// The clearance rows' curvature in the Hessian: the ESDF's second derivative by central
  /// differences of its gradient over ± this many cells (the bilinear field kinks at every cell
  /// edge); 0 (the default): left out, the field taken as linear at each iterate. 2 plans more
  /// random-building queries but takes more iterations on some routes (docs/runtime.md).
  int esdf_curvature_stencil_cells = 0;
  bool convex_hessian = true;           ///< each segment's Hessian block with its negative eigenvalues flipped (positive semidefinite)
  bool exact_hessian = true;            ///< Newton steps with the analytic Hessian; false: Ipopt's limited-memory approximation
  int lbfgs_history = 6;                ///< limited-memory Hessian history
  bool condensed_kkt = true;            ///< Ipopt's KKT systems condensed and factorised without pivoting in
                                        ///< time order (MUMPS where that fails); false: MUMPS for all
  double kkt_pivot_tolerance = 1e-13;   ///< a condensed pivot below this fraction of its row's largest entry
                                        ///< fails the factorisation (MUMPS takes that matrix)
  bool print_ipopt = false;             ///< Ipopt's own log on stdout
  double warm_mu_init = 1e-5;           ///< a warm-started replan starts Ipopt's barrier here
  int warm_stall_iterations = 2;        ///< ... and stops after this many feasible, stalled iterates in a row
  bool warm_monotone_barrier = true;    ///< ... and holds the barrier at warm_mu_init (Ipopt's monotone strategy)
                                        ///< instead of choosing it anew at every iteration (the adaptive oracle)
  double replan_max_offset_m = 0.3;     ///< Planner::replan shifts the previous solution only when the start lies
                                        ///< this close to the previous trajectory (and on its plane) [m] ...
  double replan_max_yaw_offset_rad = 0.35;  ///< ... and heads this close to it [rad]; else it plans afresh
};

struct PlannerConfig {
  LocateConfig locate;
  RobotLimits robot;
  OptimizerConfig optimizer;
};

}  // namespace planemap::runtime
