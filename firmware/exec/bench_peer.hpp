// BenchPeer: the rest of the vehicle, in miniature, on a CanBus - a navigation system, a sonar
// head that sweeps between the commanded limits, and a mission commander - talking the real
// message set. uvp-fw's --self-check, the executive's unit tests, the vcan peer program and the
// cycle bench drive uvp-fw with it.
//
// Not a simulator of the world: the "vehicle" integrates the setpoints kinematically and the head
// reports "nothing detected" unless told a range. Allocation-free (it runs inside uvp-fw's
// self-check), every call O(1) except poll() (O(max_frames)). Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/static_vector.hpp"
#include "hal/can_bus.hpp"
#include "protocols/channel.hpp"
#include "protocols/message_set.hpp"

namespace uvp::exec {

struct PeerInbox {
  std::uint32_t frames = 0;
  std::uint32_t rejected = 0;        // frames from the firmware that failed decode / E2E
  std::uint32_t setpoints = 0;
  std::uint32_t servo_commands = 0;
  std::uint32_t heartbeats = 0;
  std::uint32_t replies = 0;
  std::uint32_t telemetry = 0;
  proto::SetpointsMsg last_setpoints{};
  proto::ServoCommandMsg last_servo{};
  proto::HeartbeatMsg last_heartbeat{};
  proto::MissionReplyMsg last_reply{};
  proto::TelemetryMsg last_telemetry{};
};

class BenchPeer {
 public:
  BenchPeer(hal::CanBus& bus, std::uint8_t commander_id) : bus_(bus), commander_id_(commander_id) {}

  // Commander. Each returns the bus status of the send (ok/queued = sent).
  hal::CanStatus sendConfigure(const Vec2f& origin_ne, const Vec2f& size_ne, float resolution_m,
                               float depth_m, CameraSide side);
  hal::CanStatus sendControl(proto::MissionCommand command);
  // Navigation and sonar head.
  hal::CanStatus sendNav(const NavState& nav, bool valid = true);
  hal::CanStatus sendBeam(TimeUs ping_time_us, float bearing_rad, bool detected, float range_m);
  hal::CanStatus sendServoStatus(float bearing_rad, std::uint8_t fault_bits);
  // Out of line on purpose: callers built with RTTI (tests) would otherwise make the virtual
  // call themselves, and UBSan's vptr check rejects the no-RTTI firmware object.
  hal::CanStatus sendRaw(const hal::CanFrame& frame);

  // Reads and decodes up to max_frames frames from the firmware into inbox(). O(max_frames).
  void poll(std::size_t max_frames);

  // One step of the simulated vehicle and head at `now_us` after `dt_us`: integrates the last
  // setpoints, sends a nav sample, advances the head one step within the last commanded sector
  // and sends its status and `beams` pings: with a scene, the range to the nearest circle
  // within scene_max_range_m (no detection beyond); without one, `range_m` (detected when > 0).
  void stepWorld(TimeUs now_us, TimeUs dt_us, int beams, float range_m);

  // Forgets the inbox, the simulated vehicle and head and the fault injection (the transmit
  // counters run on, as a real node's would). O(1).
  void reset() {
    inbox_ = PeerInbox{};
    vehicle = NavState{};
    head_bearing_rad = 0.0f;
    head_dir_ = 1.0f;
    nav_silent = head_silent = head_stuck = false;
    head_fault_bits = 0;
    scene.clear();
  }

  // Fault injection for tests.
  bool nav_silent = false;
  bool head_silent = false;     // no status and no beams
  bool head_stuck = false;      // status keeps the same bearing
  std::uint8_t head_fault_bits = 0;

  // Optional world: round structures (centre (north, east), radius) the head can see.
  struct Circle {
    Vec2f centre_ne{0.0f, 0.0f};
    float radius_m = 0.0f;
  };
  StaticVector<Circle, 8> scene{};
  float scene_max_range_m = 20.0f;
  // Range from p along unit `dir` to the nearest circle, or -1 when none within max range. O(8).
  float castRange(const Vec2f& p, const Vec2f& dir) const;

  NavState vehicle{};           // the simulated vehicle state (time_us = last sample)
  float head_bearing_rad = 0.0f;
  std::uint8_t commander_id() const { return commander_id_; }
  void setCommander(std::uint8_t id) { commander_id_ = id; }
  std::uint8_t lastRequestSeq() const { return static_cast<std::uint8_t>(seq_ - 1u); }
  const PeerInbox& inbox() const { return inbox_; }
  PeerInbox& inbox() { return inbox_; }

  // The peer's transmit channels (public for tests that forge counters).
  proto::TxChannel<proto::MissionConfigureMsg> tx_configure{};
  proto::TxChannel<proto::MissionControlMsg> tx_control{};
  proto::TxChannel<proto::NavStateMsg> tx_nav{};
  proto::TxChannel<proto::SonarBeamMsg> tx_beam{};
  proto::TxChannel<proto::ServoStatusMsg> tx_servo{};

 private:
  template <typename Msg>
  hal::CanStatus sendMsg(proto::TxChannel<Msg>& ch, const Msg& m);

  hal::CanBus& bus_;
  std::uint8_t commander_id_;
  std::uint8_t seq_ = 0;
  float head_dir_ = 1.0f;
  PeerInbox inbox_{};
};

}  // namespace uvp::exec
