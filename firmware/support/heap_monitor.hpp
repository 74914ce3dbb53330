// Heap monitor: counts every heap allocation of the process (global operator new/new[] and the
// malloc family), in total and per thread.
//
// Why: the firmware promises zero allocations after initialisation. uvp-fw and uvp-sim link this
// unit, mark the end of initialisation, and report heapAllocationsSinceInit() in status and
// metrics; tests wrap steady-state steps in a per-thread scope (tests/support/alloc_guard.hpp).
//
// How: in normal builds the allocation functions are replaced (glibc's __libc_* do the work);
// in sanitizer builds the sanitizer owns malloc, so the sanitizer's allocation hook is used.
// Thread-safety: counters are atomics (process-wide) and thread-locals (per thread).
#pragma once

#include <cstdint>

namespace uvp::heap {

// Allocations by any thread since process start.
std::uint64_t totalAllocations();
// Allocations made by the calling thread since process start.
std::uint64_t threadAllocations();
// Marks the end of initialisation; later allocations count as "after init".
void markInitialised();
// Allocations by any thread since markInitialised() (0 before it is called).
std::uint64_t allocationsSinceInit();

}  // namespace uvp::heap
