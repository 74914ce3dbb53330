// Unit tests of the sonar-head servo driver (firmware/core/servo/sdd.md, SRV-xx).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "firmware/core/servo/servo_driver.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp;
using namespace uvp::servo;

namespace {

constexpr TimeUs kTick = 100000;  // 100 ms control period

// A simulated head that sweeps between the commanded limits at `rate` per tick.
struct FakeHead {
  SectorCommand cmd{};
  bool has_cmd = false;
  float bearing = 0.0f;
  float dir = 1.0f;
  bool stuck = false;
  void apply(const SectorCommand& c) {
    cmd = c;
    has_cmd = true;
  }
  void advance() {
    if (!has_cmd || stuck) return;
    bearing += dir * degToRad(9.0f);
    if (bearing > cmd.right_rad) {
      bearing = cmd.right_rad;
      dir = -1.0f;
    }
    if (bearing < cmd.left_rad) {
      bearing = cmd.left_rad;
      dir = 1.0f;
    }
  }
};

struct Rig {
  ServoDriver drv;
  FakeHead head;
  TimeUs now = 0;
  int sent = 0;
  bool talk = true;
  Rig() { REQUIRE(drv.configure(ServoConfig{}, 0) == ServoConfigError::ok); }
  void tick() {
    now += kTick;
    head.advance();
    if (talk) drv.onStatus(HeadStatus{head.bearing, 0}, now);
    SectorCommand c;
    if (drv.update(now, c)) {
      head.apply(c);
      ++sent;
    }
  }
  void run(int n) {
    for (int i = 0; i < n; ++i) tick();
  }
};

}  // namespace

TEST_CASE("SRV-01 the first command is a 120 deg forward sector with the configured step",
          "[servo][SRV-01]") {
  ServoDriver drv;
  REQUIRE(drv.configure(ServoConfig{}, 0) == ServoConfigError::ok);
  SectorCommand c;
  REQUIRE(drv.update(kTick, c));
  REQUIRE(c.left_rad == Approx(degToRad(-60.0f)));
  REQUIRE(c.right_rad == Approx(degToRad(60.0f)));
  REQUIRE(c.step_rad == Approx(degToRad(1.8f)));
  REQUIRE(drv.counters().commands_sent == 1u);
}

TEST_CASE("SRV-02 a healthy head follows the planner's centre, clamped to +-60 deg",
          "[servo][SRV-02]") {
  Rig r;
  r.run(15);  // healthy for more than the recovery hold: fallback left
  REQUIRE(r.drv.healthy());
  r.drv.setDesiredCentre(degToRad(40.0f));
  r.run(25);  // past the rate-limit interval
  REQUIRE(r.drv.commandedCentreRad() == Approx(degToRad(40.0f)));
  REQUIRE(r.head.cmd.left_rad == Approx(degToRad(-20.0f)));
  REQUIRE(r.head.cmd.right_rad == Approx(degToRad(100.0f)));
  r.drv.setDesiredCentre(degToRad(-170.0f));
  REQUIRE(r.drv.desiredCentreRad() == Approx(degToRad(-60.0f)));
  r.drv.setDesiredCentre(std::nanf(""));
  REQUIRE(r.drv.desiredCentreRad() == Approx(degToRad(-60.0f)));
}

TEST_CASE("SRV-03 small centre changes are not re-commanded; large ones wait for the interval",
          "[servo][SRV-03]") {
  Rig r;
  r.run(30);
  REQUIRE(r.drv.healthy());
  const int sent_before = r.sent;
  const float c0 = r.drv.commandedCentreRad();
  // Jitter of a few degrees every tick: only the 1 s refresh is sent, the centre stays.
  for (int i = 0; i < 30; ++i) {
    r.drv.setDesiredCentre(c0 + degToRad((i % 2 == 0) ? 3.0f : -3.0f));
    r.tick();
  }
  REQUIRE(r.drv.commandedCentreRad() == Approx(c0));
  REQUIRE(r.sent - sent_before <= 4);  // 3 s of refreshes at 1 s, not 30 commands
  REQUIRE(r.sent - sent_before >= 2);
  // A large change long after the last centre change goes out on the next tick...
  r.drv.setDesiredCentre(degToRad(50.0f));
  r.tick();
  REQUIRE(r.drv.commandedCentreRad() == Approx(degToRad(50.0f)));
  const TimeUs first_change = r.now;
  // ...but a second one right after it is held back (counted) until the 2 s interval passes.
  r.drv.setDesiredCentre(degToRad(-50.0f));
  const auto suppressed0 = r.drv.counters().commands_suppressed;
  TimeUs changed_at = -1;
  for (int i = 0; i < 40 && changed_at < 0; ++i) {
    r.tick();
    if (std::fabs(r.drv.commandedCentreRad() - degToRad(-50.0f)) < 1e-4f) changed_at = r.now;
  }
  REQUIRE(changed_at - first_change == 2000000);
  REQUIRE(r.drv.counters().commands_suppressed > suppressed0);
}

