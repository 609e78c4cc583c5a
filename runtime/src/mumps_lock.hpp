#pragma once
// The process-wide lock in front of every call into MUMPS that the condensed KKT solver makes
// (its fallback). Ipopt serialises its MUMPS calls with a std::mutex of its own
// (IpMumpsSolverInterface.cpp), which a thread cannot wait on with a deadline; with this lock
// taken first, at most one planning thread is ever inside Ipopt's, and the others wait here,
// where they look at their stop condition.
#include <chrono>
#include <mutex>

#include "planemap/runtime/plan_stop.hpp"

namespace planemap::runtime {

/// Locks for the object's life, or gives up once `stop` says stop (tried again and the stop
/// looked at every kMumpsLockPoll; without a deadline or a cancel flag it simply waits).
class MumpsLock {
 public:
  explicit MumpsLock(const PlanStop& stop);
  ~MumpsLock();
  MumpsLock(const MumpsLock&) = delete;
  MumpsLock& operator=(const MumpsLock&) = delete;

  bool owns() const { return owns_; }
  /// Why it gave up (kTimedOut or kCancelled); kOk when it owns the lock.
  PlanStatus stopped() const { return stopped_; }

 private:
  bool owns_ = false;
  PlanStatus stopped_ = PlanStatus::kOk;
};

/// How often a thread waiting for the MUMPS lock tries it again and looks at its stop.
constexpr std::chrono::microseconds kMumpsLockPoll{100};

}  // namespace planemap::runtime
