#include "firmware/exec/self_check.hpp"

#include <cstdio>

#include "firmware/exec/bench_peer.hpp"
#include "firmware/exec/flight_app.hpp"
#include "firmware/support/heap_monitor.hpp"
#include "hal/clock.hpp"
#include "hal/inprocess/inprocess_bus.hpp"

namespace uvp::exec {

namespace {

struct Report {
  char* buf;
  std::size_t cap;
  std::size_t used = 0;
  bool all_ok = true;
  void check(bool ok, const char* what) {
    if (!ok) all_ok = false;
    if (cap == 0 || used >= cap) return;
    const int n = std::snprintf(buf + used, cap - used, "%s %s\n", ok ? "PASS" : "FAIL", what);
    if (n > 0) used += static_cast<std::size_t>(n) < cap - used ? static_cast<std::size_t>(n) : cap - used - 1;
  }
  void info(const char* what) {
    if (cap == 0 || used >= cap) return;
    const int n = std::snprintf(buf + used, cap - used, "INFO %s\n", what);
    if (n > 0) used += static_cast<std::size_t>(n) < cap - used ? static_cast<std::size_t>(n) : cap - used - 1;
  }
};

}  // namespace

bool runSelfCheck(MissionCore& core, const FwConfig& config, char* report, std::size_t cap) {
  if (cap > 0) report[0] = '\0';
  Report r{report, cap};
  static hal::ManualClock clock(1000000);
  static hal::InProcessHub hub(clock);
  hal::InProcessEndpoint* fw_ep = hub.attach();
  hal::InProcessEndpoint* peer_ep = hub.attach();
  if (fw_ep == nullptr || peer_ep == nullptr) {
    r.check(false, "in-process hub endpoints");
    return false;
  }
  static FlightApp app(core, *fw_ep);
  static BenchPeer peer(*peer_ep, static_cast<std::uint8_t>(config.commander_id));
  FwConfig cfg = config;
  // A small world: two structures the sonar can see from the start.
  (void)peer.scene.push_back(BenchPeer::Circle{Vec2f(12.0f, 0.0f), 4.0f});
  (void)peer.scene.push_back(BenchPeer::Circle{Vec2f(-8.0f, 10.0f), 2.5f});
  peer.scene_max_range_m = cfg.sonar_max_range_m;
  r.check(app.init(cfg, clock.nowUs()) == AppError::ok, "FlightApp init with the given config");

  const TimeUs period = static_cast<TimeUs>(cfg.control_period_ms) * 1000;
  auto tick = [&](int beams) {
    clock.advance(period);
    peer.stepWorld(clock.nowUs(), period, beams, 0.0f);
    app.pollBus(clock.nowUs());
    app.tick(clock.nowUs());
    peer.poll(256);
  };

  // Power-up: a heartbeat on the very first tick, before any mission.
  app.pollBus(clock.nowUs());
  app.tick(clock.nowUs());
  peer.poll(256);
  r.check(peer.inbox().heartbeats == 1, "heartbeat on the first tick after power-up");
  r.check(peer.inbox().last_heartbeat.state == proto::FirmwareState::idle, "state idle at power-up");

  for (int i = 0; i < 5; ++i) tick(3);
  (void)peer.sendConfigure(Vec2f(-20.0f, -20.0f), Vec2f(40.0f, 40.0f), 0.5f, 5.0f,
                           CameraSide::right);
  tick(3);
  r.check(peer.inbox().replies == 1 &&
              peer.inbox().last_reply.result == proto::ReplyResult::accepted,
          "configure accepted");
  (void)peer.sendControl(proto::MissionCommand::start);
  tick(3);
  r.check(peer.inbox().last_reply.command == proto::MissionCommand::start &&
              peer.inbox().last_reply.result == proto::ReplyResult::accepted,
          "start accepted");
  for (int i = 0; i < 20; ++i) tick(3);
  r.check(app.state() == MissionState::exploring, "exploring after start with healthy inputs");

  // Steady state: no allocation at all from here on (50 ticks, the core getting going, the
  // dropout and the recovery, the refused and the accepted command).
  const std::uint64_t before = heap::threadAllocations();
  const std::uint32_t sp_before = peer.inbox().setpoints;
  const std::uint32_t servo_before = peer.inbox().servo_commands;
  for (int i = 0; i < 50; ++i) tick(3);
  r.check(peer.inbox().setpoints - sp_before == 50, "one setpoint frame per tick");
  r.check(peer.inbox().servo_commands > servo_before, "servo commands sent");
  r.check(peer.inbox().heartbeats >=
              static_cast<std::uint32_t>(1 + (76 * cfg.control_period_ms) / cfg.heartbeat_period_ms),
          "heartbeat at its period (>= 1 Hz)");

  // Let the core get going (a real core scans in place first): up to 60 s of mission time.
  bool moving = false;
  for (int i = 0; i < 600 && !moving; ++i) {
    tick(3);
    moving = peer.inbox().last_setpoints.surge_mps > 0.0f;
  }
  r.check(moving, "core commands forward speed before the dropout");
  // Navigation dropout: zero surge and the nav fault bit within two ticks after the timeout.
  peer.nav_silent = true;
  const int timeout_ticks = cfg.nav_timeout_ms / cfg.control_period_ms;
  for (int i = 0; i < timeout_ticks + 2; ++i) tick(3);
  r.check(peer.inbox().last_setpoints.surge_mps == 0.0f && app.state() == MissionState::fault &&
              (app.faultBits() & kFaultNavTimeout) != 0,
          "nav dropout: zero surge + fault bit within two ticks after the timeout");
  peer.nav_silent = false;
  for (int i = 0; i < 3; ++i) tick(3);
  r.check(app.state() == MissionState::exploring && (app.faultBits() & kFaultNavTimeout) == 0,
          "nav back: exploring again");

  // A command from a stranger is refused and counted.
  const std::uint32_t refused = app.counters().cmd_refused;
  peer.setCommander(static_cast<std::uint8_t>(cfg.commander_id == 254 ? 253 : cfg.commander_id + 1));
  (void)peer.sendControl(proto::MissionCommand::abort);
  tick(3);
  peer.setCommander(static_cast<std::uint8_t>(cfg.commander_id));
  r.check(app.counters().cmd_refused == refused + 1 && app.state() == MissionState::exploring &&
              peer.inbox().last_reply.reason == proto::RefusalReason::unknown_commander,
          "command from another sender refused");
  (void)peer.sendControl(proto::MissionCommand::abort);
  tick(3);
  r.check(app.state() == MissionState::aborted, "abort from the commander accepted");
  r.check(heap::threadAllocations() == before,
          "zero heap allocations in every tick after the mission started");
  r.check(peer.inbox().rejected == 0, "every firmware frame decodes with a valid E2E CRC");
  return r.all_ok;
}

}  // namespace uvp::exec
