#pragma once
// Counts every allocation of the test binary that links allocation_counter.cpp (it replaces
// the global operator new and delete), so a test can show that a call allocates nothing.

namespace planemap::testing {

/// Allocations made through operator new so far, in every thread.
long allocationCount();

}  // namespace planemap::testing
