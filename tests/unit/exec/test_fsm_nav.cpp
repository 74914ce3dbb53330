// Unit tests of the mission state machine and the navigation history (firmware/exec/sdd.md).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "firmware/exec/mission_fsm.hpp"
#include "firmware/exec/nav_history.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp;
using namespace uvp::exec;

TEST_CASE("EXE-01 the nominal mission path: configure, start, pause, resume, complete",
          "[fsm][EXE-01]") {
  MissionStateMachine m;
  REQUIRE(m.state() == MissionState::idle);
  REQUIRE(m.apply(MissionCommand::start).reason == RefusalReason::wrong_state);
  REQUIRE(m.state() == MissionState::idle);
  REQUIRE_FALSE(m.apply(MissionCommand::configure, RefusalReason::box_too_large).accepted);
  REQUIRE(m.apply(MissionCommand::configure, RefusalReason::bad_depth).reason ==
          RefusalReason::bad_depth);
  REQUIRE(m.state() == MissionState::idle);
  REQUIRE(m.apply(MissionCommand::configure).accepted);
  REQUIRE(m.state() == MissionState::configured);
  REQUIRE(m.apply(MissionCommand::start).accepted);
  REQUIRE(m.driving());
  REQUIRE(m.apply(MissionCommand::configure).reason == RefusalReason::wrong_state);
  REQUIRE(m.apply(MissionCommand::pause).accepted);
  REQUIRE(m.state() == MissionState::paused);
  REQUIRE_FALSE(m.driving());
  REQUIRE(m.apply(MissionCommand::pause).reason == RefusalReason::wrong_state);
  REQUIRE(m.apply(MissionCommand::resume).accepted);
  REQUIRE(m.state() == MissionState::exploring);
  m.onComplete();
  REQUIRE(m.state() == MissionState::complete);
  REQUIRE_FALSE(m.apply(MissionCommand::abort).accepted);
  REQUIRE(m.apply(MissionCommand::configure).accepted);  // a new mission after completion
}

TEST_CASE("EXE-02 supervisor faults move exploring to fault and back when healthy",
          "[fsm][EXE-02]") {
  MissionStateMachine m;
  REQUIRE(m.apply(MissionCommand::configure).accepted);
  m.onHealth(false);  // faults outside a running mission do not change the state
  REQUIRE(m.state() == MissionState::configured);
  REQUIRE(m.apply(MissionCommand::start).accepted);
  m.onHealth(false);
  REQUIRE(m.state() == MissionState::fault);
  REQUIRE_FALSE(m.driving());
  m.onComplete();  // a faulted mission is not complete
  REQUIRE(m.state() == MissionState::fault);
  m.onHealth(true);
  REQUIRE(m.state() == MissionState::exploring);
  // Paused during a fault stays paused when the fault clears.
  m.onHealth(false);
  REQUIRE(m.apply(MissionCommand::pause).accepted);
  m.onHealth(true);
  REQUIRE(m.state() == MissionState::paused);
  REQUIRE(m.apply(MissionCommand::abort).accepted);
  REQUIRE(m.state() == MissionState::aborted);
  REQUIRE(m.apply(MissionCommand::resume).reason == RefusalReason::wrong_state);
  REQUIRE(std::string(describe(MissionState::fault)) == "fault");
}

namespace {
NavState nav(TimeUs t, float n, float e, float yaw) {
  NavState s;
  s.time_us = t;
  s.north_m = n;
  s.east_m = e;
  s.yaw_rad = yaw;
  s.depth_m = 5.0f;
  return s;
}
}  // namespace

TEST_CASE("EXE-03 the pose at a ping is interpolated from the navigation history",
          "[nav][EXE-03]") {
  NavHistory h;
  NavState out;
  REQUIRE(h.poseAt(0, 100000, out) == NavLookup::empty);
  REQUIRE(h.push(nav(1000000, 0.0f, 0.0f, degToRad(170.0f))));
  REQUIRE(h.push(nav(1100000, 1.0f, 2.0f, degToRad(-170.0f))));
  REQUIRE(h.poseAt(1050000, 100000, out) == NavLookup::interpolated);
  REQUIRE(out.north_m == Approx(0.5f));
  REQUIRE(out.east_m == Approx(1.0f));
  REQUIRE(std::fabs(wrapPi(out.yaw_rad - kPi)) < 1e-4f);  // short arc through 180 deg
  REQUIRE(out.time_us == 1050000);
  REQUIRE(h.poseAt(1150000, 100000, out) == NavLookup::held_newest);
  REQUIRE(out.north_m == Approx(1.0f));
  REQUIRE(h.poseAt(1300000, 100000, out) == NavLookup::too_new);
  REQUIRE(h.poseAt(900000, 100000, out) == NavLookup::too_old);
  // Out of order and non-finite states are refused and counted.
  REQUIRE_FALSE(h.push(nav(1100000, 5.0f, 5.0f, 0.0f)));
  REQUIRE_FALSE(h.push(nav(1200000, std::nanf(""), 5.0f, 0.0f)));
  REQUIRE(h.refused() == 2u);
}

TEST_CASE("EXE-04 the history is bounded and keeps the newest states", "[nav][EXE-04]") {
  NavHistory h;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 100; ++i) {
      REQUIRE(h.push(nav(i * 100000, static_cast<float>(i), 0.0f, 0.0f)));
    }
  });
  REQUIRE(h.size() == kNavHistoryDepth);
  NavState out;
  REQUIRE(h.poseAt(50 * 100000, 0, out) == NavLookup::too_old);
  REQUIRE(h.poseAt(9850000, 0, out) == NavLookup::interpolated);
  REQUIRE(out.north_m == Approx(98.5f));
  REQUIRE(h.newest().north_m == Approx(99.0f));
}
