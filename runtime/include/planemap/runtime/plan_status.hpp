#pragma once
// Planner outcomes, named after nav2's planner failures.
namespace planemap::runtime {

enum class PlanStatus {
  kOk = 0,
  kInvalidInput,        ///< NaN coordinates, a bad config, an empty map
  kStartOutsideMap,     ///< no plane under the start pose
  kGoalOutsideMap,      ///< no plane under the goal pose
  kStartOccupied,       ///< the start lies in an obstacle or too close to one
  kGoalOccupied,        ///< the goal lies in an obstacle or too close to one
  kNoValidPath,         ///< the start's and goal's planes are not connected
  kTimedOut,            ///< the deadline passed
  kCancelled,           ///< Query::cancel was set
  kOptimizationFailed,  ///< the optimiser did not converge (the message names the constraint furthest off and where)
  kConstraintViolated,  ///< it converged, but sampled at 50 Hz a limit is crossed by more than 1 % (which, where)
  kProblemTooLarge,     ///< the route would need more segments than optimizer.max_segments (refused before building the problem)
};

const char* toString(PlanStatus status);

}  // namespace planemap::runtime
