#include "mumps_lock.hpp"

#include <algorithm>

namespace planemap::runtime {
namespace {

std::timed_mutex& mumpsMutex() {
  static std::timed_mutex m;
  return m;
}

}  // namespace

MumpsLock::MumpsLock(const PlanStop& stop) {
  std::timed_mutex& m = mumpsMutex();
  if (!stop.cancel && stop.deadline == std::chrono::steady_clock::time_point::max()) {  // nothing to stop it
    m.lock();
    owns_ = true;
    return;
  }
  while ((stopped_ = stop.check()) == PlanStatus::kOk) {
    const auto poll = std::chrono::steady_clock::now() + kMumpsLockPoll;
    if (m.try_lock_until(stop.cancel ? std::min(poll, stop.deadline) : stop.deadline)) {
      owns_ = true;
      return;
    }
  }
}

MumpsLock::~MumpsLock() {
  if (owns_) mumpsMutex().unlock();
}

}  // namespace planemap::runtime
