// FlightApp tests: state machine, supervisor, routing and bounds, with a fake MissionCore on the
// in-process bus and a BenchPeer as the rest of the vehicle (firmware/exec/sdd.md, EXE-1x).
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "firmware/exec/bench_peer.hpp"
#include "firmware/exec/flight_app.hpp"
#include "hal/clock.hpp"
#include "hal/inprocess/inprocess_bus.hpp"
#include "protocols/codec.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp;
using namespace uvp::exec;

namespace {

class FakeCore final : public MissionCore {
 public:
  ExplorerError configure(const MissionSpec& spec, GridConfigError& grid_error) override {
    GridGeometry geo;
    grid_error = GridGeometry::make(spec.box_origin_ne, spec.box_size_ne, spec.resolution_m, geo);
    if (grid_error != GridConfigError::ok) return ExplorerError::bad_box;
    if (!(spec.depth_m > 0.0f)) return ExplorerError::bad_depth;
    spec_ = spec;
    ++configures;
    return ExplorerError::ok;
  }
  void addBeam(const Beam& b) override {
    ++beams;
    last_beam = b;
  }
  void step(TimeUs, const NavState& nav, std::uint32_t iterations, ExplorerOutput& o) override {
    ++steps;
    last_iterations = iterations;
    last_nav = nav;
    o = out;
  }
  const Grid& grid() const override { return grid_; }

  ExplorerOutput out{};
  int configures = 0;
  int beams = 0;
  int steps = 0;
  std::uint32_t last_iterations = 0;
  Beam last_beam{};
  NavState last_nav{};

 private:
  MissionSpec spec_{};
  Grid grid_{};
};

constexpr TimeUs kPeriod = 100000;

// Everything of one test, statically sized; one per test case (about 400 KB, on the heap of the
// test only through this one `new` at set-up: the steady-state ticks are guarded).
struct Rig {
  hal::ManualClock clock{1000000};
  hal::InProcessHub hub{clock};
  hal::InProcessEndpoint* fw_ep = hub.attach();
  hal::InProcessEndpoint* peer_ep = hub.attach();
  FakeCore core;
  FlightApp app{core, *fw_ep};
  BenchPeer peer{*peer_ep, 1};
  FwConfig cfg{};
  int beams_per_tick = 3;

  explicit Rig(std::int32_t rx_budget = FwConfig{}.rx_frames_per_tick) {
    cfg.rx_frames_per_tick = rx_budget;
    core.out.surge_mps = 0.3f;
    core.out.heading_rad = 0.5f;
    core.out.depth_m = 5.0f;
    core.out.phase = ExplorerPhase::searching;
    REQUIRE(app.init(cfg, clock.nowUs()) == AppError::ok);
  }
  void tick() {
    clock.advance(kPeriod);
    peer.stepWorld(clock.nowUs(), kPeriod, beams_per_tick, 0.0f);
    app.pollBus(clock.nowUs());
    app.tick(clock.nowUs());
    peer.poll(512);
  }
  void ticks(int n) {
    for (int i = 0; i < n; ++i) tick();
  }
  void startMission() {
    ticks(12);  // servo healthy (1 s hold), nav flowing
    REQUIRE(peer.sendConfigure(Vec2f(-20, -20), Vec2f(40, 40), 0.5f, 5.0f, CameraSide::right) ==
            hal::CanStatus::ok);
    tick();
    REQUIRE(peer.inbox().last_reply.result == proto::ReplyResult::accepted);
    REQUIRE(peer.sendControl(proto::MissionCommand::start) == hal::CanStatus::ok);
    tick();
    REQUIRE(peer.inbox().last_reply.result == proto::ReplyResult::accepted);
    REQUIRE(app.state() == MissionState::exploring);
  }
};

}  // namespace

TEST_CASE("EXE-10 heartbeat from power-up at >= 1 Hz with state, uptime and counters",
          "[app][EXE-10]") {
  auto r = std::make_unique<Rig>();
  r->peer.nav_silent = true;
  r->peer.head_silent = true;
  r->app.pollBus(r->clock.nowUs());
  r->app.tick(r->clock.nowUs());
  r->peer.poll(64);
  REQUIRE(r->peer.inbox().heartbeats == 1u);  // the very first tick
  REQUIRE(r->peer.inbox().last_heartbeat.state == proto::FirmwareState::idle);
  r->ticks(100);  // 10 s, nothing else on the bus
  REQUIRE(r->peer.inbox().heartbeats >= 10u + 1u);
  // 21 at the 500 ms period (t = 0 .. 10 s), plus one at once for each safety fault that
  // appeared: navigation, servo status and sonar silent.
  REQUIRE(r->peer.inbox().heartbeats == 21u + 3u);
  REQUIRE(r->peer.inbox().last_heartbeat.uptime_ms == 10000u);
  REQUIRE((r->peer.inbox().last_heartbeat.fault_bits & kFaultNavTimeout) != 0);
  REQUIRE(r->peer.inbox().setpoints == 0u);  // no setpoints before a mission is configured
}

