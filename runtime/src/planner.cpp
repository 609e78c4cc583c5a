#include "planemap/runtime/planner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "initial_guess.hpp"
#include "ipopt_solve.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/speed_limit.hpp"

namespace planemap::runtime {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Vec2 toPlane(const Plane& p, const Vec3& world) { return (p.world_from_plane.inverse() * world).head<2>(); }

}  // namespace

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
  if (o.min_segments_per_plane < 1) return bad("optimizer.min_segments_per_plane must be >= 1");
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
  if (!(o.check_tolerance >= 0)) return bad("optimizer.check_tolerance must be >= 0");
  if (!(o.max_turn_per_segment_rad > 0)) return bad("optimizer.max_turn_per_segment_rad must be > 0");
  if (!(o.guess_extra_clearance_m >= 0)) return bad("optimizer.guess_extra_clearance_m must be >= 0");
  if (!(o.guess_max_radius_m > 0)) return bad("optimizer.guess_max_radius_m must be > 0");
  if (o.max_iterations < 1) return bad("optimizer.max_iterations must be >= 1");
  if (!(o.stall_objective_change >= 0) || o.stall_iterations < 1) return bad("optimizer stall settings must be >= 0 and >= 1");
  if (!(o.tolerance > 0 && o.constraint_tolerance > 0)) return bad("optimizer tolerances must be > 0");
  if (o.lbfgs_history < 1) return bad("optimizer.lbfgs_history must be >= 1");
  if (!(c.locate.above_tolerance_m >= 0 && c.locate.below_tolerance_m >= 0)) return bad("locate tolerances must be >= 0");
  return Status::Ok();
}

Planner::Planner(const Map& map, PlannerConfig config) : map_(map), config_(std::move(config)) {
  const Status s = validatePlannerConfig(config_);
  if (!s.ok()) throw Error(s);
}

