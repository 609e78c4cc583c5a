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

/// Locks for the object's life, or gives up once `stop` says stop (a deadline is waited for
/// exactly, a cancel flag is looked at every kMumpsLockPoll).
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

/// How often a thread waiting for the MUMPS lock looks at its cancel flag.
constexpr std::chrono::milliseconds kMumpsLockPoll{1};

}  // namespace planemap::runtime