TEST_CASE("EXE-11 a configured and started mission drives the core with bounded work",
          "[app][EXE-11]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  REQUIRE(r->core.configures == 1);
  const std::uint32_t sp0 = r->peer.inbox().setpoints;
  r->ticks(20);
  REQUIRE(r->peer.inbox().setpoints - sp0 == 20u);  // one per tick
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps == Approx(0.3f).margin(1e-3));
  REQUIRE(r->peer.inbox().last_setpoints.heading_rad == Approx(0.5f).margin(1e-3));
  REQUIRE(r->peer.inbox().last_setpoints.depth_m == Approx(5.0f).margin(1e-2));
  REQUIRE(r->core.last_iterations == static_cast<std::uint32_t>(r->cfg.planner_iterations_per_tick));
  REQUIRE(r->core.beams > 0);
  // Beams carry the bearing of the frame and the interpolated pose at the ping.
  const Beam& b = r->core.last_beam;
  REQUIRE(b.pose.time_us == b.ping_time_us);
  REQUIRE(std::fabs(b.pose.yaw_rad - r->peer.vehicle.yaw_rad) < 0.1f);
  REQUIRE(r->peer.inbox().servo_commands > 0u);
  REQUIRE(r->peer.inbox().telemetry > 0u);
  // A burst of 100 beams in one tick reaches the core at most beams_per_tick per tick.
  r->beams_per_tick = 0;
  for (int i = 0; i < 100; ++i) {
    (void)r->peer.sendBeam(r->clock.nowUs() - 1000, r->peer.head_bearing_rad, true, 5.0f);
  }
  const int before = r->core.beams;
  r->tick();
  REQUIRE(r->core.beams - before == r->cfg.beams_per_tick);
  r->tick();
  REQUIRE(r->core.beams - before == 2 * r->cfg.beams_per_tick);
}

TEST_CASE("EXE-12 nav dropout: zero surge and fault bit within two ticks of the timeout; recovery",
          "[app][EXE-12][supervisor]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  r->ticks(5);
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps > 0.2f);
  r->peer.nav_silent = true;
  const TimeUs last_nav = r->clock.nowUs();
  int ticks_after_timeout = -1;
  for (int i = 0; i < 20; ++i) {
    r->tick();
    const TimeUs since = r->clock.nowUs() - last_nav;
    if (since > static_cast<TimeUs>(r->cfg.nav_timeout_ms) * 1000 && ticks_after_timeout < 0) {
      ticks_after_timeout = 0;
    }
    if (ticks_after_timeout >= 0) {
      if (r->peer.inbox().last_setpoints.surge_mps == 0.0f &&
          (r->peer.inbox().last_heartbeat.fault_bits & kFaultNavTimeout) != 0) {
        break;
      }
      ++ticks_after_timeout;
    }
  }
  REQUIRE(ticks_after_timeout >= 0);
  REQUIRE(ticks_after_timeout <= 2);
  // The heartbeat carrying the fault is sent in the tick the fault appears, not at its period:
  // in this rig that is the first tick past the timeout.
  REQUIRE(ticks_after_timeout == 0);
  REQUIRE(r->app.state() == MissionState::fault);
  REQUIRE((r->app.faultBits() & kFaultNavTimeout) != 0);
  // Hold depth: the depth demand stays the mission depth during the stop.
  REQUIRE(r->peer.inbox().last_setpoints.depth_m == Approx(5.0f).margin(1e-2));
  const int steps_in_fault = r->core.steps;
  r->ticks(5);
  REQUIRE(r->core.steps == steps_in_fault);  // the planner is not stepped while stopped
  REQUIRE(r->app.counters().nav_timeouts == 1u);
  r->peer.nav_silent = false;
  r->ticks(2);
  REQUIRE(r->app.state() == MissionState::exploring);
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps > 0.2f);
  REQUIRE((r->app.faultBits() & kFaultNavTimeout) == 0);
}