PlanResult Planner::plan(const Query& q) const {
  PlanResult result;
  auto fail = [&](PlanStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    return result;
  };
  if (map_.planes.empty()) return fail(PlanStatus::kInvalidInput, "the map has no planes");
  if (!q.start.position.allFinite() || !std::isfinite(q.start.yaw_rad) || !std::isfinite(q.start_v_mps) ||
      !std::isfinite(q.start_omega_radps))
    return fail(PlanStatus::kInvalidInput, "the start pose or state is not finite");
  if (!q.goal.position.allFinite() || !std::isfinite(q.goal.yaw_rad))
    return fail(PlanStatus::kInvalidInput, "the goal pose is not finite");
  if (Clock::now() > q.deadline) return fail(PlanStatus::kTimedOut, "the deadline had passed before planning started");

  // Locate.
  auto t0 = Clock::now();
  Location start, goal;
  const bool start_found = locate(map_, q.start.position, config_.locate, &start);
  const bool goal_found = locate(map_, q.goal.position, config_.locate, &goal);
  result.timings.locate_ms = msSince(t0);
  std::ostringstream where;
  if (!start_found) {
    where << "no plane under the start (" << q.start.position.transpose() << ")";
    return fail(PlanStatus::kStartOutsideMap, where.str());
  }
  if (!goal_found) {
    where << "no plane under the goal (" << q.goal.position.transpose() << ")";
    return fail(PlanStatus::kGoalOutsideMap, where.str());
  }

  // Search.
  t0 = Clock::now();
  SearchConfig search_config;
  search_config.clearance_m = config_.robot.safety_distance_m;
  search_config.endpoint_clearance_m = config_.robot.endpoint_clearance_fraction * config_.robot.safety_distance_m;
  const PlanStatus search_status = searchPath(map_, start, goal, search_config, &result.search);
  result.timings.search_ms = msSince(t0);
  if (search_status == PlanStatus::kStartOccupied)
    return fail(search_status, "the start is inside an obstacle or closer than the safety distance to one");
  if (search_status == PlanStatus::kGoalOccupied)
    return fail(search_status, "the goal is inside an obstacle or closer than the safety distance to one");
  if (search_status != PlanStatus::kOk)
    return fail(search_status, "no path: the start's plane " + std::to_string(start.plane) + " and the goal's plane " +
                                   std::to_string(goal.plane) + " are not connected through the plane graph");
  result.planes = result.search.planes;
  if (Clock::now() > q.deadline) return fail(PlanStatus::kTimedOut, "the deadline passed during the search");

  // The plane parts as polylines in their planes' frames.
  t0 = Clock::now();
  const SearchResult& sr = result.search;
  const std::size_t parts = sr.planes.size();
  if (sr.vertices.size() + 1 != parts) return fail(PlanStatus::kOptimizationFailed, "internal: search parts disagree");
  MsProblemSpec spec;
  spec.planes = sr.planes;
  std::vector<double> eta0;
  for (int v : sr.vertices) {
    const GraphVertex& gv = map_.vertices[static_cast<std::size_t>(v)];
    const Connection& c = map_.connections[static_cast<std::size_t>(gv.connection)];
    spec.connections.push_back(gv.connection);
    const Vec3 d = c.endpoint1 - c.endpoint0;
    eta0.push_back(std::clamp((gv.position - c.endpoint0).dot(d) / std::max(1e-12, d.squaredNorm()), 0.0, 1.0));
  }
  GuessInput guess_input;
  guess_input.planes = sr.planes;
  guess_input.connections = spec.connections;
  guess_input.eta = eta0;
  guess_input.polylines.resize(parts);
  {
    std::size_t i = 0;
    for (std::size_t p = 0; p < parts; ++p) {
      const Plane& pl = map_.planes[static_cast<std::size_t>(sr.planes[p])];
      Vec2List& line = guess_input.polylines[p];
      line.push_back(p == 0 ? start.plane_xy : toPlane(pl, map_.vertices[static_cast<std::size_t>(sr.vertices[p - 1])].position));
      for (; i < sr.path.size() && sr.path_plane[i] == sr.planes[p]; ++i) line.push_back(toPlane(pl, sr.path[i]));
      line.push_back(p + 1 == parts ? goal.plane_xy : toPlane(pl, map_.vertices[static_cast<std::size_t>(sr.vertices[p])].position));
    }
  }
  const OptimizerConfig& oc = config_.optimizer;
  const RobotLimits& rl = config_.robot;
  const Plane& first = map_.planes[static_cast<std::size_t>(start.plane)];
  spec.start_xy = start.plane_xy;
  spec.goal_xy = goal.plane_xy;
  spec.start_theta = headingInPlane(first.world_from_plane, q.start.yaw_rad) + planeYawOffset(first.world_from_plane);
  spec.start_omega = q.start_omega_radps;
  spec.start_v = q.start_v_mps;
  guess_input.start_theta = spec.start_theta;
  guess_input.start_v = spec.start_v;
  guess_input.start_omega = spec.start_omega;
  guess_input.goal_yaw = q.goal.yaw_rad;
  const InitialGuess guess = makeInitialGuess(map_, guess_input, config_);
  spec.segments_per_part = guess.segments_per_part;
  spec.goal_theta = guess.goal_theta;
  IpoptOutcome outcome;
  // Solves from x0 with the given rows and evaluates the result: end-of-part error, trajectory
  // and its 50 Hz check.
  auto solve = [&](const OptimizerConfig& rows, const std::vector<double>* x_start) {
    MsProblem problem(map_, spec, rl, rows);
    result.segments = problem.numSegments();
    result.variables = problem.numVariables();
    result.constraints = problem.numConstraints();
    const std::vector<double> x0 = x_start ? *x_start : initialPoint(problem, guess);
    const int earlier_iterations = outcome.iterations;
    const KktSolverStats earlier_kkt = outcome.kkt;
    outcome = solveWithIpopt(problem, x0, rows, q.deadline);
    outcome.iterations += earlier_iterations;
    outcome.kkt.condensed_factorizations += earlier_kkt.condensed_factorizations;
    outcome.kkt.fallback_factorizations += earlier_kkt.fallback_factorizations;
    outcome.kkt.solves += earlier_kkt.solves;
    outcome.kkt.refinements += earlier_kkt.refinements;
    outcome.kkt.max_relative_residual = std::max(outcome.kkt.max_relative_residual, earlier_kkt.max_relative_residual);
    std::vector<double> g(static_cast<std::size_t>(problem.numConstraints()));
    problem.constraints(outcome.x.data(), g.data(), nullptr);
    result.equality_error_m = 0.0;
    for (int r = 0; r < problem.numConstraints(); ++r)
      if (problem.rowKind(r) == MsProblem::RowKind::kShooting)
        result.equality_error_m = std::max(result.equality_error_m, std::abs(g[static_cast<std::size_t>(r)]));
    result.trajectory = problem.trajectory(outcome.x.data());
    result.check = checkTrajectory(result.trajectory, map_, rl, 50.0);
    result.switch_gap_m = 0.0;  // the crossing point lifted onto the plane before and after
    const auto& segs = result.trajectory.segments();
    for (std::size_t k = 1; k < segs.size(); ++k) {
      if (segs[k].plane == segs[k - 1].plane) continue;
      const double t = segs[k].t0;
      result.switch_gap_m = std::max(result.switch_gap_m,
                                     (result.trajectory.sample(t - 1e-9).position - result.trajectory.sample(t + 1e-9).position).norm());
    }
  };
  solve(oc, nullptr);
  // The dynamics rows sit at every dynamics_node_stride-th node; where the trajectory between
  // them crosses a limit by more than repair_tolerance, solve again from this solution with
  // rows at every node.
  // If that solve does not finish (no convergence, or the deadline), the first solution stands.
  std::string repair_note;
  if (outcome.solved && oc.dynamics_node_stride > 1 && result.check.worstViolation() > oc.repair_tolerance) {
    OptimizerConfig every_node = oc;
    every_node.dynamics_node_stride = 1;
    const PlanResult first_result = result;
    const IpoptOutcome first_outcome = outcome;
    solve(every_node, &first_outcome.x);
    repair_note = " (solved again with rows at every node)";
    if (!outcome.solved || outcome.timed_out) {
      const int iterations = outcome.iterations;
      const KktSolverStats kkt = outcome.kkt;
      result = first_result;
      outcome = first_outcome;
      outcome.iterations = iterations;
      outcome.kkt = kkt;
      repair_note = " (a second solve with rows at every node did not finish)";
    }
  }
  result.timings.optimize_ms = msSince(t0);
  result.iterations = outcome.iterations;
  result.kkt = outcome.kkt;
  result.length_m = result.trajectory.length();
  result.duration_s = result.trajectory.duration();
  if (outcome.timed_out) return fail(PlanStatus::kTimedOut, "the deadline passed during the optimisation (" + std::to_string(outcome.iterations) + " Ipopt iterations)");
  // Where the last iterate is furthest from feasible: the shooting equalities (the trajectory
  // does not close) or the limits sampled at 50 Hz.
  auto furthest = [&]() {
    std::ostringstream w;
    if (result.equality_error_m > 0.01) w << "the trajectory does not close by " << result.equality_error_m << " m; ";
    w << result.check.describeWorst();
    return w.str();
  };
  if (!outcome.solved)
    return fail(PlanStatus::kOptimizationFailed, "trajectory optimisation failed: " + outcome.message + "; at its last iterate " + furthest());
  if (result.check.worstViolation() > oc.check_tolerance)
    return fail(PlanStatus::kConstraintViolated, "the optimised trajectory crosses a limit between its nodes: " +
                                                     result.check.describeWorst() + repair_note);
  std::ostringstream msg;
  msg << "planned over " << parts << (parts == 1 ? " plane" : " planes") << "; ";
  if (result.check.worstViolation() == 0.0) msg << "every constraint holds at 50 Hz";
  else msg << "worst sampled constraint use " << (1.0 + result.check.worstViolation()) * 100.0 << "% (" << result.check.worstName() << ")";
  msg << repair_note;
  if (result.switch_gap_m > 0.01) msg << "; a plane switch jumps " << result.switch_gap_m << " m (a seam the map gives no meeting point on)";
  result.status = PlanStatus::kOk;
  result.message = msg.str();
  return result;
}

}  // namespace planemap::runtime
