// CPU time of the calling thread, for host tools that time work on a shared machine: another
// process's load (a CI job, a campaign on the other core) then counts against nothing measured.
// Used by the map benchmark, the simulator's cycle times and uvp-plancheck.
#pragma once

#include <chrono>
#include <ctime>

namespace uvp::host {

// A std::chrono clock over CLOCK_THREAD_CPUTIME_ID (for code that works in durations).
struct ThreadCpuClock {
  using duration = std::chrono::nanoseconds;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<ThreadCpuClock>;
  static constexpr bool is_steady = true;
  static time_point now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return time_point(duration(static_cast<rep>(ts.tv_sec) * 1000000000 + ts.tv_nsec));
  }
};

// The same in seconds.
inline double threadCpuSeconds() {
  return std::chrono::duration<double>(ThreadCpuClock::now().time_since_epoch()).count();
}

}  // namespace uvp::host
