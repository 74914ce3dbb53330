// vcan test peer for uvp-fw (runs inside user-mode Linux through tests/vcan/run_in_uml.sh).
//
//   fw_vcan_peer --fw PATH/uvp-fw --scenario NAME [--iface vcan0]
//
// Opens the interface with the HAL's SocketCAN backend, starts uvp-fw on it (posix_spawn) and
// plays the rest of the vehicle with BenchPeer: navigation, a sweeping sonar head and the
// mission commander. Scenarios (firmware/exec/sdd.md, EXE-3x):
//   mission  heartbeat from start; configure + start accepted; setpoints and servo commands flow
//   dropout  navigation stops: zero surge + nav fault bit in time; navigation back: recovery
//   flood    cangen random frames + forged frames (bad lengths, bad CRCs, counter jumps, replays,
//            unknown ids) while the mission runs: counted, uvp-fw alive, control continues
//   ifdown   ip link set IFACE down / up: uvp-fw recovers by itself
// Exit 0 when every check passed; each check prints a PASS/FAIL line. Host test code.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/exec/bench_peer.hpp"
#include "firmware/exec/flight_app.hpp"
#include "hal/clock.hpp"
#include "hal/socketcan/socketcan_bus.hpp"
#include "protocols/codec.hpp"

extern char** environ;

namespace {

using namespace uvp;
using namespace uvp::exec;

int g_failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "PASS" : "FAIL", what.c_str());
  std::fflush(stdout);
  if (!ok) ++g_failures;
}

pid_t spawnProcess(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

// SIGTERM, then wait up to `timeout_ms`; SIGKILL if it does not stop. Returns the exit status
// (or -1 when killed / not a normal exit).
int stopProcess(pid_t pid, int timeout_ms) {
  if (pid <= 0) return -1;
  (void)kill(pid, SIGTERM);
  for (int waited = 0; waited < timeout_ms; waited += 20) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    usleep(20000);
  }
  (void)kill(pid, SIGKILL);
  int st = 0;
  (void)waitpid(pid, &st, 0);
  return -1;
}

bool alive(pid_t pid) {
  int st = 0;
  return waitpid(pid, &st, WNOHANG) == 0;
}

struct Session {
  hal::SocketCanBus bus;
  hal::MonotonicClock clock;
  BenchPeer peer{bus, 1};
  TimeUs period = 100000;
  TimeUs next = 0;
  TimeUs last_nav_sent = 0;
  TimeUs last_step_us = 0;
  // Per-tick observations for the timing checks.
  TimeUs first_zero_surge_after = 0;
  TimeUs first_nav_fault_hb = 0;

  bool open(const char* iface) {
    hal::SocketCanOptions o;
    o.reopen_interval_us = 200000;
    const hal::CanStatus st = bus.open(iface, nullptr, 0, o);
    if (st != hal::CanStatus::ok) {
      std::printf("cannot open %s: %s (errno %d)\n", iface, hal::describe(st), bus.lastErrno());
      return false;
    }
    next = clock.nowUs();
    return true;
  }
  // One 100 ms peer step: world, then read everything the firmware sent.
  void step(int beams = 3) {
    next += period;
    (void)clock.sleepUntil(next);
    const TimeUs now = clock.nowUs();
    last_step_us = now;
    bus.service(now);
    peer.stepWorld(now, period, beams, 8.0f);
    if (!peer.nav_silent) last_nav_sent = now;
    peer.poll(4096);
  }
  void run(TimeUs duration_us, int beams = 3) {
    const TimeUs end = clock.nowUs() + duration_us;
    for (int guard = 0; guard < 100000 && clock.nowUs() < end; ++guard) step(beams);
  }
  // Steps until pred() or timeout; returns the time of the step at which it was first seen
  // true (that of the previous step when it already holds), 0 on timeout.
  template <typename Pred>
  TimeUs waitFor(Pred pred, TimeUs timeout_us, int beams = 3) {
    if (pred()) return last_step_us;
    const TimeUs end = clock.nowUs() + timeout_us;
    for (int guard = 0; guard < 100000 && clock.nowUs() < end; ++guard) {
      step(beams);
      if (pred()) return last_step_us;
    }
    return 0;
  }
};

