#pragma once
// The optimiser's starting point from the searched path. Each plane part's grid path is made
// drivable (drivable_path.hpp: pulled tight where that keeps its clearance, corners rounded),
// cut into segments that each travel and turn a bounded amount, driven at speeds under the
// slope limit and the turning (coupling) limit, with durations that agree with those speeds and
// yaw rates that agree with the curvature, so that the start is close to feasible: the shooting
// residuals small, the clearance held, no limit crossed. Where the start or goal heading is far
// from the path's, the robot turns in place there (a segment of no length). A stair is driven
// straight along its ascent line, entered and left along it (a short straight run on the planes
// before and after), with its far crossing point moved onto that line.
#include <vector>

#include "planemap/common/map.hpp"
#include "planemap/runtime/ms_problem.hpp"
#include "planemap/runtime/plan_stop.hpp"
#include "planemap/runtime/planner_config.hpp"

namespace planemap::runtime {

struct GuessInput {
  std::vector<int> planes;          ///< the plane of each part
  std::vector<int> connections;     ///< the connection crossed after each part but the last
  std::vector<double> eta;          ///< where on it (the graph's vertex), in [0, 1]
  std::vector<Vec2List> polylines;  ///< each part's grid path in its plane's frame, from its start to its end
                                    ///< (the crossing points at eta)
  double start_theta = 0.0;         ///< θ at the start (world-yaw-like) [rad]
  double start_v = 0.0;             ///< [m/s]
  double start_omega = 0.0;         ///< [rad/s]
  double goal_yaw = 0.0;            ///< world yaw at the goal [rad]
};

struct GuessKnot {
  Vec2 xy = Vec2::Zero();  ///< in the plane frame of the part it starts (the previous part's at a switch)
  double theta = 0.0, omega = 0.0, s = 0.0, v = 0.0;
};

struct InitialGuess {
  std::vector<int> segments_per_part;
  std::vector<double> eta;        ///< the crossing points (moved where a flight is entered off its axis)
  std::vector<GuessKnot> knots;   ///< one per knot
  std::vector<double> durations;  ///< one per segment [s]
  /// Per segment: the least ESDF its clearance rows ask for, less than d_s + clearance_margin_m
  /// only where the drivable path itself has less room near it (MsProblemSpec::clearance_floor_m).
  std::vector<double> clearance_floor_m;
  std::vector<double> max_length_m;  ///< per segment: narrow_segment_length_m where the floor is lowered (MsProblemSpec::max_length_m)
  double goal_theta = 0.0;        ///< the goal yaw as θ, unwrapped next to the arriving heading
  /// Set when the route needs more than optimizer.max_segments segments (at least this many
  /// counted so far): the guess is then incomplete and no problem may be built from it.
  double too_many_segments = 0.0;
  /// kTimedOut or kCancelled when the stop condition said stop while the guess was made (it is
  /// then incomplete and no problem may be built from it).
  PlanStatus stopped = PlanStatus::kOk;
};

/// `stop` is checked per plane part and inside the loops over its path's samples and segments
/// (every kGuessStopInterval steps).
InitialGuess makeInitialGuess(const Map& map, const GuessInput& input, const PlannerConfig& config,
                              const PlanStop& stop = {});

/// Steps of the initial guess's loops between two looks at the stop condition.
constexpr int kGuessStopInterval = 64;

/// The NLP's variables from the guess.
std::vector<double> initialPoint(const MsProblem& problem, const InitialGuess& guess);

}  // namespace planemap::runtime
