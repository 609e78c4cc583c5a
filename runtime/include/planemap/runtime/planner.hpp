#pragma once
// The planner a control loop calls: locate → search → optimise, each timed.
//
//   planemap::Map map = planemap::loadMapOrThrow("building.pmap");
//   planemap::runtime::Planner planner(map);                  // map must outlive the planner
//   PlanResult r = planner.plan(query);                       // thread-safe, const
//   if (r.status == PlanStatus::kOk) State s = r.trajectory.sample(t);
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/runtime/condensed_kkt.hpp"
#include "planemap/runtime/graph_search.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/plan_status.hpp"
#include "planemap/runtime/plan_stop.hpp"
#include "planemap/runtime/planner_config.hpp"
#include "planemap/runtime/trajectory.hpp"
#include "planemap/runtime/trajectory_check.hpp"

namespace planemap::runtime {

struct Pose {
  Vec3 position = Vec3::Zero();  ///< world [m]; z may float above the plane within the locate tolerance
  double yaw_rad = 0.0;          ///< world yaw of the heading [rad]
};

struct Query {
  Pose start;
  Pose goal;
  double start_v_mps = 0.0;         ///< current forward speed, for replanning while moving [m/s]
  double start_omega_radps = 0.0;   ///< current turn rate [rad/s]
  /// The plan must be back by then; kTimedOut otherwise (never ok after it). Default: no deadline.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  /// Optional: another thread sets it to stop the plan (kCancelled). It must outlive the call.
  const std::atomic<bool>* cancel = nullptr;
};

/// Wall-clock time per stage [ms], and the optimisation's CPU time on the planning thread [ms]
/// (which a loaded machine moves less than the wall clock).
struct StageTimings {
  double locate_ms = 0.0;
  double search_ms = 0.0;
  double optimize_ms = 0.0;
  double optimize_cpu_ms = 0.0;
  double guess_ms = 0.0;  ///< of optimize_ms: the initial guess (plan only)
  double build_ms = 0.0;  ///< of optimize_ms: building the problems and their starting points
};

struct WarmStart;  // the solution a replan starts from (runtime/src/warm_start.hpp)

struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidInput;
  std::string message;
  Trajectory trajectory;
  std::vector<int> planes;      ///< plane sequence, start plane first
  SearchResult search;          ///< the searched path (the optimiser's initial guess)
  StageTimings timings;
  int iterations = 0;           ///< Ipopt iterations
  int segments = 0;             ///< polynomial segments of the trajectory
  int variables = 0;            ///< NLP size
  int constraints = 0;
  double equality_error_m = 0.0;  ///< largest plane-end / knot position error [m]
  double switch_gap_m = 0.0;      ///< largest jump of the position at a plane switch [m]
  TrajectoryCheck check;          ///< constraints sampled at 50 Hz
  KktSolverStats kkt;             ///< the KKT systems: how many the condensed solver and MUMPS factorised
  double length_m = 0.0;
  double duration_s = 0.0;
  bool warm_started = false;      ///< Planner::replan started from the previous solution (else planned afresh)
  std::shared_ptr<const WarmStart> warm_start;  ///< this plan's solution, for Planner::replan (ok plans only)
  /// When the status was decided (steady clock): an ok plan's is never after its deadline.
  std::chrono::steady_clock::time_point decided_at{};
};

/// The config is valid: positive limits, even Simpson intervals, ratios in (0, 1].
Status validatePlannerConfig(const PlannerConfig& config);

class Planner {
 public:
  /// Throws planemap::Error for an invalid config (validatePlannerConfig).
  explicit Planner(const Map& map, PlannerConfig config = {});
  /// The deadline and the cancel flag are looked at before each stage, inside the search's and
  /// the initial guess's loops, at every Ipopt iteration and while waiting for the MUMPS lock; a
  /// plan they stop is kTimedOut or kCancelled, its message saying where (plan_stop.hpp).
  PlanResult plan(const Query& query) const;
  /// Replans from query.start, the control loop's state on the way, towards the same goal as
  /// `previous` (an ok result of this planner): its solution, primal and multipliers, is shifted
  /// to the start (the plane sequence, the segments from there on, the segment the start falls
  /// in cut there) and Ipopt warm-started from it, with no new search; a start on the previous
  /// trajectory converges in a few iterations. Plans afresh (plan(query)) when the goal differs,
  /// the start is further than optimizer.replan_max_offset_m from the trajectory or off its
  /// plane or heading, or the warm solve does not end ok. result.warm_started says which.
  PlanResult replan(const Query& query, const PlanResult& previous) const;
  const PlannerConfig& config() const { return config_; }

 private:
  struct Start;  // where the optimisation starts: an initial guess or a shifted solution
  /// Optimises spec from `start`, solves again with rows at every node where the 50 Hz check
  /// finds a limit crossed, and sets the result's trajectory, figures, status and message.
  void optimise(const Query& q, const MsProblemSpec& spec, const Start& start, PlanResult* result) const;

  const Map& map_;
  PlannerConfig config_;
};

}  // namespace planemap::runtime
