#pragma once
// When a plan must stop: its deadline passed, or its cancel flag set by another thread (OMPL's
// termination condition). The planner checks it before each stage, inside the search's and the
// initial guess's loops (every few hundred steps, so that a check costs nothing measurable), at
// every Ipopt iteration and while waiting for the process-wide MUMPS lock.
#include <atomic>
#include <chrono>
#include <string>

#include "planemap/runtime/plan_status.hpp"

namespace planemap::runtime {

struct PlanStop {
  /// No deadline by default.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  /// Optional; the plan stops once it reads true. It must outlive the plan.
  const std::atomic<bool>* cancel = nullptr;

  /// kCancelled once the flag is set, kTimedOut once the deadline has passed, kOk otherwise.
  PlanStatus check() const {
    if (cancel && cancel->load(std::memory_order_relaxed)) return PlanStatus::kCancelled;
    if (deadline != std::chrono::steady_clock::time_point::max() && std::chrono::steady_clock::now() > deadline)
      return PlanStatus::kTimedOut;
    return PlanStatus::kOk;
  }
  bool stopped() const { return check() != PlanStatus::kOk; }
};

/// "the deadline passed <where>" for kTimedOut, "cancelled <where>" for kCancelled.
std::string stopMessage(PlanStatus status, const std::string& where);

}  // namespace planemap::runtime
