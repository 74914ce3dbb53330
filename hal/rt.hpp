// Real-time set-up for the vehicle program: lock memory, raise the scheduling priority, touch
// the stack in advance. Each returns a status and never aborts: on a development machine or in
// CI the process usually lacks the privilege (EPERM), and the program runs on without it,
// reporting the status. Call once during initialisation (these are not real-time safe).
#pragma once

#include <cstddef>
#include <cstdint>

namespace uvp::hal {

enum class RtStatus : std::uint8_t {
  ok = 0,
  not_permitted,     // EPERM / ENOMEM under RLIMIT_MEMLOCK: needs CAP_IPC_LOCK / CAP_SYS_NICE or rlimits
  invalid_argument,  // priority outside the SCHED_FIFO range
  error,             // any other failure (errno in RtResult)
};
const char* describe(RtStatus status);

struct RtResult {
  RtStatus status = RtStatus::ok;
  int sys_errno = 0;  // errno of the failing call, 0 on success
};

// mlockall(MCL_CURRENT | MCL_FUTURE): no page faults from swapping once running.
RtResult lockMemory();

// SCHED_FIFO with `priority` (1..99 on Linux) for the calling thread.
RtResult setFifoPriority(int priority);

// Writes to `bytes` of stack below the caller so those pages are mapped (and locked, after
// lockMemory()) before the first tick. O(bytes). Keep bytes well below the stack limit.
void prefaultStack(std::size_t bytes);

}  // namespace uvp::hal
