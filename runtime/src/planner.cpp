#include "planemap/runtime/planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <time.h>

#include "initial_guess.hpp"
#include "ipopt_solve.hpp"
#include "planemap/common/map_explain.hpp"
#include "warm_start.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/speed_limit.hpp"

namespace planemap::runtime {
namespace {

using Clock = std::chrono::steady_clock;

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f %%", 100.0 * fraction);
  return buf;
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// CPU time of the calling thread [ms].
double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

/// How many times a solution whose 50 Hz check finds a limit crossed is solved again with
/// denser rows (Planner::optimise).
constexpr int kMaxRepairSolves = 3;

Vec2 toPlane(const Plane& p, const Vec3& world) { return (p.world_from_plane.inverse() * world).head<2>(); }

PlanStop stopOf(const Query& q) {
  PlanStop stop;
  stop.deadline = q.deadline;
  stop.cancel = q.cancel;
  return stop;
}

}  // namespace

struct Planner::Start {
  const InitialGuess* guess = nullptr;  // a cold start, or
  const WarmStart* warm = nullptr;      // the previous solution shifted to the new start
  const Shift* shift = nullptr;
  const ShiftedStart* at = nullptr;
};

Planner::Planner(const Map& map, PlannerConfig config) : map_(map), config_(std::move(config)) {
  const Status s = validatePlannerConfig(config_);
  if (!s.ok()) throw Error(s);
}

namespace {

/// Why the start state is beyond any limit the robot keeps ("" if it is not): refused up front
/// (Ipopt took seconds to fail on a start at 50 m/s). The 50 Hz check's tolerance is allowed,
/// so a replan from a state of an ok plan always passes.
std::string absurdStartState(const Query& q, const PlannerConfig& config) {
  const double slack = 1.0 + config.optimizer.check_tolerance;
  char buf[160];
  if (std::abs(q.start_v_mps) > config.robot.v_max_mps * slack) {
    std::snprintf(buf, sizeof(buf), "the start speed %.3g m/s is beyond robot.v_max_mps = %.3g m/s", q.start_v_mps,
                  config.robot.v_max_mps);
    return buf;
  }
  if (std::abs(q.start_omega_radps) > config.robot.omega_max_radps * slack) {
    std::snprintf(buf, sizeof(buf), "the start turn rate %.3g rad/s is beyond robot.omega_max_radps = %.3g rad/s",
                  q.start_omega_radps, config.robot.omega_max_radps);
    return buf;
  }
  return "";
}

}  // namespace

PlanResult Planner::plan(const Query& q) const {
  PlanResult result;
  auto fail = [&](PlanStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.decided_at = Clock::now();
    return result;
  };
  const PlanStop stop = stopOf(q);
  if (map_.planes.empty()) return fail(PlanStatus::kInvalidInput, "the map has no planes");
  if (!q.start.position.allFinite() || !std::isfinite(q.start.yaw_rad) || !std::isfinite(q.start_v_mps) ||
      !std::isfinite(q.start_omega_radps))
    return fail(PlanStatus::kInvalidInput, "the start pose or state is not finite");
  if (!q.goal.position.allFinite() || !std::isfinite(q.goal.yaw_rad))
    return fail(PlanStatus::kInvalidInput, "the goal pose is not finite");
  const std::string absurd = absurdStartState(q, config_);
  if (!absurd.empty()) return fail(PlanStatus::kInvalidInput, absurd);
  if (const PlanStatus s = stop.check(); s != PlanStatus::kOk)
    return fail(s, s == PlanStatus::kTimedOut ? "the deadline had passed before planning started"
                                              : "cancelled before planning started");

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
  const PlanStatus search_status = searchPath(map_, start, goal, search_config, &result.search, stop);
  result.timings.search_ms = msSince(t0);
  if (search_status == PlanStatus::kTimedOut || search_status == PlanStatus::kCancelled)
    return fail(search_status, stopMessage(search_status, "during the search"));
  if (search_status == PlanStatus::kStartOccupied)
    return fail(search_status, "the start is inside an obstacle or closer than the safety distance to one");
  if (search_status == PlanStatus::kGoalOccupied)
    return fail(search_status, "the goal is inside an obstacle or closer than the safety distance to one");
  if (search_status == PlanStatus::kNoValidPath) {
    // Why: the nearest pair of planes on the way that touch but are not joined.
    ExplainConfig ec;
    ec.safety_distance_m = config_.robot.safety_distance_m;
    const RouteExplanation why = explainRoute(map_, start.plane, goal.plane, ec);
    return fail(search_status, "no path: " + (why.joined ? "the start's plane " + std::to_string(start.plane) +
                                                               " and the goal's plane " + std::to_string(goal.plane) +
                                                               " are joined, but no in-plane path keeps the clearance"
                                                         : why.summary));
  }
  if (search_status != PlanStatus::kOk) return fail(search_status, "no path");
  result.planes = result.search.planes;
  if (const PlanStatus s = stop.check(); s != PlanStatus::kOk) return fail(s, stopMessage(s, "during the search"));

  // The plane parts as polylines in their planes' frames.
  t0 = Clock::now();
  const double cpu0 = threadCpuMs();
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
  const auto guess0 = Clock::now();
  const InitialGuess guess = makeInitialGuess(map_, guess_input, config_, stop);
  result.timings.guess_ms = msSince(guess0);
  const PlanStatus after_guess = guess.stopped != PlanStatus::kOk ? guess.stopped : stop.check();
  if (after_guess != PlanStatus::kOk) {
    result.timings.optimize_ms = msSince(t0);
    return fail(after_guess, stopMessage(after_guess, "while the initial guess was made"));
  }
  if (guess.too_many_segments > 0.0) {
    char need[32];
    std::snprintf(need, sizeof(need), "%.3g", guess.too_many_segments);
    return fail(PlanStatus::kProblemTooLarge, std::string("the route would need at least ") + need +
                                                 " segments, above optimizer.max_segments = " +
                                                 std::to_string(config_.optimizer.max_segments));
  }
  spec.segments_per_part = guess.segments_per_part;
  spec.goal_theta = guess.goal_theta;
  spec.clearance_floor_m = guess.clearance_floor_m;
  spec.max_length_m = guess.max_length_m;
  Start from;
  from.guess = &guess;
  optimise(q, spec, from, &result);
  result.timings.optimize_ms = msSince(t0);
  result.timings.optimize_cpu_ms = threadCpuMs() - cpu0;
  return result;
}

PlanResult Planner::replan(const Query& q, const PlanResult& previous) const {
  const WarmStart* w = previous.warm_start.get();
  const OptimizerConfig& oc = config_.optimizer;
  auto same = [](const Pose& a, const Pose& b) {
    return (a.position - b.position).norm() < 1e-6 && std::abs(std::remainder(a.yaw_rad - b.yaw_rad, 2 * M_PI)) < 1e-6;
  };
  if (!w || w->map != &map_ || previous.status != PlanStatus::kOk || !same(w->goal, q.goal) ||
      !q.start.position.allFinite() || !std::isfinite(q.start.yaw_rad) || !std::isfinite(q.start_v_mps) ||
      !std::isfinite(q.start_omega_radps) || !absurdStartState(q, config_).empty() || stopOf(q).stopped())
    return plan(q);
  const auto t0 = Clock::now();
  const double cpu0 = threadCpuMs();
  // Where the start lies on the previous trajectory: the nearest of its samples at 20 Hz, then
  // refined to 1 ms by golden-section search around it.
  const Trajectory& traj = previous.trajectory;
  auto distance = [&](double t) { return (traj.sample(t).position - q.start.position).squaredNorm(); };
  const int n = std::max(1, static_cast<int>(std::ceil(traj.duration() * 20.0)));
  int best = 0;
  for (int i = 1; i <= n; ++i)
    if (distance(traj.duration() * i / n) < distance(traj.duration() * best / n)) best = i;
  double lo = traj.duration() * std::max(0, best - 1) / n, hi = traj.duration() * std::min(n, best + 1) / n;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  while (hi - lo > 1e-3) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (distance(a) < distance(b)) hi = b;
    else lo = a;
  }
  const double t_on = 0.5 * (lo + hi);
  const State on = traj.sample(t_on);
  const Plane& plane = map_.planes[static_cast<std::size_t>(on.plane)];
  const Vec3 local = plane.world_from_plane.inverse() * q.start.position;
  ShiftedStart at;
  at.t0 = t_on;
  at.xy = local.head<2>();
  // θ of the start heading, unwrapped next to the trajectory's θ there.
  const double theta_traj = on.heading_in_plane + planeYawOffset(plane.world_from_plane);
  const double theta_start = headingInPlane(plane.world_from_plane, q.start.yaw_rad) + planeYawOffset(plane.world_from_plane);
  at.theta = theta_traj + std::remainder(theta_start - theta_traj, 2 * M_PI);
  at.omega = q.start_omega_radps;
  at.v = q.start_v_mps;
  const double heading_off = std::abs(std::remainder(q.start.yaw_rad - on.yaw, 2 * M_PI));
  MsProblemSpec spec;
  Shift shift;
  if (std::sqrt(distance(t_on)) > oc.replan_max_offset_m || heading_off > oc.replan_max_yaw_offset_rad ||
      std::abs(local.z()) > config_.locate.above_tolerance_m + config_.locate.below_tolerance_m ||
      !shiftSpec(*w, at, oc.min_segment_duration_s, &spec, &shift))
    return plan(q);
  PlanResult result;
  result.search = previous.search;
  result.planes = spec.planes;
  Start from;
  from.warm = w;
  from.shift = &shift;
  from.at = &at;
  optimise(q, spec, from, &result);
  result.timings.optimize_ms = msSince(t0);
  result.timings.optimize_cpu_ms = threadCpuMs() - cpu0;
  if (result.status != PlanStatus::kOk && result.status != PlanStatus::kTimedOut &&
      result.status != PlanStatus::kCancelled) {
    PlanResult cold = plan(q);  // the shifted solution did not end ok: from scratch
    cold.timings.optimize_ms += result.timings.optimize_ms;
    cold.timings.optimize_cpu_ms += result.timings.optimize_cpu_ms;
    return cold;
  }
  result.warm_started = true;
  return result;
}