bool startMission(Session& s) {
  (void)s.peer.sendConfigure(Vec2f(-20.0f, -20.0f), Vec2f(40.0f, 40.0f), 0.5f, 5.0f,
                             CameraSide::right);
  const std::uint32_t r0 = s.peer.inbox().replies;
  const bool configured = s.waitFor([&] { return s.peer.inbox().replies > r0; }, 2000000) != 0 &&
                          s.peer.inbox().last_reply.result == proto::ReplyResult::accepted;
  check(configured, "configure accepted over vcan");
  (void)s.peer.sendControl(proto::MissionCommand::start);
  const std::uint32_t r1 = s.peer.inbox().replies;
  const bool started = s.waitFor([&] { return s.peer.inbox().replies > r1; }, 2000000) != 0 &&
                       s.peer.inbox().last_reply.result == proto::ReplyResult::accepted;
  check(started, "start accepted over vcan");
  return configured && started;
}

bool exploringHealthy(const Session& s) {
  const auto& hb = s.peer.inbox().last_heartbeat;
  return hb.state == proto::FirmwareState::exploring && (hb.fault_bits & kSafetyFaults) == 0;
}

void scenarioMission(Session& s) {
  if (!startMission(s)) return;
  const std::uint32_t sp0 = s.peer.inbox().setpoints;
  const std::uint32_t sv0 = s.peer.inbox().servo_commands;
  const std::uint32_t tm0 = s.peer.inbox().telemetry;
  s.run(3000000);
  const std::uint32_t sp = s.peer.inbox().setpoints - sp0;
  check(sp >= 24 && sp <= 36, "setpoints at 10 Hz over 3 s (got " + std::to_string(sp) + ")");
  check(s.peer.inbox().servo_commands - sv0 >= 2, "servo commands received");
  check(s.peer.inbox().telemetry - tm0 >= 2, "telemetry received");
  s.waitFor([&] { return exploringHealthy(s); }, 1500000);
  check(exploringHealthy(s), "heartbeat: exploring, no safety fault");
  const auto& sp_msg = s.peer.inbox().last_setpoints;
  check(sp_msg.depth_m > 4.99f && sp_msg.depth_m < 5.01f, "depth setpoint = mission depth");
}

void scenarioDropout(Session& s) {
  if (!startMission(s)) return;
  s.run(1000000);
  // The core scans in place first (zero surge): wait until it drives, so that "zero surge"
  // below means something.
  const TimeUs t_moving =
      s.waitFor([&] { return s.peer.inbox().last_setpoints.surge_mps > 0.0f; }, 25000000);
  check(t_moving != 0, "core drives forward before the dropout");
  check(exploringHealthy(s), "exploring before the dropout");
  s.peer.nav_silent = true;
  const TimeUs t_last_nav = s.last_nav_sent;
  const TimeUs timeout_us = FwConfig{}.nav_timeout_ms * 1000;
  const TimeUs t_zero = s.waitFor([&] { return s.peer.inbox().last_setpoints.surge_mps == 0.0f; },
                                  3000000);
  const TimeUs t_fault = s.waitFor(
      [&] { return (s.peer.inbox().last_heartbeat.fault_bits & kFaultNavTimeout) != 0; }, 3000000);
  // Within two ticks after the timeout (+ one peer step of observation latency).
  check(t_zero != 0 && t_zero - t_last_nav <= timeout_us + 3 * s.period + 50000,
        "zero surge within two ticks after the nav timeout (" +
            std::to_string((t_zero - t_last_nav) / 1000) + " ms after the last nav frame)");
  // A heartbeat goes out at once when a safety fault appears.
  check(t_fault != 0 && t_fault - t_last_nav <= timeout_us + 3 * s.period + 50000,
        "nav fault bit in the heartbeat (" + std::to_string((t_fault - t_last_nav) / 1000) +
            " ms after the last nav frame)");
  check(s.peer.inbox().last_heartbeat.state == proto::FirmwareState::fault, "state fault");
  s.peer.nav_silent = false;
  const TimeUs t_back = s.waitFor([&] { return exploringHealthy(s); }, 3000000);
  check(t_back != 0, "nav back: exploring again, fault bit cleared");
}

