#include "hal/rt.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace uvp::hal {

const char* describe(RtStatus status) {
  switch (status) {
    case RtStatus::ok: return "ok";
    case RtStatus::not_permitted: return "not permitted (needs privileges or rlimits)";
    case RtStatus::invalid_argument: return "invalid argument";
    case RtStatus::error: return "error";
  }
  return "unknown rt status";
}

RtResult lockMemory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {RtStatus::ok, 0};
  const int e = errno;
  // ENOMEM here means RLIMIT_MEMLOCK is too small for an unprivileged process.
  if (e == EPERM || e == ENOMEM) return {RtStatus::not_permitted, e};
  return {RtStatus::error, e};
}

RtResult setFifoPriority(int priority) {
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (lo < 0 || hi < 0) return {RtStatus::error, errno};
  if (priority < lo || priority > hi) return {RtStatus::invalid_argument, EINVAL};
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);  // returns the error
  if (rc == 0) return {RtStatus::ok, 0};
  if (rc == EPERM) return {RtStatus::not_permitted, rc};
  if (rc == EINVAL) return {RtStatus::invalid_argument, rc};
  return {RtStatus::error, rc};
}

void prefaultStack(std::size_t bytes) {
  // Deviation (marked): alloca, the only way to claim a run-time amount of stack without
  // recursion. The caller bounds `bytes`; the memory is released when this function returns.
  volatile unsigned char* p = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 0;
}

}  // namespace uvp::hal