TEST_CASE("EXE-13 sonar silence, a stalled head, invalid nav and bus down also stop the vehicle",
          "[app][EXE-13][supervisor]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  SECTION("sonar silent") {
    r->peer.head_silent = true;
    r->ticks(r->cfg.sonar_timeout_ms / 100 + 2);
    REQUIRE((r->app.faultBits() & kFaultSonarTimeout) != 0);
    REQUIRE((r->app.faultBits() & kFaultServoTimeout) != 0);
    REQUIRE(r->peer.inbox().last_setpoints.surge_mps == 0.0f);
    r->peer.head_silent = false;
    r->ticks(15);
    REQUIRE(r->app.state() == MissionState::exploring);
  }
  SECTION("head stalled") {
    r->peer.head_stuck = true;
    r->ticks(r->cfg.servo_stall_timeout_ms / 100 + 2);
    REQUIRE((r->app.faultBits() & kFaultServo) != 0);
    REQUIRE((r->app.faultBits() & kFaultServoFallback) != 0);
    REQUIRE(r->app.state() == MissionState::fault);
    REQUIRE(r->peer.inbox().last_setpoints.surge_mps == 0.0f);
    REQUIRE(r->peer.inbox().last_servo.left_limit_rad == Approx(degToRad(-60.0f)).margin(1e-3));
    r->peer.head_stuck = false;
    r->ticks(15);
    REQUIRE(r->app.state() == MissionState::exploring);
  }
  SECTION("nav flags its solution invalid") {
    // Send invalid samples by hand: the world step would send valid ones.
    r->peer.nav_silent = true;
    NavState n = r->peer.vehicle;
    n.time_us = r->clock.nowUs() + kPeriod;
    (void)r->peer.sendNav(n, false);
    r->tick();
    REQUIRE((r->app.faultBits() & kFaultNavInvalid) != 0);
    REQUIRE(r->peer.inbox().last_setpoints.surge_mps == 0.0f);
    r->peer.nav_silent = false;
    r->ticks(2);
    REQUIRE(r->app.state() == MissionState::exploring);
  }
  SECTION("bus down and back") {
    r->hub.setDown(true);
    r->clock.advance(kPeriod);
    r->app.pollBus(r->clock.nowUs());
    r->app.tick(r->clock.nowUs());
    REQUIRE((r->app.faultBits() & kFaultBusDown) != 0);
    REQUIRE(r->app.state() == MissionState::fault);
    REQUIRE(r->app.lastSetpoints().surge_mps == 0.0f);
    REQUIRE(r->app.counters().tx_failed > 0u);
    r->hub.setDown(false);
    r->ticks(3);
    REQUIRE(r->app.state() == MissionState::exploring);
    REQUIRE(r->app.counters().bus_downs == 1u);
  }
}

TEST_CASE("EXE-14 forged commands are refused with a reason and counted", "[app][EXE-14]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  const std::uint32_t refused0 = r->app.counters().cmd_refused;
  SECTION("wrong commander") {
    r->peer.setCommander(9);
    (void)r->peer.sendControl(proto::MissionCommand::abort);
    r->tick();
    REQUIRE(r->peer.inbox().last_reply.result == proto::ReplyResult::refused);
    REQUIRE(r->peer.inbox().last_reply.reason == proto::RefusalReason::unknown_commander);
    REQUIRE(r->peer.inbox().last_reply.commander_id == 9);
    REQUIRE(r->app.counters().cmd_wrong_sender == 1u);
  }
  SECTION("bad CRC") {
    proto::MissionControlMsg m;
    m.commander_id = 1;
    m.command = proto::MissionCommand::abort;
    hal::CanFrame f;
    REQUIRE(proto::encode(m, 5, f) == proto::CodecStatus::ok);
    f.data[0] ^= 0x5A;
    (void)r->peer.sendRaw(f);
    r->tick();
    REQUIRE(r->peer.inbox().last_reply.result == proto::ReplyResult::refused);
    REQUIRE(r->peer.inbox().last_reply.reason == proto::RefusalReason::bad_crc);
    REQUIRE(r->app.counters().cmd_bad_crc == 1u);
  }
  SECTION("replayed frame (same counter)") {
    (void)r->peer.sendControl(proto::MissionCommand::pause);
    r->tick();
    REQUIRE(r->app.state() == MissionState::paused);
    (void)r->peer.sendControl(proto::MissionCommand::resume);
    r->tick();
    REQUIRE(r->app.state() == MissionState::exploring);
    // Replay: the same frame as the last one, counter included.
    proto::MissionControlMsg m;
    m.commander_id = 1;
    m.command = proto::MissionCommand::abort;
    m.request_seq = 77;
    hal::CanFrame f;
    const std::uint8_t last = static_cast<std::uint8_t>((r->peer.tx_control.nextCounter() + 15) & 15);
    REQUIRE(proto::encode(m, last, f) == proto::CodecStatus::ok);
    (void)r->peer.sendRaw(f);
    r->tick();
    REQUIRE(r->peer.inbox().last_reply.reason == proto::RefusalReason::stale_counter);
    REQUIRE(r->peer.inbox().last_reply.request_seq == 77);
    REQUIRE(r->peer.inbox().last_reply.command == proto::MissionCommand::abort);
    REQUIRE(r->app.counters().cmd_stale == 1u);
  }
  REQUIRE(r->app.state() == MissionState::exploring);
  REQUIRE(r->app.counters().cmd_refused == refused0 + 1);
  REQUIRE(r->peer.inbox().last_heartbeat.cmd_refused >= 0u);
}