void Planner::optimise(const Query& q, const MsProblemSpec& spec, const Start& start, PlanResult* out) const {
  PlanResult& result = *out;
  const OptimizerConfig& oc = config_.optimizer;
  const RobotLimits& rl = config_.robot;
  const std::size_t parts = spec.planes.size();
  const PlanStop stop = stopOf(q);
  IpoptOutcome outcome;
  std::shared_ptr<const MsProblem> solved;  // the problem of the outcome, for a later replan
  std::string timed_out_while = "during the optimisation";  // where the deadline passed (or the cancel came)
  // Solves from a starting point with the given rows and evaluates the result: end-of-part
  // error, trajectory and its 50 Hz check. The stop condition is checked after the problem is
  // built and after its starting point is computed (Ipopt checks it every iteration and while
  // waiting for the MUMPS lock); once it says stop nothing more is evaluated.
  auto solve = [&](const OptimizerConfig& rows, const std::vector<double>* x_start) {
    const auto build0 = Clock::now();
    auto halt = [&](PlanStatus why, const char* where) {
      result.timings.build_ms += msSince(build0);
      outcome.solved = false;
      outcome.stopped = why;
      timed_out_while = where;
    };
    if (const PlanStatus s = stop.check(); s != PlanStatus::kOk) return halt(s, "before the problem was built");
    auto problem_ptr = std::make_shared<MsProblem>(map_, spec, rl, rows);
    const MsProblem& problem = *problem_ptr;
    result.segments = problem.numSegments();
    result.variables = problem.numVariables();
    result.constraints = problem.numConstraints();
    if (const PlanStatus s = stop.check(); s != PlanStatus::kOk) return halt(s, "while the problem was built");
    IpoptStart ipopt_start;
    if (x_start) ipopt_start.x = *x_start;
    else if (start.guess) ipopt_start.x = initialPoint(problem, *start.guess);
    else ipopt_start = shiftedPoint(*start.warm, *start.shift, *start.at, problem);
    if (const PlanStatus s = stop.check(); s != PlanStatus::kOk)
      return halt(s, "while the problem's starting point was computed");
    result.timings.build_ms += msSince(build0);
    const int earlier_iterations = outcome.iterations;
    const KktSolverStats earlier_kkt = outcome.kkt;
    outcome = solveWithIpopt(problem, ipopt_start, rows, stop);
    solved = problem_ptr;
    outcome.iterations += earlier_iterations;
    outcome.kkt.condensed_factorizations += earlier_kkt.condensed_factorizations;
    outcome.kkt.fallback_factorizations += earlier_kkt.fallback_factorizations;
    outcome.kkt.solves += earlier_kkt.solves;
    outcome.kkt.refinements += earlier_kkt.refinements;
    outcome.kkt.max_relative_residual = std::max(outcome.kkt.max_relative_residual, earlier_kkt.max_relative_residual);
    if (outcome.stopped != PlanStatus::kOk) {  // the plan is stopped: no evaluation
      timed_out_while = outcome.stopped_at_mumps_lock ? "while waiting for the MUMPS lock" : "during the optimisation";
      return;
    }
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
  // The rows sit at Simpson nodes (the dynamics rows at every dynamics_node_stride-th, the
  // clearance rows at the even ones); between them the trajectory may cross a limit. Where the
  // 50 Hz check finds one crossed by more than repair_tolerance, the problem is solved again
  // from that solution with the crossed rows twice as dense, and again from that one while a
  // limit is still crossed, up to kMaxRepairSolves times: where the clearance is crossed (a
  // door whose best cells keep barely d_s, the bilinear field kinked at every cell edge, so the
  // dip between two rows at the floor shrinks with their spacing) the Simpson intervals are
  // doubled, the dynamics stride kept; where only a dynamics limit is, the dynamics rows go to
  // every node (or, already there, the intervals are doubled). The variables do not depend on
  // the intervals or the stride, so each solution carries over. Random building 2's yard_to_s2
  // kept 1.04 % inside d_s between the rows of its first repair (32 intervals), at every stop.
  // If a repair solve does not converge, the solution before it stands (checked again below);
  // if the deadline passes (or the cancel comes) during one, the plan is timed out (cancelled):
  // the solution before it was checked, but a plan is never ok after its deadline.
  std::string repair_note;
  OptimizerConfig rows = oc;
  for (int repair = 0; repair < kMaxRepairSolves && outcome.solved && outcome.stopped == PlanStatus::kOk &&
                       result.check.worstViolation() > oc.repair_tolerance;
       ++repair) {
    const bool clearance_crossed = 1.0 - result.check.min_esdf_ratio > oc.repair_tolerance;
    OptimizerConfig denser = rows;
    if (clearance_crossed || rows.dynamics_node_stride == 1) denser.simpson_intervals = 2 * rows.simpson_intervals;
    else denser.dynamics_node_stride = 1;
    if (denser.simpson_intervals > kMaxSimpsonIntervals) break;  // as dense as the problem gets
    const PlanResult before_result = result;
    const IpoptOutcome before_outcome = outcome;
    const std::shared_ptr<const MsProblem> before_solved = solved;
    solve(denser, &before_outcome.x);
    if (outcome.stopped != PlanStatus::kOk) {
      timed_out_while = "during a repair solve (" + timed_out_while + "; the solution before it crossed " +
                        before_result.check.worstName() + " by " + percent(before_result.check.worstViolation()) + ")";
      break;
    }
    if (!outcome.solved) {
      // The solution before stands, evaluated (its deadline is checked below).
      const int iterations = outcome.iterations;
      const KktSolverStats kkt = outcome.kkt;
      result = before_result;
      outcome = before_outcome;
      solved = before_solved;
      outcome.iterations = iterations;
      outcome.kkt = kkt;
      repair_note += " (a solve with denser rows did not finish)";
      break;
    }
    rows = denser;
    const int node_factor = denser.simpson_intervals / oc.simpson_intervals;
    repair_note = node_factor == 1   ? " (solved again with rows at every node)"
                  : node_factor == 2 ? " (solved again with twice the nodes)"
                                     : " (solved again with " + std::to_string(node_factor) + " times the nodes)";
  }
  result.iterations = outcome.iterations;
  result.kkt = outcome.kkt;
  result.length_m = result.trajectory.length();
  result.duration_s = result.trajectory.duration();
  auto fail = [&](PlanStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.decided_at = Clock::now();
  };
  const std::string iterations = " (" + std::to_string(outcome.iterations) + " Ipopt iterations)";
  if (outcome.stopped != PlanStatus::kOk) return fail(outcome.stopped, stopMessage(outcome.stopped, timed_out_while) + iterations);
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
  // Never ok after the deadline or a cancel: the last solve ended in time, but evaluating and
  // checking it (or a repair that did not converge) may have taken past it.
  result.decided_at = Clock::now();
  const PlanStatus late = q.cancel && q.cancel->load()       ? PlanStatus::kCancelled
                          : result.decided_at > q.deadline ? PlanStatus::kTimedOut
                                                           : PlanStatus::kOk;
  if (late != PlanStatus::kOk) return fail(late, stopMessage(late, "while the solution was checked") + iterations);
  result.status = PlanStatus::kOk;
  result.message = msg.str();
  auto warm = std::make_shared<WarmStart>();
  warm->map = &map_;
  warm->problem = solved;
  warm->x = outcome.x;
  warm->z_l = outcome.z_l;
  warm->z_u = outcome.z_u;
  warm->lambda = outcome.lambda;
  warm->goal = q.goal;
  result.warm_start = std::move(warm);
}

}  // namespace planemap::runtime
