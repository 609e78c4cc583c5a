#include "mumps_lock.hpp"

#include <thread>

namespace planemap::runtime {
namespace {

std::mutex& mumpsMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

MumpsLock::MumpsLock(const PlanStop& stop) {
  std::mutex& m = mumpsMutex();
  if (!stop.cancel && stop.deadline == std::chrono::steady_clock::time_point::max()) {  // nothing to stop it
    m.lock();
    owns_ = true;
    return;
  }
  // try_lock and a short sleep rather than std::timed_mutex::try_lock_until: libstdc++ waits
  // for a steady-clock time with pthread_mutex_clocklock, which GCC 12's ThreadSanitizer does
  // not intercept (it reported the owner's unlock as an unlock of an unlocked mutex), and a
  // system-clock wait would move with the wall clock. The lock is rarely contended (the
  // fallback alone takes it), so the polling costs nothing measurable.
  while ((stopped_ = stop.check()) == PlanStatus::kOk) {
    if (m.try_lock()) {
      owns_ = true;
      return;
    }
    std::this_thread::sleep_for(kMumpsLockPoll);
  }
}

MumpsLock::~MumpsLock() {
  if (owns_) mumpsMutex().unlock();
}

}  // namespace planemap::runtime