void scenarioFlood(Session& s, const std::string& iface) {
  if (!startMission(s)) return;
  s.run(1500000);
  const std::uint32_t rej0 = s.peer.inbox().last_heartbeat.rx_rejected;
  const std::uint32_t sp0 = s.peer.inbox().setpoints;
  const TimeUs t0 = s.clock.nowUs();
  // cangen: random ids, lengths and data, classic and FD, one frame every millisecond.
  const pid_t gen = spawnProcess({"cangen", iface, "-g", "1", "-I", "r", "-L", "r", "-D", "r",
                                  "-e", "-f", "-m"});
  check(gen > 0, "cangen started");
  std::uint32_t forged = 0;
  hal::CanFrame f;
  const TimeUs t_end = s.clock.nowUs() + 4000000;
  for (int guard = 0; guard < 1000 && s.clock.nowUs() < t_end; ++guard) {
    // Forgeries on the firmware's own ids, every peer step.
    proto::ServoStatusMsg st;
    st.head_bearing_rad = s.peer.head_bearing_rad;
    (void)proto::encode(st, 0, f);
    f.len = 5;  // bad length
    (void)s.peer.sendRaw(f);
    proto::NavStateMsg nav;
    nav.north_m = 1000.0f;  // would be a jump in position if accepted
    nav.time_of_validity_us = static_cast<std::uint64_t>(s.clock.nowUs());
    nav.valid = true;
    (void)proto::encode(nav, 1, f);
    f.data[3] ^= 0x40;  // bad CRC
    (void)s.peer.sendRaw(f);
    hal::CanFrame unknown;
    unknown.id = 0x7A0;
    unknown.len = 8;
    (void)s.peer.sendRaw(unknown);  // unknown id (dropped by the kernel filter of uvp-fw)
    // Replay of the last servo status: same counter.
    proto::ServoStatusMsg st2;
    st2.head_bearing_rad = s.peer.head_bearing_rad;
    const std::uint8_t last = static_cast<std::uint8_t>((s.peer.tx_servo.nextCounter() + 15) & 15);
    (void)proto::encode(st2, last, f);
    (void)s.peer.sendRaw(f);
    // Counter jump on the beam stream: skip three counters (frames "lost"), data still usable.
    if (guard % 5 == 0) {
      hal::CanFrame skip;
      proto::SonarBeamMsg b;
      (void)s.peer.tx_beam.encode(b, skip);
      (void)s.peer.tx_beam.encode(b, skip);
      (void)s.peer.tx_beam.encode(b, skip);  // not sent
    }
    forged += 4;
    s.step();
  }
  const int gen_status = stopProcess(gen, 2000);
  (void)gen_status;
  s.run(1500000);
  const std::uint32_t rej = s.peer.inbox().last_heartbeat.rx_rejected - rej0;
  const std::uint32_t sp = s.peer.inbox().setpoints - sp0;
  const double secs = static_cast<double>(s.clock.nowUs() - t0) * 1e-6;
  check(rej >= forged / 2, "junk counted as rejected by uvp-fw (" + std::to_string(rej) +
                               " rejected, " + std::to_string(forged) + " forged + cangen)");
  check(sp >= static_cast<std::uint32_t>(9.0 * secs - 2.0),
        "setpoints kept flowing at 10 Hz during the flood (" + std::to_string(sp) + " in " +
            std::to_string(secs).substr(0, 4) + " s)");
  s.waitFor([&] { return exploringHealthy(s); }, 2000000);
  check(exploringHealthy(s), "exploring and healthy after the flood");
}

