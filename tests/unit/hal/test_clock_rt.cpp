// Clocks and real-time set-up helpers.
#include <catch2/catch.hpp>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <string>

#include "hal/clock.hpp"
#include "hal/rt.hpp"

using namespace uvp::hal;

TEST_CASE("HAL-11 manual clock moves only forward and jumps to sleep deadlines", "[hal][HAL-11]") {
  ManualClock c(100);
  CHECK(c.nowUs() == 100);
  CHECK(c.sleepUntil(250) == ClockStatus::ok);
  CHECK(c.nowUs() == 250);
  CHECK(c.sleepUntil(200) == ClockStatus::deadline_passed);
  c.advance(-50);
  c.set(10);
  CHECK(c.nowUs() == 250);
  c.advance(50);
  CHECK(c.nowUs() == 300);
}

TEST_CASE("HAL-11 monotonic clock sleeps until absolute deadlines and never goes back", "[hal][HAL-11]") {
  MonotonicClock c;
  const std::int64_t t0 = c.nowUs();
  CHECK(t0 > 0);
  for (int i = 0; i < 5; ++i) {
    const std::int64_t deadline = c.nowUs() + 2000;  // relative to now: slow emulators are fine
    REQUIRE(c.sleepUntil(deadline) == ClockStatus::ok);
    CHECK(c.nowUs() >= deadline);
  }
  CHECK(c.sleepUntil(t0) == ClockStatus::deadline_passed);
  CHECK(c.nowUs() - t0 < 1000000);
}

TEST_CASE("HAL-12 real-time helpers report a status instead of failing", "[hal][HAL-12]") {
  const RtResult lock = lockMemory();
  CHECK((lock.status == RtStatus::ok || lock.status == RtStatus::not_permitted));
  if (lock.status == RtStatus::ok) (void)munlockall();
  CHECK(setFifoPriority(0).status == RtStatus::invalid_argument);
  CHECK(setFifoPriority(1000).status == RtStatus::invalid_argument);
  const RtResult prio = setFifoPriority(1);
  CHECK((prio.status == RtStatus::ok || prio.status == RtStatus::not_permitted));
  if (prio.status == RtStatus::ok) {
    sched_param sp{};
    (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  }
  prefaultStack(64 * 1024);
  CHECK(std::string(describe(RtStatus::not_permitted)).size() > 0);
}
