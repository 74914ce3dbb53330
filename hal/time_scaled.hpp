// Scaled time: a TEST AID that runs a whole mission K times faster than real time while every
// process on the bus keeps one common timeline.
//
// Mission time = CLOCK_MONOTONIC * K (K = --time-scale of uvp-fw and uvp-sim, 1 on the vehicle).
//  - TimeScaledClock wraps a Clock: nowUs() = inner.nowUs() * K; sleepUntil(t) sleeps on the inner
//    clock until inner time t / K (rounded up, so nowUs() >= t afterwards).
//  - TimeScaledBus wraps a CanBus: receive timestamps (inner: CLOCK_MONOTONIC us) are multiplied
//    by K and service(now) hands now / K to the inner backend (its reopen interval and clock
//    offset refresh stay in real time). send() is passed through unchanged.
// Two processes that both use the same K and CLOCK_MONOTONIC (the same kernel) then agree on
// "now" and on every frame's time to within the bus latency times K.
// K = 1 is an exact pass-through. Header-only, no allocation, O(1) per call; thread-safety is
// that of the wrapped object. K is limited to [1, kMaxTimeScale]: CLOCK_MONOTONIC * K must stay
// far inside int64 microseconds (1e6 days of uptime at K = 1000).
#pragma once

#include <cstdint>

#include "hal/can_bus.hpp"
#include "hal/clock.hpp"

namespace uvp::hal {

inline constexpr std::int32_t kMaxTimeScale = 1000;

// True when k is a time scale the decorators accept.
constexpr bool validTimeScale(std::int32_t k) { return k >= 1 && k <= kMaxTimeScale; }

class TimeScaledClock final : public Clock {
 public:
  // `k` outside [1, kMaxTimeScale] is clamped into it (callers validate first: validTimeScale).
  TimeScaledClock(Clock& inner, std::int32_t k)
      : inner_(inner), k_(k < 1 ? 1 : (k > kMaxTimeScale ? kMaxTimeScale : k)) {}
  std::int64_t nowUs() override { return inner_.nowUs() * k_; }
  ClockStatus sleepUntil(std::int64_t deadline_us) override {
    // Round up: after the sleep, nowUs() = inner * k >= deadline_us.
    const std::int64_t inner_deadline =
        deadline_us >= 0 ? (deadline_us + k_ - 1) / k_ : deadline_us / k_;
    return inner_.sleepUntil(inner_deadline);
  }
  std::int32_t scale() const { return static_cast<std::int32_t>(k_); }

 private:
  Clock& inner_;
  std::int64_t k_;
};

class TimeScaledBus final : public CanBus {
 public:
  TimeScaledBus(CanBus& inner, std::int32_t k)
      : inner_(inner), k_(k < 1 ? 1 : (k > kMaxTimeScale ? kMaxTimeScale : k)) {}
  CanStatus send(const CanFrame& frame) override { return inner_.send(frame); }
  CanStatus receive(CanFrame& frame) override {
    const CanStatus s = inner_.receive(frame);
    // 0 means "no timestamp" to the callers (they stamp with their own now): keep it 0.
    if (s == CanStatus::ok && frame.timestamp_us > 0) frame.timestamp_us *= k_;
    return s;
  }
  void service(std::int64_t now_us) override { inner_.service(now_us / k_); }
  BusState state() const override { return inner_.state(); }
  const CanCounters& counters() const override { return inner_.counters(); }
  std::int32_t scale() const { return static_cast<std::int32_t>(k_); }

 private:
  CanBus& inner_;
  std::int64_t k_;
};

}  // namespace uvp::hal
