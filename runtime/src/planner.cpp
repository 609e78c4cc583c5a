#include "planemap/runtime/planner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ipopt_solve.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/speed_limit.hpp"

namespace planemap::runtime {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// A polyline in a plane's frame with its cumulative arc length.
struct Polyline {
  Vec2List points;
  std::vector<double> cum;
  void finish() {
    cum.assign(points.size(), 0.0);
    for (std::size_t i = 1; i < points.size(); ++i) cum[i] = cum[i - 1] + (points[i] - points[i - 1]).norm();
  }
  double length() const { return cum.empty() ? 0.0 : cum.back(); }
  Vec2 at(double s) const {
    if (points.size() == 1 || s <= 0.0) return points.front();
    if (s >= length()) return points.back();
    const std::size_t i = static_cast<std::size_t>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
    const double span = cum[i] - cum[i - 1];
    const double f = span > 0.0 ? (s - cum[i - 1]) / span : 0.0;
    return points[i - 1] + f * (points[i] - points[i - 1]);
  }
};

Vec2 toPlane(const Plane& p, const Vec3& world) { return (p.world_from_plane.inverse() * world).head<2>(); }

double unwrapNear(double angle, double reference) { return reference + std::remainder(angle - reference, 2.0 * M_PI); }

/// A knot of the initial guess: position in its plane's frame, θ, arc length s, speed v.
struct Knot {
  Vec2 xy;
  double theta, s, v;
};

/// The initial guess along the searched path: knots at equal arc length in each part, headings
/// along the path, a nominal speed under the plane's slope limit. Sets spec->goal_theta to the
/// goal yaw unwrapped next to the path's last heading.
std::vector<Knot> guessKnots(const Map& map, const std::vector<int>& planes, const std::vector<Polyline>& lines,
                             const std::vector<int>& segments_per_part, const PlannerConfig& config, double goal_yaw,
                             MsProblemSpec* spec) {
  const OptimizerConfig& oc = config.optimizer;
  const RobotLimits& rl = config.robot;
  std::vector<Knot> knots;
  for (std::size_t p = 0; p < planes.size(); ++p) {
    const Plane& pl = map.planes[static_cast<std::size_t>(planes[p])];
    const double yaw_offset = planeYawOffset(pl.world_from_plane);
    const double ratio = std::min(slopeRatio(rl.rising_speed_ratio_at_30deg, rl.min_speed_ratio, pl.inclination_rad),
                                  slopeRatio(rl.declining_speed_ratio_at_30deg, rl.min_speed_ratio, pl.inclination_rad));
    const double v_nom = oc.nominal_speed_fraction * rl.v_max_mps * std::sqrt(ratio);
    const Polyline& line = lines[p];
    const int m = segments_per_part[p];
    const double L = line.length(), delta = std::min(0.5, 0.25 * L);
    Vec2 previous = line.points.front();  // the part's first knot, in this plane's frame
    for (int j = (p == 0 ? 0 : 1); j <= m; ++j) {
      const double s = L * j / m;
      const Vec2 dir = line.at(s + delta) - line.at(s - delta);
      Knot k;
      k.xy = line.at(s);
      k.theta = dir.norm() > 1e-9 ? std::atan2(dir.y(), dir.x()) + yaw_offset : (knots.empty() ? spec->start_theta : knots.back().theta);
      k.v = v_nom;
      k.s = knots.empty() ? 0.0 : knots.back().s + (k.xy - previous).norm();
      previous = k.xy;
      knots.push_back(k);
    }
  }
  knots.front().theta = spec->start_theta;
  knots.front().v = spec->start_v;
  for (std::size_t k = 1; k < knots.size(); ++k) knots[k].theta = unwrapNear(knots[k].theta, knots[k - 1].theta);
  const Plane& last = map.planes[static_cast<std::size_t>(planes.back())];
  spec->goal_theta = unwrapNear(headingInPlane(last.world_from_plane, goal_yaw) + planeYawOffset(last.world_from_plane),
                                knots.size() > 1 ? knots[knots.size() - 2].theta : spec->start_theta);
  knots.back().theta = spec->goal_theta;
  knots.back().v = 0.0;
  return knots;
}

/// The NLP's starting point from the knots: durations from length and turning (longer for the
/// first and last segment, which speed up and slow down), yaw rates from neighbouring knots.
std::vector<double> initialGuess(const MsProblem& problem, const std::vector<Knot>& knots, const std::vector<double>& eta0,
                                 const PlannerConfig& config) {
  const OptimizerConfig& oc = config.optimizer;
  const RobotLimits& rl = config.robot;
  const MsProblemSpec& spec = problem.spec();
  std::vector<double> x0(static_cast<std::size_t>(problem.numVariables()), 0.0);
  std::vector<double> T(static_cast<std::size_t>(problem.numSegments()));
  for (int k = 0; k < problem.numSegments(); ++k) {
    const Knot& a = knots[static_cast<std::size_t>(k)];
    const Knot& b = knots[static_cast<std::size_t>(k + 1)];
    const double v_nom = std::max(b.v, a.v) > 0 ? std::max(a.v, b.v) : 0.5 * rl.v_max_mps;
    double t = (b.s - a.s) / v_nom + std::abs(b.theta - a.theta) / (0.5 * rl.omega_max_radps);
    if (k == 0 || k + 1 == problem.numSegments()) t += (b.s - a.s) / v_nom;  // speeding up, slowing down
    T[static_cast<std::size_t>(k)] = std::clamp(t, oc.min_segment_duration_s * 2, oc.max_segment_duration_s / 2);
    x0[static_cast<std::size_t>(problem.durationVar(k))] = T[static_cast<std::size_t>(k)];
  }
  for (int k = 0; k < problem.numKnots(); ++k) {
    const Knot& kn = knots[static_cast<std::size_t>(k)];
    x0[static_cast<std::size_t>(problem.knotVar(k, 0))] = kn.theta;
    x0[static_cast<std::size_t>(problem.knotVar(k, 3))] = kn.s;
    x0[static_cast<std::size_t>(problem.knotVar(k, 4))] = kn.v;
    if (k > 0 && k + 1 < problem.numKnots()) {
      const double dt = T[static_cast<std::size_t>(k - 1)] + T[static_cast<std::size_t>(k)];
      x0[static_cast<std::size_t>(problem.knotVar(k, 1))] = (knots[static_cast<std::size_t>(k + 1)].theta - knots[static_cast<std::size_t>(k - 1)].theta) / dt;
    }
    if (problem.positionVar(k) >= 0) {
      x0[static_cast<std::size_t>(problem.positionVar(k))] = kn.xy.x();
      x0[static_cast<std::size_t>(problem.positionVar(k)) + 1] = kn.xy.y();
    }
  }
  x0[static_cast<std::size_t>(problem.knotVar(0, 1))] = spec.start_omega;
  for (std::size_t sw = 0; sw < eta0.size(); ++sw) {  // the graph's vertex, kept where the planes meet
    double lo = 0.0, hi = 1.0;
    problem.etaRange(static_cast<int>(sw), &lo, &hi);
    x0[static_cast<std::size_t>(problem.etaVar(static_cast<int>(sw)))] = std::clamp(eta0[sw], lo, hi);
  }

  return x0;
}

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
  std::vector<Polyline> lines(parts);
  {
    std::size_t i = 0;
    for (std::size_t p = 0; p < parts; ++p) {
      const Plane& pl = map_.planes[static_cast<std::size_t>(sr.planes[p])];
      Polyline& line = lines[p];
      line.points.push_back(p == 0 ? start.plane_xy : toPlane(pl, map_.vertices[static_cast<std::size_t>(sr.vertices[p - 1])].position));
      for (; i < sr.path.size() && sr.path_plane[i] == sr.planes[p]; ++i) line.points.push_back(toPlane(pl, sr.path[i]));
      line.points.push_back(p + 1 == parts ? goal.plane_xy
                                           : toPlane(pl, map_.vertices[static_cast<std::size_t>(sr.vertices[p])].position));
      line.finish();
    }
  }
  const OptimizerConfig& oc = config_.optimizer;
  const RobotLimits& rl = config_.robot;
  for (const Polyline& line : lines) {
    const int n = static_cast<int>(std::ceil(line.length() / oc.segment_length_m));
    spec.segments_per_part.push_back(std::max(oc.min_segments_per_plane, n));
  }
  const Plane& first = map_.planes[static_cast<std::size_t>(start.plane)];
  spec.start_xy = start.plane_xy;
  spec.goal_xy = goal.plane_xy;
  spec.start_theta = headingInPlane(first.world_from_plane, q.start.yaw_rad) + planeYawOffset(first.world_from_plane);
  spec.start_omega = q.start_omega_radps;
  spec.start_v = q.start_v_mps;

  const std::vector<Knot> knots = guessKnots(map_, sr.planes, lines, spec.segments_per_part, config_, q.goal.yaw_rad, &spec);
  IpoptOutcome outcome;
  // Solves from x0 with the given rows and evaluates the result: end-of-part error, trajectory
  // and its 50 Hz check.
  auto solve = [&](const OptimizerConfig& rows, const std::vector<double>* x_start) {
    MsProblem problem(map_, spec, rl, rows);
    result.segments = problem.numSegments();
    result.variables = problem.numVariables();
    result.constraints = problem.numConstraints();
    const std::vector<double> x0 = x_start ? *x_start : initialGuess(problem, knots, eta0, config_);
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
  if (!outcome.solved) return fail(PlanStatus::kOptimizationFailed, "trajectory optimisation failed: " + outcome.message);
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
