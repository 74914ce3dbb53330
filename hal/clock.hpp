// Time for the firmware, through an interface (the core never reads a clock itself).
//
//  - MonotonicClock: CLOCK_MONOTONIC, absolute-deadline sleep with clock_nanosleep(TIMER_ABSTIME)
//    so a periodic loop does not drift; the vehicle and vcan tests use it.
//  - ManualClock: time moves only when told; sleepUntil() jumps to the deadline. Unit tests and
//    the fast simulator use it (a simulated hour runs in seconds).
// Not thread-safe unless stated; neither allocates.
#pragma once

#include <cstdint>

namespace uvp::hal {

enum class ClockStatus : std::uint8_t {
  ok = 0,
  deadline_passed,  // sleepUntil: the deadline was already in the past (an overrun); no sleep
  interrupted,      // sleepUntil: signals kept interrupting the sleep (bounded retries)
  error,            // the clock call failed
};
const char* describe(ClockStatus status);

class Clock {
 public:
  Clock() = default;
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;
  // Monotonic microseconds (never decreases). O(1).
  virtual std::int64_t nowUs() = 0;
  // Returns when nowUs() >= deadline_us (or with a status saying why not). O(1).
  virtual ClockStatus sleepUntil(std::int64_t deadline_us) = 0;

 protected:
  ~Clock() = default;
};

class MonotonicClock final : public Clock {
 public:
  std::int64_t nowUs() override;
  // Retries an EINTR at most kMaxInterrupts times, then returns `interrupted`.
  ClockStatus sleepUntil(std::int64_t deadline_us) override;
  static constexpr int kMaxInterrupts = 16;
};

class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_us = 0) : now_us_(start_us) {}
  std::int64_t nowUs() override { return now_us_; }
  ClockStatus sleepUntil(std::int64_t deadline_us) override {
    if (deadline_us < now_us_) return ClockStatus::deadline_passed;
    now_us_ = deadline_us;
    return ClockStatus::ok;
  }
  // Moves time forward by dt_us (a negative dt is ignored: time never goes back).
  void advance(std::int64_t dt_us) {
    if (dt_us > 0) now_us_ += dt_us;
  }
  // Sets the time if it is not earlier than now.
  void set(std::int64_t t_us) {
    if (t_us > now_us_) now_us_ = t_us;
  }

 private:
  std::int64_t now_us_;
};

}  // namespace uvp::hal