void scenarioIfDown(Session& s, const std::string& iface) {
  if (!startMission(s)) return;
  s.run(1500000);
  const std::uint32_t hb0 = s.peer.inbox().heartbeats;
  const std::string down = "ip link set " + iface + " down";
  const std::string up = "ip link set " + iface + " up";
  check(std::system(down.c_str()) == 0, "interface down");
  s.run(1500000);
  check(std::system(up.c_str()) == 0, "interface up");
  const std::uint32_t hb1 = s.peer.inbox().heartbeats;
  const TimeUs t_hb = s.waitFor([&] { return s.peer.inbox().heartbeats >= hb1 + 2; }, 5000000);
  check(t_hb != 0, "heartbeats resume after the interface comes back");
  check(hb1 >= hb0, "peer kept running");
  const TimeUs t_ok = s.waitFor([&] { return exploringHealthy(s); }, 5000000);
  check(t_ok != 0, "uvp-fw back to exploring, no safety fault, by itself");
  check(s.peer.inbox().last_heartbeat.bus_errors > 0, "uvp-fw counted the bus-down");
}

}  // namespace

int main(int argc, char** argv) {
  std::string fw, scenario, iface = "vcan0";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--fw") fw = argv[i + 1];
    else if (k == "--scenario") scenario = argv[i + 1];
    else if (k == "--iface") iface = argv[i + 1];
  }
  if (fw.empty() || scenario.empty()) {
    std::fprintf(stderr, "usage: fw_vcan_peer --fw PATH --scenario mission|dropout|flood|ifdown\n");
    return 2;
  }
  static Session s;
  if (!s.open(iface.c_str())) return 1;
  // Structures the simulated head can see (the mission box is 40 m around the origin).
  (void)s.peer.scene.push_back(BenchPeer::Circle{Vec2f(12.0f, 0.0f), 4.0f});
  (void)s.peer.scene.push_back(BenchPeer::Circle{Vec2f(-8.0f, 10.0f), 2.5f});
  // Heartbeats from start: the peer listens before uvp-fw starts.
  const TimeUs t_spawn = s.clock.nowUs();
  const pid_t fw_pid = spawnProcess({fw, "--can", iface});
  check(fw_pid > 0, "uvp-fw started");
  if (fw_pid <= 0) return 1;
  const TimeUs t_hb = s.waitFor([&] { return s.peer.inbox().heartbeats > 0; }, 3000000);
  check(t_hb != 0 && t_hb - t_spawn <= 1000000,
        "first heartbeat within 1 s of start (" + std::to_string((t_hb - t_spawn) / 1000) + " ms)");
  check(s.peer.inbox().last_heartbeat.state == proto::FirmwareState::idle, "state idle at start");
  s.run(1200000);  // head healthy (servo recovery hold), nav flowing

  if (scenario == "mission") scenarioMission(s);
  else if (scenario == "dropout") scenarioDropout(s);
  else if (scenario == "flood") scenarioFlood(s, iface);
  else if (scenario == "ifdown") scenarioIfDown(s, iface);
  else check(false, "known scenario '" + scenario + "'");

  check(alive(fw_pid), "uvp-fw still running");
  check(s.peer.inbox().last_heartbeat.heap_allocs_after_init == 0, "heartbeat: zero heap after init");
  // (Not after a flood: cangen's random frames on the firmware's ids fail the peer's checks too.)
  if (scenario != "flood") {
    check(s.peer.inbox().rejected == 0, "every uvp-fw frame passed its E2E check at the peer");
  }
  const int rc = stopProcess(fw_pid, 3000);
  check(rc == 0, "uvp-fw stopped cleanly on SIGTERM (exit " + std::to_string(rc) + ")");
  std::printf("%s: %d failure(s)\n", scenario.c_str(), g_failures);
  return g_failures == 0 ? 0 : 1;
}
