// The bus side of the command fuzz targets (fuzz_commands, fuzz_executive): an in-process bus,
// uvp::exec::FlightApp driving a given MissionCore, and a BenchPeer as the rest of the vehicle.
// The input chooses a sequence of operations, each followed by one control tick and the
// executive invariants below; what op 11 does and which extra invariants hold are the target's
// (its Hooks).
//
// Input: one config byte (planner iterations, read and beam budgets, optional speed limit),
// then per operation one op code byte and its arguments:
//   0,1  a healthy world step (nav sample, head step, 0..3 beams with a range or none)
//   2    a configure command (box, resolution, depth, camera side: mostly sensible, any value;
//        small boxes, wide ones for op codes >= 0xE0)
//   3    a control command (start, pause, resume, abort, or a value outside the enum)
//   4    a forged command: wrong sender, bad CRC, or a replay of the last command frame
//   5    a raw frame (any id / table id, format, length, payload; CRC optionally made right)
//   6    a navigation sample with fuzzed values (invalid flag, time jumps, NaN-free but any range)
//   7    a sonar beam with fuzzed values; 8 a servo status with fuzzed faults
//   9    the bus goes down or comes back; 10 time jumps (silence: timeouts)
//   11   the target's own operation (Hooks::core_op)
// Executive invariants after every tick:
//   - setpoints finite, surge within [0, max_speed] (the config's and the mission's), heading
//     within [-pi, pi], depth == the mission depth once a mission is configured;
//   - zero surge whenever a safety fault bit is set or the mission is not exploring;
//   - a forged command (wrong sender, bad CRC, replayed counter) is never accepted;
//   - the setpoints the peer decodes from the bus obey the same bounds (within the wire's
//     resolution);
//   - counters add up (accepted + refused commands <= received);
//   - no message the executive builds is refused by its own encoder (tx_encode_failed == 0).
// Memory: the hub, FlightApp and peer are re-made in static storage for every input; the core
// is the target's (static, reset by the mission configure).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <new>

#include "firmware/core/mission/explorer.hpp"
#include "firmware/exec/bench_peer.hpp"
#include "firmware/exec/flight_app.hpp"
#include "hal/clock.hpp"
#include "hal/inprocess/inprocess_bus.hpp"
#include "protocols/codec.hpp"
#include "protocols/crc8.hpp"
#include "protocols/message_set.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace uvp::fuzz::commands {

constexpr std::uint8_t kCommander = 1;
constexpr TimeUs kStartUs = 1000000;

struct Rig {
  explicit Rig(MissionCore& core) : app(core, *fw_ep) {}
  hal::ManualClock clock{kStartUs};
  hal::InProcessHub hub{clock};
  hal::InProcessEndpoint* fw_ep = hub.attach();
  hal::InProcessEndpoint* peer_ep = hub.attach();
  exec::FlightApp app;
  exec::BenchPeer peer{*peer_ep, kCommander};
  hal::CanFrame last_command{};
  bool have_last_command = false;
};

// What a target adds: op 11, and invariants checked after the executive's own.
struct Hooks {
  void (*core_op)(Rig& rig, Reader& in) = nullptr;
  void (*check)(const Rig& rig) = nullptr;
};

inline bool isCommandId(std::uint32_t id) {
  return id == proto::messageDef<proto::MissionControlMsg>().id ||
         id == proto::messageDef<proto::MissionConfigureMsg>().id;
}

// Every frame of the peer goes through here. The last genuine command is remembered for the
// replay attack only while it is the last frame delivered on a command stream: any other frame
// there (a wrong-sender or raw one with a valid CRC) moves the receiver's E2E counter on, and a
// replay after it is then indistinguishable from a fresh command for a 4-bit counter.
inline void send(Rig& r, const hal::CanFrame& f, bool genuine_command) {
  const bool delivered = r.peer.sendRaw(f) == hal::CanStatus::ok;
  if (!delivered || !isCommandId(f.id)) return;
  r.have_last_command = genuine_command;
  if (genuine_command) r.last_command = f;
}

