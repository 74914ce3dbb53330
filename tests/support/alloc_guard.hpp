// Allocation guard for tests: counts the heap allocations the calling thread makes inside a
// scope. Built on the firmware's heap monitor, so it sees operator new/new[] and the whole malloc
// family (or the sanitizer's allocator in sanitizer builds).
//
//   uvp::test::AllocationGuard guard;
//   core.step(...);                       // steady state
//   REQUIRE(guard.allocations() == 0);
//
// or, equivalently, UVP_REQUIRE_NO_ALLOCATIONS({ core.step(...); });
#pragma once

#include <cstdint>

#include "firmware/support/heap_monitor.hpp"

namespace uvp::test {

class AllocationGuard {
 public:
  AllocationGuard() : start_(heap::threadAllocations()) {}
  std::uint64_t allocations() const { return heap::threadAllocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace uvp::test

// Runs `block` and fails the test if the calling thread allocated inside it. Catch's own
// bookkeeping happens outside the counted region.
#define UVP_REQUIRE_NO_ALLOCATIONS(block)                              \
  do {                                                                 \
    const ::uvp::test::AllocationGuard uvp_alloc_guard_;               \
    block;                                                             \
    const std::uint64_t uvp_alloc_count_ = uvp_alloc_guard_.allocations(); \
    REQUIRE(uvp_alloc_count_ == 0u);                                   \
  } while (false)
