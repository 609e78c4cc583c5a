#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// The replaced operator new and delete are a matched malloc/free pair; GCC 12 cannot see that
// through inlined allocators and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace planemap::testing {

long allocationCount() { return g_allocations.load(); }

}  // namespace planemap::testing
