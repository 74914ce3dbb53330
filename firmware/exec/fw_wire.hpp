// The executive's view of the bus: decoded inbound messages and the outbound messages it sends,
// as plain structs, plus the adapter (fw_wire.cpp) that maps them to and from the protocol
// codec in protocols/ (frames, scaling, E2E). Why a separate layer: the executive's logic is
// written and tested against these structs; only the adapter knows the message set's layout.
//
// No allocation; every function O(frame length). Not thread-safe (the adapter owns the E2E
// receive state and the transmit counters of the executive's node).
#pragma once

#include <cstdint>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/exec/mission_fsm.hpp"
#include "hal/can_frame.hpp"
#include "protocols/channel.hpp"
#include "protocols/message_set.hpp"

namespace uvp::exec {

// Verdict of the end-to-end check of a received frame.
enum class E2eVerdict : std::uint8_t {
  ok = 0,
  not_protected,   // the message carries no E2E (not safety-relevant)
  bad_crc,
  repeated,        // counter equal to the last one: a replay or a duplicate
  jump,            // counter skipped ahead: frames were lost (the frame itself is fresh)
};

enum class InKind : std::uint8_t {
  none = 0,
  nav,            // a complete navigation state (all its frames assembled)
  nav_partial,    // one frame of a multi-frame navigation state; nothing to do yet
  beam,
  servo_status,
  mission_command,
  own_or_other,   // a known id this node does not consume (e.g. its own output looped back)
};

enum class DecodeStatus : std::uint8_t {
  ok = 0,
  unknown_id,
  bad_length,
  bad_crc,
  stale_counter,   // E2E repeated counter (replay) on a message that must be fresh
  bad_value,       // a field out of its range (e.g. a reserved enum value)
};

struct InBeam {
  TimeUs ping_time_us = 0;      // firmware clock
  float head_bearing_rad = 0;   // relative to the bow, clockwise +
  bool detected = false;
  float range_m = 0;
  std::uint8_t intensity = 0;
};

struct InServoStatus {
  float bearing_rad = 0.0f;
  std::uint8_t head_faults = 0;
};

struct InMissionCommand {
  MissionCommand command = MissionCommand::abort;
  std::uint8_t sender_id = 0;
  std::uint8_t request_seq = 0;  // chosen by the commander, echoed in the reply
  E2eVerdict e2e = E2eVerdict::ok;
  bool malformed = false;        // CRC fine but a field out of range: refused with bad_value
  // configure only:
  Vec2f box_origin_ne{0.0f, 0.0f};
  Vec2f box_size_ne{0.0f, 0.0f};
  float resolution_m = 0.0f;
  float depth_m = 0.0f;
  CameraSide camera_side = CameraSide::right;
};

struct Inbound {
  InKind kind = InKind::none;
  E2eVerdict e2e = E2eVerdict::not_protected;
  NavState nav{};
  bool nav_valid = false;        // the navigation system flags its solution valid
  InBeam beam{};
  InServoStatus servo{};
  InMissionCommand command{};
};

// --- Outbound ----------------------------------------------------------------------------------
struct OutSetpoints {
  float surge_mps = 0.0f;
  float heading_rad = 0.0f;
  float depth_m = 0.0f;
};

struct OutServoCommand {
  float left_rad = 0.0f;
  float right_rad = 0.0f;
  float step_rad = 0.0f;
};

struct OutCommandReply {
  MissionCommand command = MissionCommand::abort;
  std::uint8_t sender_id = 0;   // who sent the command being answered
  std::uint8_t request_seq = 0; // echo
  bool accepted = false;
  RefusalReason reason = RefusalReason::none;
  MissionState state = MissionState::idle;  // after the command
};

struct OutHeartbeat {
  MissionState state = MissionState::idle;
  std::uint32_t fault_bits = 0;       // FaultBits (flight_app.hpp)
  std::uint32_t uptime_ms = 0;
  std::uint32_t rx_frames = 0;
  std::uint32_t rx_rejected = 0;      // unknown id, bad length, bad CRC, stale, bad value
  std::uint32_t cmd_refused = 0;      // saturated to the wire width by the encoder
  std::uint32_t overruns = 0;
  std::uint32_t bus_errors = 0;       // error frames + bus-down events + send failures
  std::uint32_t tx_failed = 0;
  std::uint32_t heap_after_init = 0;  // allocations after initialisation (must stay 0)
};

struct OutTelemetry {
  bool has_target = false;
  Vec2f target_ne{0.0f, 0.0f};
  std::uint16_t structures_total = 0;
  std::uint16_t structures_done = 0;
  std::uint16_t viewpoints_left = 0;
  float progress = 0.0f;              // [0, 1]: structures done / total (1 when complete)
};

// The adapter. Implemented in fw_wire.cpp against protocols/.
class Wire {
 public:
  // Number of acceptance filters this node needs (<= max_filters) written to `filters`.
  static std::size_t rxFilters(hal::CanFilter* filters, std::size_t max_filters);

  // Decodes one received frame. On ok, `out.kind` says what it was. Never fails hard.
  DecodeStatus decode(const hal::CanFrame& frame, Inbound& out);

  // Encoders: fill `frame` (with the next E2E counter where the message is protected).
  // False only if a value cannot be represented (the caller counts it and sends nothing).
  bool encode(const OutSetpoints& m, hal::CanFrame& frame);
  bool encode(const OutServoCommand& m, hal::CanFrame& frame);
  bool encode(const OutCommandReply& m, hal::CanFrame& frame);
  bool encode(const OutHeartbeat& m, hal::CanFrame& frame);
  bool encode(const OutTelemetry& m, hal::CanFrame& frame);

 private:
  // Receiver side of E2E per consumed stream (CRC, repeated/jumped counters: protocols/e2e.hpp)
  // and the rolling transmit counter per produced message.
  proto::RxChannel<proto::NavStateMsg> rx_nav_{};
  proto::RxChannel<proto::SonarBeamMsg> rx_beam_{};
  proto::RxChannel<proto::ServoStatusMsg> rx_servo_{};
  proto::RxChannel<proto::MissionControlMsg> rx_control_{};
  proto::RxChannel<proto::MissionConfigureMsg> rx_configure_{};
  proto::TxChannel<proto::SetpointsMsg> tx_setpoints_{};
  proto::TxChannel<proto::ServoCommandMsg> tx_servo_{};
  proto::TxChannel<proto::MissionReplyMsg> tx_reply_{};
  proto::TxChannel<proto::HeartbeatMsg> tx_heartbeat_{};
  proto::TxChannel<proto::TelemetryMsg> tx_telemetry_{};
};

}  // namespace uvp::exec
