#include "hal/clock.hpp"

#include <cerrno>
#include <ctime>

namespace uvp::hal {

const char* describe(ClockStatus status) {
  switch (status) {
    case ClockStatus::ok: return "ok";
    case ClockStatus::deadline_passed: return "deadline already passed";
    case ClockStatus::interrupted: return "sleep interrupted too often";
    case ClockStatus::error: return "clock error";
  }
  return "unknown clock status";
}

std::int64_t MonotonicClock::nowUs() {
  timespec ts{};
  // CLOCK_MONOTONIC cannot fail with a valid pointer and clock id; 0 would be returned otherwise.
  if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) return 0;
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

ClockStatus MonotonicClock::sleepUntil(std::int64_t deadline_us) {
  if (deadline_us <= nowUs()) return ClockStatus::deadline_passed;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_us / 1000000);
  ts.tv_nsec = static_cast<long>((deadline_us % 1000000) * 1000);
  for (int i = 0; i < kMaxInterrupts; ++i) {
    // Absolute deadline: an interrupted sleep resumes toward the same instant, no drift.
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc == 0) return ClockStatus::ok;
    if (rc != EINTR) return ClockStatus::error;
  }
  return ClockStatus::interrupted;
}

}  // namespace uvp::hal
