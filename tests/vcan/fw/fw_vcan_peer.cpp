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
//   sonar_dropout   beams stop (the head keeps reporting its sweep): sonar fault bit, fault
//            state and zero surge in time; beams back: exploring again by itself
//   servo_stall     the head reports the same bearing while a sweep is commanded: stall
//            (servo fault + fallback bits), forward sector, safe stop; head moves: recovery, the
//            fallback left after the servo driver's hold; then the status goes silent while the
//            beams go on: servo timeout bit, safe stop, recovery
//   forged_command  commands from a wrong commander, with a repeated E2E counter and with a bad
//            CRC: each answered with its refusal, counted, state unchanged; then genuine pause /
//            resume accepted (and an exact duplicate of the pause refused)
//   stale_nav       navigation stamped far in the past or in the future: frozen stamps time out
//            (safe stop, recovery); advancing stamps are taken as a nav clock restart (EXE-19)
//   beam_burst      4 x kBeamRingCapacity beams within one tick: capacity bit, setpoints flow,
//            still exploring
// Exit 0 when every check passed; each check prints a PASS/FAIL line. Host test code.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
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
  // Fault injection BenchPeer does not have, done here around its world step.
  //   head: no_beams - the head sweeps and reports its status but sends no beam;
  //         no_status - the head sweeps and pings but its status is silent.
  //   nav:  frozen - every sample carries the time of validity nav_time_us;
  //         offset - every sample is stamped now + nav_time_us (a lagging / leading clock).
  enum class HeadMode { normal, no_beams, no_status };
  enum class NavMode { normal, frozen, offset };
  HeadMode head_mode = HeadMode::normal;
  NavMode nav_mode = NavMode::normal;
  TimeUs nav_time_us = 0;
  float head_dir = 1.0f;
  TimeUs last_beam_sent = 0;     // step time of the last step that sent beams
  TimeUs last_status_sent = 0;   // ... servo status
  TimeUs last_odd_nav_sent = 0;  // ... a frozen / offset navigation sample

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
    const bool nav_silent = peer.nav_silent;
    if (nav_mode != NavMode::normal) peer.nav_silent = true;
    peer.head_silent = head_mode != HeadMode::normal;
    peer.stepWorld(now, period, beams, 8.0f);
    peer.nav_silent = nav_silent;
    if (!peer.nav_silent && nav_mode == NavMode::normal) last_nav_sent = now;
    if (!peer.nav_silent && nav_mode != NavMode::normal) {
      NavState n = peer.vehicle;
      n.time_us = nav_mode == NavMode::frozen ? nav_time_us : now + nav_time_us;
      (void)peer.sendNav(n);
      last_odd_nav_sent = now;
    }
    if (head_mode == HeadMode::normal) {
      if (beams > 0) last_beam_sent = now;
      last_status_sent = now;
    } else {
      manualHead(now, beams);
    }
    peer.poll(4096);
  }
  // The head of BenchPeer::stepWorld with either its beams or its status left out.
  void manualHead(TimeUs now, int beams) {
    const PeerInbox& in = peer.inbox();
    const bool have_cmd = in.servo_commands > 0;
    const float left = have_cmd ? in.last_servo.left_limit_rad : degToRad(-60.0f);
    const float right = have_cmd ? in.last_servo.right_limit_rad : degToRad(60.0f);
    const float step_rad =
        have_cmd && in.last_servo.step_rad > 0.0f ? in.last_servo.step_rad : degToRad(1.8f);
    const int n = beams < 0 ? 0 : (beams > 64 ? 64 : beams);
    float b = peer.head_bearing_rad;
    for (int i = 0; i < n; ++i) {
      if (!peer.head_stuck) {
        b += head_dir * step_rad;
        if (b > right) {
          b = right;
          head_dir = -1.0f;
        }
        if (b < left) {
          b = left;
          head_dir = 1.0f;
        }
      }
      if (head_mode == HeadMode::no_status) {
        const TimeUs ping = now - period + (period * (i + 1)) / (n + 1);
        const float r = peer.castRange(Vec2f(peer.vehicle.north_m, peer.vehicle.east_m),
                                       headingVector(peer.vehicle.yaw_rad + b));
        (void)peer.sendBeam(ping, b, r > 0.0f, r > 0.0f ? r : 0.0f);
      }
    }
    peer.head_bearing_rad = b;
    if (head_mode == HeadMode::no_status && n > 0) last_beam_sent = now;
    if (head_mode == HeadMode::no_beams) {
      (void)peer.sendServoStatus(b, peer.head_fault_bits);
      last_status_sent = now;
    }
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

// Sends `n` frames on `iface` with as few sendmmsg() calls as the kernel needs, from a raw socket
// of its own (the HAL sends one frame per call). Returns the number of frames sent, -1 on error.
int sendBurst(const std::string& iface, const hal::CanFrame* frames, std::size_t n) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return -1;
  const int on = 1;
  (void)::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on);
  const int sndbuf = 4 << 20;
  (void)::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof sndbuf);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(iface.c_str()));
  if (addr.can_ifindex == 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  static canfd_frame kf[4 * config::kBeamRingCapacity];
  static iovec iov[4 * config::kBeamRingCapacity];
  static mmsghdr msgs[4 * config::kBeamRingCapacity];
  if (n > 4 * config::kBeamRingCapacity) n = 4 * config::kBeamRingCapacity;
  for (std::size_t i = 0; i < n; ++i) {
    const hal::CanFrame& f = frames[i];
    kf[i] = canfd_frame{};
    kf[i].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
    kf[i].len = f.len;
    kf[i].flags = static_cast<std::uint8_t>(f.brs ? CANFD_BRS : 0);
    std::memcpy(kf[i].data, f.data.data(), f.len);
    iov[i].iov_base = &kf[i];
    iov[i].iov_len = f.fd ? CANFD_MTU : CAN_MTU;
    msgs[i] = mmsghdr{};
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
  }
  std::size_t done = 0;
  for (int guard = 0; guard < 64 && done < n; ++guard) {
    const int r = ::sendmmsg(fd, msgs + done, static_cast<unsigned>(n - done), 0);
    if (r <= 0) break;
    done += static_cast<std::size_t>(r);
  }
  ::close(fd);
  return static_cast<int>(done);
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

// --- Helpers of the scenarios below -------------------------------------------------------------

std::string ms(TimeUs us) { return std::to_string(us / 1000) + " ms"; }
std::string deg(float rad) {
  char b[16];
  std::snprintf(b, sizeof b, "%.1f", static_cast<double>(radToDeg(rad)));
  return b;
}

bool hasBits(const Session& s, std::uint32_t bits) {
  return (s.peer.inbox().last_heartbeat.fault_bits & bits) != 0;
}
proto::FirmwareState hbState(const Session& s) { return s.peer.inbox().last_heartbeat.state; }

// Starts the mission and waits until the core drives forward (it scans in place first), so that
// "zero surge" afterwards means something.
bool driveForward(Session& s) {
  if (!startMission(s)) return false;
  const TimeUs t_start = s.clock.nowUs();
  s.run(1000000);
  const TimeUs t_moving =
      s.waitFor([&] { return s.peer.inbox().last_setpoints.surge_mps > 0.0f; }, 25000000);
  check(t_moving != 0, "core drives forward (" + ms(t_moving - t_start) + " after start)");
  check(exploringHealthy(s), "exploring, no safety fault, before the fault injection");
  return t_moving != 0;
}

// Runs `duration_us` and returns true when every setpoint the peer saw at the end of each step
// had zero surge and every heartbeat showed `state`.
bool stayStopped(Session& s, TimeUs duration_us, proto::FirmwareState state) {
  bool ok = true;
  const TimeUs end = s.clock.nowUs() + duration_us;
  for (int guard = 0; guard < 1000 && s.clock.nowUs() < end; ++guard) {
    s.step();
    ok = ok && s.peer.inbox().last_setpoints.surge_mps == 0.0f && hbState(s) == state;
  }
  return ok;
}

// Sends a command with `send` and waits for the reply to it. False if none came within 2 s.
template <typename Send>
bool commandAndReply(Session& s, Send send) {
  const std::uint32_t r0 = s.peer.inbox().replies;
  send();
  return s.waitFor([&] { return s.peer.inbox().replies > r0; }, 2000000) != 0;
}

// Waits until a heartbeat newer than the present one arrived (periodic: <= heartbeat period).
bool nextHeartbeat(Session& s) {
  const std::uint32_t h0 = s.peer.inbox().heartbeats;
  return s.waitFor([&] { return s.peer.inbox().heartbeats > h0; }, 2000000) != 0;
}

void scenarioSonarDropout(Session& s) {
  if (!driveForward(s)) return;
  const TimeUs timeout_us = FwConfig{}.sonar_timeout_ms * 1000;
  const TimeUs t_last_beam = s.last_beam_sent;
  s.head_mode = Session::HeadMode::no_beams;  // the head sweeps and reports, without pinging
  const TimeUs t_fault =
      s.waitFor([&] { return hasBits(s, kFaultSonarTimeout); }, timeout_us + 3000000);
  const TimeUs after = t_fault - t_last_beam;
  check(t_fault != 0 && after >= timeout_us - 50000 && after <= timeout_us + 3 * s.period + 50000,
        "sonar fault bit within sonar_timeout + 2 ticks, not before (" + ms(after) +
            " after the last beam, timeout " + ms(timeout_us) + ")");
  check(hbState(s) == proto::FirmwareState::fault, "state fault");
  check((s.peer.inbox().last_heartbeat.fault_bits & kSafetyFaults) == kFaultSonarTimeout,
        "the sonar bit is the only safety bit (the head kept sweeping)");
  const auto& sp = s.peer.inbox().last_setpoints;
  check(sp.surge_mps == 0.0f && sp.depth_m > 4.99f && sp.depth_m < 5.01f,
        "zero surge at mission depth");
  check(stayStopped(s, 1000000, proto::FirmwareState::fault),
        "stays stopped in fault while the sonar is silent (1 s)");
  s.head_mode = Session::HeadMode::normal;
  const TimeUs t_resume = s.clock.nowUs();
  const TimeUs t_back =
      s.waitFor([&] { return exploringHealthy(s) && !hasBits(s, kFaultSonarTimeout); }, 3000000);
  check(t_back != 0, "beams back: exploring again by itself, sonar bit cleared (" +
                         ms(t_back - t_resume) + " after the first beam)");
}

void scenarioServoStall(Session& s) {
  if (!driveForward(s)) return;
  const TimeUs stall_us = FwConfig{}.servo_stall_timeout_ms * 1000;
  const TimeUs hold_us = servo::ServoConfig{}.recovery_hold_us;
  const float half = degToRad(0.5f * FwConfig{}.sonar_sector_deg);
  // The head stops where it is and keeps reporting that bearing; its beams carry it too (so
  // they stay consistent with the status: only the stall is under test).
  const TimeUs t_last_move = s.last_status_sent;
  const proto::ServoCommandMsg sv0 = s.peer.inbox().last_servo;
  s.peer.head_stuck = true;
  // Servo commands seen up to two steps before the one that saw the fault. The firmware sends
  // the fallback command and then the heartbeat with the fault in the same tick, and the peer
  // can read them in consecutive steps (it polls between the two sends under load: CI saw
  // it once), so "at once" is: in the step of the fault or the one before it.
  std::uint32_t sv_one_before = 0, sv_two_before = 0;
  const TimeUs t_fault = s.waitFor(
      [&] {
        if (hasBits(s, kFaultServo)) return true;
        sv_two_before = sv_one_before;
        sv_one_before = s.peer.inbox().servo_commands;
        return false;
      },
      stall_us + 3000000);
  const bool commanded_at_once = s.peer.inbox().servo_commands > sv_two_before;
  // The last status that moved by more than the stall epsilon may be one step before the last
  // moving step (the head turns at a sector limit): 150 ms of slack below.
  const TimeUs after = t_fault - t_last_move;
  check(t_fault != 0 && after >= stall_us - 150000 && after <= stall_us + 3 * s.period + 50000,
        "servo fault bit (stall) within servo_stall_timeout + 2 ticks, not before (" + ms(after) +
            " after the head stopped, timeout " + ms(stall_us) + ")");
  const std::uint32_t bits = s.peer.inbox().last_heartbeat.fault_bits;
  check((bits & kFaultServoFallback) != 0, "servo fallback bit with the stall");
  check((bits & kSafetyFaults) == kFaultServo,
        "servo fault is the only safety bit (not a servo timeout: the status kept coming)");
  check(hbState(s) == proto::FirmwareState::fault, "state fault");
  check(s.peer.inbox().last_setpoints.surge_mps == 0.0f, "zero surge");
  // Fallback: the forward sector, commanded at once (in the tick of the fault, with its
  // heartbeat), whatever the planner's sector was.
  const auto& sv = s.peer.inbox().last_servo;
  check(commanded_at_once && std::fabs(sv.left_limit_rad + half) < 1e-3f &&
            std::fabs(sv.right_limit_rad - half) < 1e-3f,
        "forward sector commanded at once in the fallback (" + deg(sv.left_limit_rad) + ".." +
            deg(sv.right_limit_rad) + " deg; before the stall " + deg(sv0.left_limit_rad) +
            ".." + deg(sv0.right_limit_rad) + " deg)");
  s.run(1100000);
  check(
      hbState(s) == proto::FirmwareState::fault && s.peer.inbox().last_setpoints.surge_mps == 0.0f,
      "still stopped while the head is stuck");
  // The head moves again: the stall clears at once, the fallback after the driver's hold.
  s.peer.head_stuck = false;
  const TimeUs t_free = s.clock.nowUs();
  const TimeUs t_ok =
      s.waitFor([&] { return exploringHealthy(s) && !hasBits(s, kFaultServo); }, 3000000);
  check(t_ok != 0, "head moving: exploring again by itself, servo bit cleared (" +
                       ms(t_ok - t_free) + " after the head moved)");
  check(hasBits(s, kFaultServoFallback), "fallback still in force right after the recovery");
  const TimeUs t_fb = s.waitFor([&] { return !hasBits(s, kFaultServoFallback); }, 4000000);
  const TimeUs fb_after = t_fb - t_ok;
  // Cleared after recovery_hold_us of healthy status; seen at the next periodic heartbeat.
  check(t_fb != 0 && fb_after >= hold_us - 150000 &&
            fb_after <= hold_us + FwConfig{}.heartbeat_period_ms * 1000 + 3 * s.period + 50000,
        "fallback bit cleared after the recovery hold (" + ms(fb_after) +
            " after the recovery, hold " + ms(hold_us) + ")");
  check(exploringHealthy(s), "exploring after the fallback is left");

  // Status silence: the head sweeps and pings, its status frames stop.
  const TimeUs silent_us = FwConfig{}.servo_status_timeout_ms * 1000;
  const TimeUs t_last_status = s.last_status_sent;
  s.head_mode = Session::HeadMode::no_status;
  const TimeUs t_silent =
      s.waitFor([&] { return hasBits(s, kFaultServoTimeout); }, silent_us + 3000000);
  const TimeUs s_after = t_silent - t_last_status;
  check(
      t_silent != 0 && s_after >= silent_us - 50000 && s_after <= silent_us + 3 * s.period + 50000,
      "servo timeout bit within servo_status_timeout + 2 ticks, not before (" + ms(s_after) +
          " after the last status, timeout " + ms(silent_us) + ")");
  const std::uint32_t sbits = s.peer.inbox().last_heartbeat.fault_bits;
  check((sbits & kSafetyFaults) == kFaultServoTimeout && (sbits & kFaultServoFallback) != 0,
        "servo timeout + fallback, no stall (a silent head is not called stalled), no sonar bit");
  check(
      hbState(s) == proto::FirmwareState::fault && s.peer.inbox().last_setpoints.surge_mps == 0.0f,
      "state fault, zero surge");
  check(stayStopped(s, 800000, proto::FirmwareState::fault),
        "stays stopped while the status is silent");
  s.head_mode = Session::HeadMode::normal;
  const TimeUs t_st = s.clock.nowUs();
  const TimeUs t_back =
      s.waitFor([&] { return exploringHealthy(s) && !hasBits(s, kFaultServoTimeout); }, 3000000);
  check(t_back != 0,
        "status back: exploring again by itself, timeout bit cleared (" + ms(t_back - t_st) + ")");
  check(s.waitFor([&] { return !hasBits(s, kFaultServoFallback); }, 4000000) != 0,
        "fallback left again");
}

void scenarioForgedCommand(Session& s) {
  if (!startMission(s)) return;
  s.run(1000000);
  check(exploringHealthy(s), "exploring before the forged commands");
  if (!nextHeartbeat(s)) check(false, "heartbeat before the forged commands");
  const proto::HeartbeatMsg hb0 = s.peer.inbox().last_heartbeat;
  const auto& rep = s.peer.inbox().last_reply;
  hal::CanFrame f;
  // Each forgery is a pause: allowed while exploring, so only the authentication refuses it
  // (and an accepted forgery would show as paused without ending the test).

  // 1. Wrong commander id, everything else genuine.
  s.peer.setCommander(9);
  bool got = commandAndReply(s, [&] { (void)s.peer.sendControl(proto::MissionCommand::pause); });
  const std::uint8_t seq1 = s.peer.lastRequestSeq();
  s.peer.setCommander(1);
  check(got && rep.result == proto::ReplyResult::refused &&
            rep.reason == proto::RefusalReason::unknown_commander && rep.commander_id == 9 &&
            rep.request_seq == seq1 && rep.command == proto::MissionCommand::pause &&
            rep.state == proto::FirmwareState::exploring,
        "wrong commander: refused unknown_commander, sender and sequence echoed, still exploring");

  // 2. Right commander, but the E2E counter of the last frame uvp-fw saw on this id (the one
  //    above): a replay / stuck sender.
  proto::MissionControlMsg m;
  m.commander_id = 1;
  m.command = proto::MissionCommand::pause;
  m.request_seq = 201;
  const std::uint8_t last = static_cast<std::uint8_t>((s.peer.tx_control.nextCounter() + 15) & 15);
  (void)proto::encode(m, last, f);
  got = commandAndReply(s, [&] { (void)s.peer.sendRaw(f); });
  check(got && rep.result == proto::ReplyResult::refused &&
            rep.reason == proto::RefusalReason::stale_counter && rep.commander_id == 1 &&
            rep.request_seq == 201 && rep.command == proto::MissionCommand::pause &&
            rep.state == proto::FirmwareState::exploring,
        "repeated E2E counter: refused stale_counter, sequence echoed, still exploring");

  // 3. Right commander, fresh counter, CRC byte corrupted: answered bad_crc (sdd.md, "Commands
  //    with a bad CRC are answered").
  m.request_seq = 202;
  (void)s.peer.tx_control.encode(m, f);
  f.data[0] ^= 0x5A;
  got = commandAndReply(s, [&] { (void)s.peer.sendRaw(f); });
  check(got && rep.result == proto::ReplyResult::refused &&
            rep.reason == proto::RefusalReason::bad_crc && rep.commander_id == 1 &&
            rep.request_seq == 202 && rep.state == proto::FirmwareState::exploring,
        "bad CRC: refused bad_crc, sequence echoed, still exploring");

  // Counted: the heartbeat's refusal counter; commands are answered, not dropped as bus junk.
  check(nextHeartbeat(s), "heartbeat after the forgeries");
  const proto::HeartbeatMsg& hb1 = s.peer.inbox().last_heartbeat;
  check(hb1.cmd_refused == hb0.cmd_refused + 3, "heartbeat cmd_refused +3 (" +
                                                    std::to_string(hb0.cmd_refused) + " -> " +
                                                    std::to_string(hb1.cmd_refused) + ")");
  check(hb1.rx_rejected == hb0.rx_rejected, "rx_rejected unchanged (answered, not dropped)");
  s.run(1000000);
  check(exploringHealthy(s), "state unchanged: exploring 1 s after the forgeries");

  // 4. Genuine pause with a fresh counter: accepted, paused, zero surge.
  got = commandAndReply(s, [&] { (void)s.peer.sendControl(proto::MissionCommand::pause); });
  const std::uint8_t seq4 = s.peer.lastRequestSeq();
  check(got && rep.result == proto::ReplyResult::accepted && rep.request_seq == seq4 &&
            rep.state == proto::FirmwareState::paused,
        "genuine pause accepted");
  // An exact duplicate of that frame (same counter, same content): refused, state unchanged.
  proto::MissionControlMsg dup;
  dup.commander_id = 1;
  dup.command = proto::MissionCommand::pause;
  dup.request_seq = seq4;
  (void)proto::encode(dup, static_cast<std::uint8_t>((s.peer.tx_control.nextCounter() + 15) & 15),
                      f);
  got = commandAndReply(s, [&] { (void)s.peer.sendRaw(f); });
  check(got && rep.result == proto::ReplyResult::refused &&
            rep.reason == proto::RefusalReason::stale_counter &&
            rep.state == proto::FirmwareState::paused,
        "exact duplicate of the accepted pause: refused stale_counter, still paused");
  s.waitFor([&] { return hbState(s) == proto::FirmwareState::paused; }, 1000000);
  check(stayStopped(s, 500000, proto::FirmwareState::paused), "paused: zero surge");
  // 5. Genuine resume: exploring again.
  got = commandAndReply(s, [&] { (void)s.peer.sendControl(proto::MissionCommand::resume); });
  check(got && rep.result == proto::ReplyResult::accepted &&
            rep.state == proto::FirmwareState::exploring,
        "genuine resume accepted");
  s.waitFor([&] { return exploringHealthy(s); }, 1500000);
  check(exploringHealthy(s), "heartbeat: exploring again");
  check(nextHeartbeat(s) && s.peer.inbox().last_heartbeat.cmd_refused == hb0.cmd_refused + 4,
        "heartbeat cmd_refused +4 in all (the genuine commands not counted)");
}

// Navigation stamped `offset_us` off the sonar's time but advancing, for up to `max_us` or
// until the vehicle is stopped by the sonar watchdog (bit 1 and zero surge).
struct OffsetNavRun {
  bool nav_fault = false;  // the nav timeout bit was seen
  bool rejected = false;   // the beams-rejected bit was seen
  TimeUs t_start = 0;
  TimeUs t_stop = 0;       // step at which the vehicle was stopped; 0 if it never was
};
OffsetNavRun runOffsetNav(Session& s, TimeUs offset_us, TimeUs max_us) {
  OffsetNavRun r;
  s.nav_mode = Session::NavMode::offset;
  s.nav_time_us = offset_us;
  r.t_start = s.clock.nowUs();
  const TimeUs end = r.t_start + max_us;
  for (int guard = 0; guard < 200 && s.clock.nowUs() < end && r.t_stop == 0; ++guard) {
    s.step();
    r.nav_fault = r.nav_fault || hasBits(s, kFaultNavTimeout);
    r.rejected = r.rejected || hasBits(s, kFaultBeamsRejected);
    if (hasBits(s, kFaultSonarTimeout) && s.peer.inbox().last_setpoints.surge_mps == 0.0f) {
      r.t_stop = s.last_step_us;
    }
  }
  return r;
}

void scenarioStaleNav(Session& s) {
  if (!driveForward(s)) return;
  const TimeUs timeout_us = FwConfig{}.nav_timeout_ms * 1000;
  const TimeUs kStale = 5000000;  // far beyond nav_timeout

  // 1. Frozen stamp 5 s in the past. Designed: the first such sample is older than the newest
  //    by more than the timeout, so it restarts the history (EXE-19) and refreshes the timeout;
  //    every later one is not newer than it and is refused (EXE-04): navigation times out
  //    nav_timeout after the first stale sample.
  s.nav_mode = Session::NavMode::frozen;
  s.nav_time_us = s.clock.nowUs() - kStale;
  const std::uint32_t rej0 = s.peer.inbox().last_heartbeat.rx_rejected;
  const TimeUs t_last_fresh = s.last_nav_sent;
  s.step();
  const TimeUs t_first_stale = s.last_odd_nav_sent;  // step time of the first stale sample
  const TimeUs t_fault = s.waitFor(
      [&] {
        return hasBits(s, kFaultNavTimeout) && s.peer.inbox().last_setpoints.surge_mps == 0.0f;
      },
      3000000);
  const TimeUs after = t_fault - t_first_stale;
  check(t_fault != 0 && after >= timeout_us - 50000 && after <= timeout_us + 3 * s.period + 50000,
        "frozen stale nav (5 s old): nav fault bit and zero surge nav_timeout after the first "
        "stale sample (" +
            ms(after) + "; " + ms(t_fault - t_last_fresh) + " after the last fresh one, timeout " +
            ms(timeout_us) + ")");
  check(hbState(s) == proto::FirmwareState::fault, "state fault");
  check(stayStopped(s, 1000000, proto::FirmwareState::fault),
        "stays stopped while only frozen stale navigation arrives (1 s)");
  check(s.peer.inbox().last_heartbeat.rx_rejected == rej0,
        "stale samples are not counted as rx_rejected (refused by the history, uncounted on the "
        "wire)");
  s.nav_mode = Session::NavMode::normal;
  TimeUs t_fresh = s.clock.nowUs();
  TimeUs t_back = s.waitFor([&] { return exploringHealthy(s); }, 3000000);
  check(t_back != 0, "fresh nav: exploring again, nav bit cleared (" + ms(t_back - t_fresh) + ")");

  // 2. Lagging stamps: each sample 5 s old but advancing. The first restarts the history
  //    (EXE-19), the rest are accepted in order, so navigation itself never times out; but the
  //    beams (pinged now) find no pose in it and are dropped (bit 11), the map stops growing,
  //    and the sonar watchdog, fed by usable beams only (EXE-35), stops the vehicle.
  const TimeUs sonar_timeout_us = FwConfig{}.sonar_timeout_ms * 1000;
  s.waitFor([&] { return !hasBits(s, kFaultBeamsRejected); }, 2000000);
  const OffsetNavRun lag = runOffsetNav(s, -kStale, sonar_timeout_us + 2000000);
  check(lag.rejected, "lagging nav (5 s old, advancing): beams without a pose dropped, bit 11 set");
  check(lag.t_stop != 0 && lag.t_stop - lag.t_start >= sonar_timeout_us - 150000 &&
            lag.t_stop - lag.t_start <= sonar_timeout_us + 3 * s.period + 100000,
        "lagging nav: sonar watchdog (usable beams) stops the vehicle " +
            ms(lag.t_stop - lag.t_start) + " after the lag began (timeout " + ms(sonar_timeout_us) + ")");
  check(!lag.nav_fault, "lagging nav: no nav timeout (the navigation itself is alive)");
  check(hbState(s) == proto::FirmwareState::fault, "lagging nav: state fault");
  s.nav_mode = Session::NavMode::normal;
  TimeUs t_fresh2 = s.clock.nowUs();
  t_back =
      s.waitFor([&] { return exploringHealthy(s) && !hasBits(s, kFaultBeamsRejected); }, 4000000);
  check(t_back != 0,
        "fresh nav after lagging: beams used again, exploring by itself (" + ms(t_back - t_fresh2) + ")");

  // 3. Leading stamps: each sample 5 s in the future, advancing: accepted (newer than the
  //    newest); once the history holds only future samples the beams fall before it (bit 11)
  //    and the sonar watchdog stops the vehicle; fresh samples afterwards are older than the
  //    newest by more than the timeout: the history restarts and the mission goes on.
  // The history (16 samples) drains first.
  const OffsetNavRun lead = runOffsetNav(s, kStale, sonar_timeout_us + 4000000);
  check(lead.rejected, "future nav (5 s ahead): beams without a pose dropped, bit 11 set");
  check(lead.t_stop != 0 && lead.t_stop - lead.t_start >= sonar_timeout_us - 150000,
        "future nav: sonar watchdog stops the vehicle (" + ms(lead.t_stop - lead.t_start) +
            " after the lead began)");
  check(!lead.nav_fault, "future nav: no nav timeout");
  s.nav_mode = Session::NavMode::normal;
  t_fresh = s.clock.nowUs();
  const TimeUs t_nofault =
      s.waitFor([&] { return exploringHealthy(s) && !hasBits(s, kFaultBeamsRejected); }, 4000000);
  check(t_nofault != 0, "fresh nav after future nav (5 s older than the newest: history "
                        "restarted): beams used again, exploring (" + ms(t_nofault - t_fresh) + ")");
  bool fault_after = false;
  const TimeUs end = s.clock.nowUs() + 1000000;
  for (int guard = 0; guard < 100 && s.clock.nowUs() < end; ++guard) {
    s.step();
    fault_after = fault_after || !exploringHealthy(s);
  }
  check(!fault_after, "healthy for 1 s on fresh navigation");
}

// Frames the peer has handed to the bus so far (every transmit channel's encoded frames).
std::uint32_t peerFramesSent(const Session& s) {
  return s.peer.tx_configure.encoded() + s.peer.tx_control.encoded() + s.peer.tx_nav.encoded() +
         s.peer.tx_beam.encoded() + s.peer.tx_servo.encoded();
}

// `n` beams pinged within the last tick at the head's present bearing (so that the pose and
// bearing checks pass), encoded on the peer's beam channel into `frames`.
void makeBeams(Session& s, hal::CanFrame* frames, std::size_t n) {
  const TimeUs now = s.clock.nowUs();
  for (std::size_t i = 0; i < n; ++i) {
    proto::SonarBeamMsg m;
    const float b = s.peer.head_bearing_rad;
    const float r = s.peer.castRange(Vec2f(s.peer.vehicle.north_m, s.peer.vehicle.east_m),
                                     headingVector(s.peer.vehicle.yaw_rad + b));
    m.head_bearing_rad = wrapPi(b);
    m.detected = r > 0.0f;
    m.range_m = r > 0.0f ? r : 0.0f;
    m.intensity = m.detected ? 200 : 0;
    m.ping_time_us = static_cast<std::uint64_t>(now - 50000 + static_cast<TimeUs>(i) * 40);
    (void)s.peer.tx_beam.encode(m, frames[i]);
  }
}

// Control and health across a burst: setpoints at 10 Hz since t0 (sp0 setpoints then), still
// exploring without a safety fault.
void checkUndisturbed(Session& s, TimeUs t0, std::uint32_t sp0, const std::string& what) {
  const std::uint32_t sp = s.peer.inbox().setpoints - sp0;
  const double secs = static_cast<double>(s.clock.nowUs() - t0) * 1e-6;
  check(sp >= static_cast<std::uint32_t>(9.0 * secs - 2.0),
        what + ": setpoints kept flowing at 10 Hz (" + std::to_string(sp) + " in " +
            std::to_string(secs).substr(0, 4) + " s)");
  check(exploringHealthy(s), what + ": exploring, no safety fault");
}

void scenarioBeamBurst(Session& s, const std::string& iface) {
  constexpr std::size_t kRing = config::kBeamRingCapacity;
  constexpr std::size_t kBurst = 4 * kRing;
  static hal::CanFrame frames[kBurst];
  if (!startMission(s)) return;
  s.run(1500000);
  check(exploringHealthy(s), "exploring before the bursts");
  s.waitFor([&] { return !hasBits(s, kFaultCapacity); }, 2000000);
  check(!hasBits(s, kFaultCapacity), "no capacity bit before the bursts");

  // 1. 4 x kBeamRingCapacity beams in one tick: one sendmmsg() right after a peer step (UML
  //    syscalls take ~0.3 ms each, one send() per frame would spread them over several ticks).
  //    The firmware socket's kernel receive buffer holds only part of them: the rest is dropped
  //    by the kernel (SO_RXQ_OVFL, the HAL's rx_overflow counter), and the heartbeat's capacity
  //    bit says that data was lost.
  if (!nextHeartbeat(s)) check(false, "heartbeat before the burst");
  proto::HeartbeatMsg hb0 = s.peer.inbox().last_heartbeat;
  std::uint32_t tx0 = peerFramesSent(s);
  std::uint32_t sp0 = s.peer.inbox().setpoints;
  TimeUs t0 = s.clock.nowUs();
  s.step();
  makeBeams(s, frames, kBurst);
  TimeUs t_b0 = s.clock.nowUs();
  const int sent = sendBurst(iface, frames, kBurst);
  const TimeUs burst_us = s.clock.nowUs() - t_b0;
  check(sent == static_cast<int>(kBurst) && burst_us < s.period,
        "one-tick burst: " + std::to_string(sent) + " beams sent in " + ms(burst_us));
  bool cap = false;
  TimeUs end = s.clock.nowUs() + 2000000;
  for (int guard = 0; guard < 100 && s.clock.nowUs() < end; ++guard) {
    s.step();
    cap = cap || hasBits(s, kFaultCapacity);
  }
  (void)nextHeartbeat(s);
  proto::HeartbeatMsg hb1 = s.peer.inbox().last_heartbeat;
  std::uint32_t offered = peerFramesSent(s) - tx0;
  std::uint32_t read = hb1.rx_frames - hb0.rx_frames;
  std::printf(
      "INFO one-tick burst: peer sent %u frames (%zu beams in the burst), uvp-fw read "
      "%u: ~%d lost in the kernel receive buffer; capacity bit %s; rx_rejected +%u\n",
      offered, kBurst, read, static_cast<int>(offered) - static_cast<int>(read),
      cap ? "seen" : "not seen", hb1.rx_rejected - hb0.rx_rejected);
  if (read < offered) {
    check(cap, "one-tick burst: frames lost in the kernel (" + std::to_string(offered - read) +
                   ") are reported by the capacity bit");
  }
  check(read >= offered - kBurst + kRing / 2,
        "one-tick burst: uvp-fw read the other traffic and at least half a ring of the burst (" +
            std::to_string(read) + " frames)");
  checkUndisturbed(s, t0, sp0, "one-tick burst");

  // 2. The same number of beams at 160 per tick for 6.4 ticks: each tick's share fits the socket
  //    buffer, the ring (kBeamRingCapacity, 32 integrated per tick) overflows: the oldest beams
  //    are overwritten and counted, the heartbeat carries the capacity bit for one period.
  s.waitFor([&] { return !hasBits(s, kFaultCapacity); }, 2000000);
  if (!nextHeartbeat(s)) check(false, "heartbeat before the sustained burst");
  hb0 = s.peer.inbox().last_heartbeat;
  tx0 = peerFramesSent(s);
  sp0 = s.peer.inbox().setpoints;
  t0 = s.clock.nowUs();
  constexpr std::size_t kPerTick = 160;
  std::size_t done = 0;
  TimeUs t_cap = 0;
  for (int guard = 0; guard < 20 && done < kBurst; ++guard) {
    s.step();
    if (t_cap == 0 && hasBits(s, kFaultCapacity)) t_cap = s.last_step_us;
    const std::size_t n = kBurst - done < kPerTick ? kBurst - done : kPerTick;
    makeBeams(s, frames, n);
    done += static_cast<std::size_t>(std::max(0, sendBurst(iface, frames, n)));
  }
  const TimeUs t_sent = s.clock.nowUs();
  if (t_cap == 0) t_cap = s.waitFor([&] { return hasBits(s, kFaultCapacity); }, 2000000);
  check(done == kBurst,
        "sustained burst: " + std::to_string(done) + " beams sent in " + ms(t_sent - t0));
  check(t_cap != 0,
        "sustained burst: capacity bit (beams overwritten in the ring) in a heartbeat "
        "(" +
            ms(t_cap - t0) + " after the first beams)");
  s.run(1500000);
  (void)nextHeartbeat(s);
  hb1 = s.peer.inbox().last_heartbeat;
  offered = peerFramesSent(s) - tx0;
  read = hb1.rx_frames - hb0.rx_frames;
  std::printf(
      "INFO sustained burst: peer sent %u frames, uvp-fw read %u (%d lost in the kernel), "
      "rx_rejected +%u\n",
      offered, read, static_cast<int>(offered) - static_cast<int>(read),
      hb1.rx_rejected - hb0.rx_rejected);
  check(read > kRing + 32 * 8,
        "sustained burst: uvp-fw read more beams than the ring and 8 "
        "ticks of integration take (" +
            std::to_string(read) + " frames)");
  checkUndisturbed(s, t0, sp0, "sustained burst");
  check(!hasBits(s, kFaultCapacity), "capacity bit cleared again (informational, one period)");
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
    std::fprintf(stderr,
                 "usage: fw_vcan_peer --fw PATH --scenario mission|dropout|flood|ifdown|"
                 "sonar_dropout|servo_stall|forged_command|stale_nav|beam_burst\n");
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
  // Polled every 10 ms (not at the 100 ms peer step) so that the figure is the arrival time.
  TimeUs t_hb = 0;
  for (int i = 0; i < 300 && t_hb == 0; ++i) {
    (void)s.clock.sleepUntil(s.clock.nowUs() + 10000);
    s.bus.service(s.clock.nowUs());
    s.peer.poll(4096);
    if (s.peer.inbox().heartbeats > 0) t_hb = s.clock.nowUs();
  }
  s.next = s.clock.nowUs();
  // Two figures: the firmware's own uptime in its first heartbeat shows that it goes out on the
  // first control tick, before any command (uptime counts from the end of FlightApp::init; the
  // start-up in between is memory locking and the first tick). The wall time from the spawn
  // adds the process start in the guest (exec, dynamic linking, page faults: 0.3-0.9 s on an
  // idle host, up to 1.6 s seen with the other core busy) and only has to rule out a hang.
  const std::uint32_t first_uptime_ms = s.peer.inbox().last_heartbeat.uptime_ms;
  check(t_hb != 0 && first_uptime_ms <= 500,
        "first heartbeat on the first tick (uptime " + std::to_string(first_uptime_ms) + " ms)");
  check(t_hb != 0 && t_hb - t_spawn <= 3000000,
        "first heartbeat within 3 s of the spawn (" + std::to_string((t_hb - t_spawn) / 1000) +
            " ms)");
  check(s.peer.inbox().last_heartbeat.state == proto::FirmwareState::idle, "state idle at start");
  s.run(1200000);  // head healthy (servo recovery hold), nav flowing

  if (scenario == "mission") scenarioMission(s);
  else if (scenario == "dropout") scenarioDropout(s);
  else if (scenario == "flood") scenarioFlood(s, iface);
  else if (scenario == "ifdown") scenarioIfDown(s, iface);
  else if (scenario == "sonar_dropout") scenarioSonarDropout(s);
  else if (scenario == "servo_stall") scenarioServoStall(s);
  else if (scenario == "forged_command") scenarioForgedCommand(s);
  else if (scenario == "stale_nav") scenarioStaleNav(s);
  else if (scenario == "beam_burst") scenarioBeamBurst(s, iface);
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