TEST_CASE("EXE-14 commands out of state, too deep or too large are refused with their reason",
          "[app][EXE-14]") {
  auto r = std::make_unique<Rig>();
  r->ticks(3);
  (void)r->peer.sendControl(proto::MissionCommand::start);
  r->tick();
  REQUIRE(r->peer.inbox().last_reply.reason == proto::RefusalReason::wrong_state);
  (void)r->peer.sendConfigure(Vec2f(0, 0), Vec2f(40, 40), 0.5f, r->cfg.max_depth_m + 1.0f,
                              CameraSide::left);
  r->tick();
  REQUIRE(r->peer.inbox().last_reply.reason == proto::RefusalReason::bad_depth);
  (void)r->peer.sendConfigure(Vec2f(0, 0), Vec2f(600, 600), 0.5f, 5.0f, CameraSide::left);
  r->tick();
  REQUIRE(r->peer.inbox().last_reply.reason == proto::RefusalReason::box_too_large);
  (void)r->peer.sendConfigure(Vec2f(0, 0), Vec2f(40, 40), 0.0f, 5.0f, CameraSide::left);
  r->tick();
  REQUIRE(r->peer.inbox().last_reply.reason == proto::RefusalReason::bad_resolution);
  REQUIRE(r->app.state() == MissionState::idle);
  REQUIRE(r->core.configures == 0);
  REQUIRE(r->app.counters().cmd_refused == 4u);
}

TEST_CASE("EXE-15 every setpoint is bounded: speed limit, mission depth, goals inside the box",
          "[app][EXE-15]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  r->core.out.surge_mps = 5.0f;
  r->core.out.depth_m = 50.0f;
  r->tick();
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps == Approx(r->cfg.max_speed_mps).margin(1e-3));
  REQUIRE(r->peer.inbox().last_setpoints.depth_m == Approx(5.0f).margin(1e-2));
  REQUIRE(r->app.counters().setpoints_clamped >= 1u);
  r->core.out.surge_mps = -1.0f;
  r->core.out.depth_m = 5.0f;
  r->tick();
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps == 0.0f);
  r->core.out.surge_mps = 0.3f;
  r->core.out.has_target = true;
  r->core.out.target_ne = Vec2f(100.0f, 0.0f);  // outside the 40 m box
  r->tick();
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps == 0.0f);
  REQUIRE(r->app.counters().setpoints_rejected == 1u);
  r->core.out.target_ne = Vec2f(5.0f, 5.0f);
  r->core.out.heading_rad = std::nanf("");
  r->tick();
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps == 0.0f);
  REQUIRE(std::isfinite(r->peer.inbox().last_setpoints.heading_rad));
  REQUIRE(r->app.counters().setpoints_rejected == 2u);
  r->core.out.heading_rad = 1.0f;
  r->tick();
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps == Approx(0.3f).margin(1e-3));
  // Completion ends the mission: zero surge from then on.
  r->core.out.phase = ExplorerPhase::complete;
  r->tick();
  REQUIRE(r->app.state() == MissionState::complete);
  r->tick();
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps == 0.0f);
}