TEST_CASE("SRV-04 a stalled head falls back to the forward sector with a fault bit, then recovers",
          "[servo][SRV-04]") {
  Rig r;
  r.run(15);
  r.drv.setDesiredCentre(degToRad(45.0f));
  r.run(25);
  REQUIRE(r.drv.healthy());
  REQUIRE(r.drv.commandedCentreRad() == Approx(degToRad(45.0f)));
  r.head.stuck = true;
  int ticks_to_fault = 0;
  while ((r.drv.faults() & kServoFaultStalled) == 0 && ticks_to_fault < 100) {
    r.tick();
    ++ticks_to_fault;
  }
  REQUIRE((r.drv.faults() & kServoFaultStalled) != 0);
  REQUIRE((r.drv.faults() & kServoFaultFallback) != 0);
  // Detected after the stall timeout (1.5 s = 15 ticks), not long after.
  REQUIRE(ticks_to_fault >= 15);
  REQUIRE(ticks_to_fault <= 17);
  REQUIRE(r.drv.counters().stall_events == 1u);
  // The fallback is commanded at once, without waiting for the rate limit.
  REQUIRE(r.head.cmd.left_rad == Approx(degToRad(-60.0f)));
  REQUIRE(r.head.cmd.right_rad == Approx(degToRad(60.0f)));
  // Head frees itself: after the recovery hold the planner's sector is back.
  r.head.stuck = false;
  r.run(30);
  REQUIRE(r.drv.healthy());
  REQUIRE(r.drv.commandedCentreRad() == Approx(degToRad(45.0f)));
  REQUIRE(r.drv.counters().recoveries >= 2u);  // power-up fallback + this one
}

TEST_CASE("SRV-05 a silent head is detected within its timeout and recovers when it talks again",
          "[servo][SRV-05]") {
  Rig r;
  r.run(15);
  REQUIRE(r.drv.healthy());
  r.talk = false;
  r.run(5);  // 500 ms: exactly the timeout, not yet past it
  REQUIRE(r.drv.healthy());
  r.run(1);
  REQUIRE((r.drv.faults() & kServoFaultSilent) != 0);
  REQUIRE((r.drv.faults() & kServoFaultFallback) != 0);
  REQUIRE((r.drv.faults() & kServoFaultStalled) == 0);  // silent is not reported as stalled
  REQUIRE(r.drv.counters().silent_events == 1u);
  r.talk = true;
  r.run(1);
  REQUIRE((r.drv.faults() & kServoFaultSilent) == 0);
  REQUIRE((r.drv.faults() & kServoFaultFallback) != 0);  // held until healthy long enough
  r.run(11);
  REQUIRE(r.drv.healthy());
}

TEST_CASE("SRV-05 a head never heard from is silent after the timeout", "[servo][SRV-05]") {
  ServoDriver drv;
  REQUIRE(drv.configure(ServoConfig{}, 1000) == ServoConfigError::ok);
  SectorCommand c;
  REQUIRE(drv.update(1000 + 400000, c));
  REQUIRE((drv.faults() & kServoFaultSilent) == 0);
  REQUIRE((drv.faults() & kServoFaultFallback) != 0);  // not yet known to work
  (void)drv.update(1000 + 600000, c);
  REQUIRE((drv.faults() & kServoFaultSilent) != 0);
}

