#pragma once
// The planner a control loop calls: locate → search → optimise, each timed.
//
//   planemap::Map map = planemap::loadMapOrThrow("building.pmap");
//   planemap::runtime::Planner planner(map);                  // map must outlive the planner
//   PlanResult r = planner.plan(query);                       // thread-safe, const
//   if (r.status == PlanStatus::kOk) State s = r.trajectory.sample(t);
#include <chrono>
#include <string>
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/common/status.hpp"
#include "planemap/runtime/condensed_kkt.hpp"
#include "planemap/runtime/graph_search.hpp"
#include "planemap/runtime/plan_status.hpp"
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
  /// The plan must be back by then; kTimedOut otherwise. Default: no deadline.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

struct StageTimings {
  double locate_ms = 0.0;
  double search_ms = 0.0;
  double optimize_ms = 0.0;
};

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
};

/// The config is valid: positive limits, even Simpson intervals, ratios in (0, 1].
Status validatePlannerConfig(const PlannerConfig& config);

class Planner {
 public:
  /// Throws planemap::Error for an invalid config (validatePlannerConfig).
  explicit Planner(const Map& map, PlannerConfig config = {});
  PlanResult plan(const Query& query) const;
  const PlannerConfig& config() const { return config_; }

 private:
  const Map& map_;
  PlannerConfig config_;
};

}  // namespace planemap::runtime