TEST_CASE("EXE-16 junk on the bus is counted and bounded per tick; control continues",
          "[app][EXE-16]") {
  auto r = std::make_unique<Rig>(64);
  r->startMission();
  // Unknown ids, wrong lengths, bad CRCs and replays, far more than one tick's budget.
  hal::CanFrame junk;
  for (int i = 0; i < 200; ++i) {
    junk = hal::CanFrame{};
    junk.id = static_cast<std::uint32_t>(0x100 + i);
    junk.len = 8;
    (void)r->peer.sendRaw(junk);
  }
  hal::CanFrame bad_len;
  proto::ServoStatusMsg st;
  REQUIRE(proto::encode(st, 0, bad_len) == proto::CodecStatus::ok);
  bad_len.len = 4;
  (void)r->peer.sendRaw(bad_len);
  hal::CanFrame bad_crc;
  NavState n = r->peer.vehicle;
  REQUIRE(proto::encode(proto::NavStateMsg{}, 3, bad_crc) == proto::CodecStatus::ok);
  bad_crc.data[5] ^= 1;
  (void)r->peer.sendRaw(bad_crc);
  (void)n;
  const std::uint32_t rx0 = r->app.counters().rx_frames;
  r->clock.advance(kPeriod);
  r->app.pollBus(r->clock.nowUs());
  REQUIRE(r->app.counters().rx_frames - rx0 == static_cast<std::uint32_t>(r->cfg.rx_frames_per_tick));
  REQUIRE(r->app.counters().rx_budget_hits >= 1u);
  r->app.tick(r->clock.nowUs());
  r->peer.poll(512);
  r->ticks(5);
  REQUIRE(r->app.counters().rx_unknown_id == 200u);
  REQUIRE(r->app.counters().rx_bad_length == 1u);
  REQUIRE(r->app.counters().rx_bad_crc == 1u);
  REQUIRE(r->peer.inbox().last_heartbeat.rx_rejected >= 202u);
  REQUIRE(r->app.state() == MissionState::exploring);
  REQUIRE(r->peer.inbox().last_setpoints.surge_mps > 0.2f);
}

TEST_CASE("EXE-17 beams with a wrong bearing or without a pose are dropped and counted",
          "[app][EXE-17]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  r->beams_per_tick = 0;
  r->tick();
  const int before = r->core.beams;
  // 90 deg away from the head's reported bearing, at the same time: inconsistent.
  (void)r->peer.sendBeam(r->clock.nowUs(), r->peer.head_bearing_rad + degToRad(90.0f), true, 4.0f);
  // Ten seconds old: no navigation that far back.
  (void)r->peer.sendBeam(r->clock.nowUs() - 10000000, r->peer.head_bearing_rad, true, 4.0f);
  r->tick();
  r->tick();
  REQUIRE(r->core.beams == before);
  REQUIRE(r->app.counters().beams_bad_bearing == 1u);
  REQUIRE(r->app.counters().beams_no_pose == 1u);
  REQUIRE((r->app.faultBits() & kFaultBeamsRejected) != 0);
}

TEST_CASE("EXE-16 navigation and ping times beyond 2^62 us are refused as bad values",
          "[app][EXE-16]") {
  // The wire carries unsigned 64-bit times and the firmware clock is signed: a time of 2^63 or
  // more would turn negative, and its difference with the clock overflow (fuzz_executive found
  // a ping time of 2^63 reaching the servo driver's bearing check).
  auto r = std::make_unique<Rig>();
  r->startMission();
  r->beams_per_tick = 0;
  r->tick();
  const int beams_before = r->core.beams;
  const std::uint32_t bad_before = r->app.counters().rx_bad_value;
  const std::uint32_t nav_before = r->app.counters().nav_accepted;
  hal::CanFrame f;
  proto::SonarBeamMsg beam;
  beam.head_bearing_rad = r->peer.head_bearing_rad;
  beam.detected = true;
  beam.range_m = 4.0f;
  beam.ping_time_us = std::uint64_t{1} << 63;
  REQUIRE(r->peer.tx_beam.encode(beam, f) == proto::CodecStatus::ok);
  REQUIRE(r->peer.sendRaw(f) == hal::CanStatus::ok);
  proto::NavStateMsg nav;
  nav.valid = true;
  nav.time_of_validity_us = ~std::uint64_t{0};
  REQUIRE(r->peer.tx_nav.encode(nav, f) == proto::CodecStatus::ok);
  REQUIRE(r->peer.sendRaw(f) == hal::CanStatus::ok);
  beam.ping_time_us = (std::uint64_t{1} << 62) + 1;
  REQUIRE(r->peer.tx_beam.encode(beam, f) == proto::CodecStatus::ok);
  REQUIRE(r->peer.sendRaw(f) == hal::CanStatus::ok);
  r->tick();
  CHECK(r->app.counters().rx_bad_value == bad_before + 3);
  CHECK(r->core.beams == beams_before);
  // The refused navigation sample did not enter the history: the healthy stream goes on.
  r->ticks(3);
  CHECK(r->app.counters().nav_accepted >= nav_before + 3);
  CHECK(r->app.state() == MissionState::exploring);
  CHECK((r->app.faultBits() & kSafetyFaults) == 0);
}