TEST_CASE("SRV-06 a fault reported by the head itself triggers the fallback", "[servo][SRV-06]") {
  Rig r;
  r.run(15);
  REQUIRE(r.drv.healthy());
  r.now += kTick;
  r.drv.onStatus(HeadStatus{r.head.bearing, 0x01}, r.now);
  SectorCommand c;
  (void)r.drv.update(r.now, c);
  REQUIRE((r.drv.faults() & kServoFaultHeadReported) != 0);
  REQUIRE((r.drv.faults() & kServoFaultFallback) != 0);
  REQUIRE(r.drv.counters().head_fault_events == 1u);
}

TEST_CASE("SRV-07 beam bearings are cross-checked against the reported head bearing",
          "[servo][SRV-07]") {
  ServoDriver drv;
  REQUIRE(drv.configure(ServoConfig{}, 0) == ServoConfigError::ok);
  // No status yet: accepted on the beam frame's word, counted as unchecked.
  REQUIRE(drv.checkBeamBearing(0.1f, 1000) == BeamBearingCheck::unchecked);
  drv.onStatus(HeadStatus{degToRad(20.0f), 0}, 100000);
  REQUIRE(drv.checkBeamBearing(degToRad(22.0f), 100000) == BeamBearingCheck::consistent);
  // 100 ms later the head may have moved up to 12 deg (+5 deg tolerance).
  REQUIRE(drv.checkBeamBearing(degToRad(35.0f), 200000) == BeamBearingCheck::consistent);
  REQUIRE(drv.checkBeamBearing(degToRad(40.0f), 200000) == BeamBearingCheck::inconsistent);
  REQUIRE(drv.checkBeamBearing(degToRad(-60.0f), 100000) == BeamBearingCheck::inconsistent);
  REQUIRE(drv.checkBeamBearing(std::nanf(""), 100000) == BeamBearingCheck::inconsistent);
  REQUIRE(drv.counters().beams_consistent == 2u);
  REQUIRE(drv.counters().beams_inconsistent == 3u);
  REQUIRE(drv.counters().beams_unchecked == 1u);
  // Ping times at the ends of the clock's range are older than any timeout: unchecked, and no
  // overflow in the age (UBSan build).
  REQUIRE(drv.checkBeamBearing(degToRad(20.0f), std::numeric_limits<TimeUs>::min()) ==
          BeamBearingCheck::unchecked);
  REQUIRE(drv.checkBeamBearing(degToRad(20.0f), std::numeric_limits<TimeUs>::max()) ==
          BeamBearingCheck::unchecked);
  REQUIRE(drv.counters().beams_unchecked == 3u);
  // Non-finite status is rejected and does not move the reference.
  drv.onStatus(HeadStatus{std::nanf(""), 0}, 150000);
  REQUIRE(drv.counters().status_rejected == 1u);
  REQUIRE(drv.lastBearingRad() == Approx(degToRad(20.0f)));
}

TEST_CASE("SRV-08 bad configurations are refused with a reason and leave the driver unchanged",
          "[servo][SRV-08]") {
  ServoDriver drv;
  ServoConfig c;
  c.half_sector_rad = 0.0f;
  REQUIRE(drv.configure(c, 0) == ServoConfigError::bad_sector);
  REQUIRE_FALSE(drv.configured());
  c = ServoConfig{};
  c.step_rad = -1.0f;
  REQUIRE(drv.configure(c, 0) == ServoConfigError::bad_step);
  c = ServoConfig{};
  c.stall_timeout_us = c.status_timeout_us;
  REQUIRE(drv.configure(c, 0) == ServoConfigError::bad_timing);
  c = ServoConfig{};
  c.max_head_rate_rad_s = std::nanf("");
  REQUIRE(drv.configure(c, 0) == ServoConfigError::bad_rate);
  c = ServoConfig{};
  c.recommand_threshold_rad = -0.1f;
  REQUIRE(drv.configure(c, 0) == ServoConfigError::bad_threshold);
  REQUIRE(std::string(describe(ServoConfigError::bad_step)).find("step") != std::string::npos);
  SectorCommand out;
  REQUIRE_FALSE(drv.update(100000, out));  // unconfigured: never commands
}

TEST_CASE("SRV-09 steady-state driver steps do not allocate", "[servo][SRV-09]") {
  Rig r;
  r.run(3);
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 200; ++i) {
      r.drv.setDesiredCentre(degToRad(static_cast<float>(i % 120 - 60)));
      r.tick();
      (void)r.drv.checkBeamBearing(r.head.bearing, r.now);
    }
  });
  REQUIRE(r.sent > 0);
}