// A command from the peer's own command channels (so the E2E counters run on like a real
// commander's), with the sender id given.
inline bool encodeControl(Rig& r, std::uint8_t sender, std::uint8_t command, std::uint8_t seq,
                          hal::CanFrame& f) {
  proto::MissionControlMsg m;
  m.commander_id = sender;
  m.command = static_cast<proto::MissionCommand>(command);
  m.request_seq = seq;
  return r.peer.tx_control.encode(m, f) == proto::CodecStatus::ok;
}

// Box ranges of a configure command. Most boxes are small (at most 48 x 48 cells): the mission
// logic is the same at any size, and the O(cells) refreshes of a large grid made 256 ticks
// cost 18 times as much. A wide one (configure op codes >= 0xE0, one in seven) spans up to
// 500 cells a side: large accepted grids, and boxes beyond the 400 x 400 capacity (refused).
constexpr float kSmallBoxMaxM = 24.0f, kSmallBoxMinResM = 0.5f;
constexpr float kWideBoxMaxM = 100.0f, kWideBoxMinResM = 0.2f;
inline bool wideConfigure(std::uint8_t code) { return (code & 0xE0u) == 0xE0u; }

inline bool encodeConfigure(Rig& r, Reader& in, std::uint8_t sender, bool wide,
                            hal::CanFrame& f) {
  const float max_size_m = wide ? kWideBoxMaxM : kSmallBoxMaxM;
  const float min_res_m = wide ? kWideBoxMinResM : kSmallBoxMinResM;
  proto::MissionConfigureMsg m;
  m.commander_id = sender;
  m.request_seq = in.u8();
  m.camera_side = in.flag() ? CameraSide::left : CameraSide::right;
  m.origin_north_m = in.value(-100.0f, 100.0f);
  m.origin_east_m = in.value(-100.0f, 100.0f);
  m.size_north_m = in.value(1.0f, max_size_m);
  m.size_east_m = in.value(1.0f, max_size_m);
  m.resolution_m = in.value(min_res_m, 2.0f);
  m.depth_m = in.value(0.0f, 40.0f);
  return r.peer.tx_configure.encode(m, f) == proto::CodecStatus::ok;
}

inline void checkExecutive(const Rig& r, bool forged_only, std::uint32_t accepted_before) {
  const exec::FlightApp& app = r.app;
  const exec::FwConfig& cfg = app.config();
  const exec::OutSetpoints& sp = app.lastSetpoints();
  UVP_FUZZ_CHECK(std::isfinite(sp.surge_mps) && std::isfinite(sp.heading_rad) &&
                 std::isfinite(sp.depth_m));
  UVP_FUZZ_CHECK(sp.surge_mps >= 0.0f && sp.surge_mps <= cfg.max_speed_mps);
  UVP_FUZZ_CHECK(sp.heading_rad >= -kPi - 1e-5f && sp.heading_rad <= kPi + 1e-5f);
  const exec::MissionState st = app.state();
  if (st != exec::MissionState::idle) {
    UVP_FUZZ_CHECK(sp.depth_m == app.spec().depth_m);
    UVP_FUZZ_CHECK(sp.surge_mps <= app.spec().vehicle.max_speed_mps);
  }
  if ((app.faultBits() & exec::kSafetyFaults) != 0 || st != exec::MissionState::exploring) {
    UVP_FUZZ_CHECK(sp.surge_mps == 0.0f);
  }
  const exec::AppCounters& c = app.counters();
  UVP_FUZZ_CHECK(c.cmd_accepted + c.cmd_refused <= c.cmd_received);
  // Every message the executive builds is one its own codec accepts: nothing it means to say
  // is dropped at the encoder, whatever the core answered.
  UVP_FUZZ_CHECK(c.tx_encode_failed == 0);
  if (forged_only) UVP_FUZZ_CHECK(c.cmd_accepted == accepted_before);
  // What the autopilot sees on the bus.
  const exec::PeerInbox& box = r.peer.inbox();
  if (box.setpoints > 0) {
    const proto::SetpointsMsg& m = box.last_setpoints;
    UVP_FUZZ_CHECK(m.surge_mps >= -0.0005f && m.surge_mps <= cfg.max_speed_mps + 0.0005f);
    if (st != exec::MissionState::idle) {
      UVP_FUZZ_CHECK(std::fabs(m.depth_m - app.spec().depth_m) <= 0.006f);
    }
  }
}

