#include "planemap/runtime/plan_status.hpp"

#include "planemap/runtime/plan_stop.hpp"

namespace planemap::runtime {

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kInvalidInput: return "invalid_input";
    case PlanStatus::kStartOutsideMap: return "start_outside_map";
    case PlanStatus::kGoalOutsideMap: return "goal_outside_map";
    case PlanStatus::kStartOccupied: return "start_occupied";
    case PlanStatus::kGoalOccupied: return "goal_occupied";
    case PlanStatus::kNoValidPath: return "no_valid_path";
    case PlanStatus::kTimedOut: return "timed_out";
    case PlanStatus::kCancelled: return "cancelled";
    case PlanStatus::kOptimizationFailed: return "optimization_failed";
    case PlanStatus::kConstraintViolated: return "constraint_violated";
    case PlanStatus::kProblemTooLarge: return "problem_too_large";
  }
  return "unknown";
}

std::string stopMessage(PlanStatus status, const std::string& where) {
  return (status == PlanStatus::kCancelled ? "cancelled " : "the deadline passed ") + where;
}

}  // namespace planemap::runtime