TEST_CASE("EXE-18 steady-state polling and ticking do not allocate", "[app][EXE-18]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  r->ticks(5);
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 100; ++i) r->tick();
    // Faults and recoveries are steady state too.
    r->peer.nav_silent = true;
    for (int i = 0; i < 10; ++i) r->tick();
    r->peer.nav_silent = false;
    for (int i = 0; i < 10; ++i) r->tick();
  });
  REQUIRE(r->app.state() == MissionState::exploring);
  REQUIRE(r->app.counters().nav_timeouts == 1u);
}

TEST_CASE("EXE-19 navigation whose clock jumps back restarts the history instead of starving",
          "[app][EXE-19]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  r->ticks(3);
  // The navigation system restarts: its time of validity starts again near zero.
  r->peer.nav_silent = true;
  for (int i = 0; i < 3; ++i) {
    NavState n = r->peer.vehicle;
    n.time_us = 1000 + i * kPeriod;
    (void)r->peer.sendNav(n);
    r->clock.advance(kPeriod);
    r->app.pollBus(r->clock.nowUs());
    r->app.tick(r->clock.nowUs());
    r->peer.poll(512);
  }
  REQUIRE(r->app.counters().nav_resyncs == 1u);
  REQUIRE(r->app.state() == MissionState::exploring);
  REQUIRE((r->app.faultBits() & kFaultNavTimeout) == 0);
}

TEST_CASE("EXE-35 beams that cannot be posed stop the vehicle after the sonar timeout, and it resumes",
          "[app][EXE-35]") {
  auto r = std::make_unique<Rig>();
  r->startMission();
  r->ticks(60);  // past 6 s of clock, so that a stamp 5 s behind is still a valid time
  REQUIRE((r->app.faultBits() & kSafetyFaults) == 0);
  // Navigation keeps flowing but stamped 5 s behind the sonar's pings (advancing, so it is
  // accepted as navigation): no beam finds a pose, the map stops growing.
  r->peer.nav_silent = true;
  const std::uint64_t no_pose0 = r->app.counters().beams_no_pose;
  const int timeout_ticks = FwConfig{}.sonar_timeout_ms / static_cast<int>(kPeriod / 1000);
  bool stopped = false;
  int stopped_after = 0;
  for (int i = 0; i < timeout_ticks + 5 && !stopped; ++i) {
    NavState n = r->peer.vehicle;
    n.time_us = r->clock.nowUs() + kPeriod - 5000000;
    (void)r->peer.sendNav(n);
    r->tick();
    stopped = (r->app.faultBits() & kFaultSonarTimeout) != 0;
    stopped_after = i + 1;
  }
  INFO("stopped after " << stopped_after << " ticks; timeout " << timeout_ticks << " ticks; nav accepted " << r->app.counters().nav_accepted << " refused " << r->app.counters().nav_refused << " resyncs " << r->app.counters().nav_resyncs);
  REQUIRE(r->app.counters().beams_no_pose > no_pose0);
  REQUIRE(stopped);
  REQUIRE(stopped_after >= timeout_ticks - 1);  // not before the timeout
  REQUIRE(r->app.state() == MissionState::fault);
  REQUIRE((r->app.faultBits() & kFaultNavTimeout) == 0);  // the navigation itself is alive
  // Correctly stamped navigation again: beams are posed, the vehicle explores by itself.
  r->peer.nav_silent = false;
  r->ticks(3);
  REQUIRE((r->app.faultBits() & kFaultSonarTimeout) == 0);
  REQUIRE(r->app.state() == MissionState::exploring);
}