alignas(Rig) inline unsigned char g_rig_storage[sizeof(Rig)];
inline Rig* g_rig = nullptr;

// Runs one input of at most `max_ops` operations through a fresh rig around `core`.
inline void runInput(MissionCore& core, const std::uint8_t* data, std::size_t size, int max_ops,
                     const Hooks& hooks) {
  Reader in(data, size);
  if (g_rig != nullptr) g_rig->~Rig();
  g_rig = new (g_rig_storage) Rig(core);
  Rig& r = *g_rig;

  // The executive's config: nominal, with the per-tick budgets chosen by the input.
  exec::FwConfig cfg;
  cfg.commander_id = kCommander;
  cfg.lock_memory = false;
  const std::uint8_t cmode = in.u8();
  constexpr std::int32_t kIterations[4] = {1, 5, 30, 200};
  cfg.planner_iterations_per_tick = kIterations[cmode & 3u];
  cfg.rx_frames_per_tick = 1 + ((cmode >> 2) & 3u) * 40;
  cfg.beams_per_tick = 1 + ((cmode >> 4) & 3u) * 10;
  if ((cmode & 0x40u) != 0) cfg.max_speed_mps = in.uniform(0.05f, 1.5f);
  UVP_FUZZ_CHECK(r.app.init(cfg, r.clock.nowUs()) == exec::AppError::ok);

  const TimeUs period = static_cast<TimeUs>(cfg.control_period_ms) * 1000;
  for (int op = 0; op < max_ops && !in.empty(); ++op) {
    const std::uint8_t code = in.u8();
    TimeUs dt = period;
    bool forged_only = false;
    const TimeUs now = r.clock.nowUs();
    switch (code % 12) {
      case 0:
      case 1: {
        const int beams = (code >> 4) % 4;
        const float range = (code & 0x80u) != 0 ? in.uniform(0.0f, 25.0f) : 0.0f;
        r.peer.stepWorld(now + period, period, beams, range);
        break;
      }
      case 2: {
        hal::CanFrame f;
        if (encodeConfigure(r, in, kCommander, wideConfigure(code), f)) send(r, f, true);
        break;
      }
      case 3: {
        hal::CanFrame f;
        const std::uint8_t cmd = static_cast<std::uint8_t>(1 + in.u8() % 5);  // 5 is invalid
        if (encodeControl(r, kCommander, cmd, in.u8(), f)) send(r, f, true);
        break;
      }
      case 4: {
        const std::uint8_t how = in.u8() % 3;
        hal::CanFrame f;
        bool ok = false;
        if (how == 0) {  // wrong sender, otherwise well formed
          std::uint8_t sender = in.u8();
          if (sender == kCommander) sender = static_cast<std::uint8_t>(sender + 1);
          ok = (code & 0x80u) != 0
                   ? encodeConfigure(r, in, sender, false, f)
                   : encodeControl(r, sender, static_cast<std::uint8_t>(1 + in.u8() % 4), 7, f);
        } else if (how == 1) {  // bad CRC
          ok = (code & 0x80u) != 0
                   ? encodeConfigure(r, in, kCommander, false, f)
                   : encodeControl(r, kCommander, static_cast<std::uint8_t>(1 + in.u8() % 4), 8, f);
          if (ok) {
            const std::size_t at = 1 + in.u8() % (f.len - 1u);
            f.data[at] = static_cast<std::uint8_t>(f.data[at] ^ (1u + in.u8() % 255u));
          }
        } else if (r.have_last_command) {  // replay of the last command frame
          f = r.last_command;
          ok = true;
        }
        if (ok) {
          // Checked only when nothing else is waiting for the firmware (a genuine command
          // still queued behind the read budget may be accepted in this tick).
          forged_only = r.fw_ep->queued() == 0;
          send(r, f, false);
        }
        break;
      }
      case 5: {
        hal::CanFrame f;
        const std::uint8_t flags = in.u8();
        if ((flags & 1u) != 0) {
          const proto::MessageDef& def = proto::kMessages[(flags >> 1) % proto::kMessageCount];
          f.id = def.id;
          f.fd = def.fd;
          f.len = def.len;
          in.bytes(f.data.data(), f.len);
          if ((flags & 0x80u) != 0) f.data[0] = proto::e2eCrc(def.data_id, f.data.data(), def.len);
          // A raw mission command could be genuine (right CRC, right sender): not "forged".
        } else {
          f.id = in.u16() & hal::kCanStdIdMax;
          f.fd = (flags & 2u) != 0;
          f.len = static_cast<std::uint8_t>(in.u8() % (f.fd ? 65u : 9u));
          if (!hal::validLength(f.fd, f.len)) f.len = 8;
          in.bytes(f.data.data(), f.len);
        }
        send(r, f, false);
        break;
      }
      case 6: {
        NavState s = r.peer.vehicle;
        s.time_us = now + static_cast<TimeUs>(in.u16() % 2000) * 1000 - 1000000;
        s.north_m = in.value(-120.0f, 120.0f);
        s.east_m = in.value(-120.0f, 120.0f);
        s.depth_m = in.value(-5.0f, 50.0f);
        s.yaw_rad = in.value(-3.2f, 3.2f);
        s.roll_rad = in.value(-0.5f, 0.5f);
        s.pitch_rad = in.value(-0.5f, 0.5f);
        s.surge_mps = in.value(-1.0f, 2.0f);
        (void)r.peer.sendNav(s, (code & 0x80u) == 0);
        break;
      }
      case 7: {
        const TimeUs t = now - static_cast<TimeUs>(in.u16()) * 100;
        (void)r.peer.sendBeam(t, in.value(-3.2f, 3.2f), in.flag(), in.value(0.0f, 30.0f));
        break;
      }
      case 8: (void)r.peer.sendServoStatus(in.value(-3.2f, 3.2f), in.u8()); break;
      case 9: r.hub.setDown(!r.hub.down()); break;
      case 10: dt = static_cast<TimeUs>(in.u16()) * 1000; break;  // up to ~65 s of silence
      default:
        if (hooks.core_op != nullptr) hooks.core_op(r, in);
        break;
    }
    const std::uint32_t accepted_before = r.app.counters().cmd_accepted;
    r.clock.advance(dt);
    r.app.pollBus(r.clock.nowUs());
    r.app.tick(r.clock.nowUs());
    r.peer.poll(512);
    checkExecutive(r, forged_only && r.fw_ep->queued() == 0, accepted_before);
    if (hooks.check != nullptr) hooks.check(r);
    if (debugEnabled()) {
      const exec::AppCounters& c = r.app.counters();
      std::fprintf(stderr,
                   "op %d code %u: state %s faults 0x%x surge %.3f | cmd rx %u ok %u refused %u "
                   "(crc %u stale %u sender %u) reason %u beams %u/%u steps: phase %u\n",
                   op, code % 12u, exec::describe(r.app.state()), r.app.faultBits(),
                   static_cast<double>(r.app.lastSetpoints().surge_mps), c.cmd_received,
                   c.cmd_accepted, c.cmd_refused, c.cmd_bad_crc, c.cmd_stale, c.cmd_wrong_sender,
                   static_cast<unsigned>(r.peer.inbox().last_reply.reason),
                   c.beams_integrated, c.beams_received,
                   static_cast<unsigned>(r.app.lastCoreOutput().phase));
    }
  }
}

}  // namespace uvp::fuzz::commands
