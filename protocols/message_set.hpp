// The UVP CAN message set: every message defined ONCE, here.
//
// Each message is one line of UVP_MESSAGES (name, identifier, CAN FD or classic, length, E2E
// data id, period, receive timeout, sender, receivers, comment) and one signal list
// UVP_SIGNALS_<Name> (field, C++ type, start bit, bit length, signed, factor, offset, min, max,
// unit, value table, comment). From these two lists come, by macro expansion:
//   - the typed struct <Name>Msg (one field per signal, in physical units: the signal's unit),
//   - the constexpr tables kMessages / k<Name>Signals that the codec and the DBC writer walk,
//   - the filters a node needs (rxFilters()).
// Nothing else describes a frame; protocols/uvp.dbc is generated from these tables and a unit
// test fails when the checked-in file differs.
//
// Layout rules (all messages):
//  - Byte order little endian (Intel, DBC "@1"); start bit = LSB position, bit k of byte b = 8b+k.
//  - Every message is E2E protected: byte 0 = CRC-8 (SAE J1850: poly 0x1D, init 0xFF, xor-out
//    0xFF) over the message's 16-bit data id (low byte first, not transmitted) followed by bytes
//    1..len-1; bits 8..11 = 4-bit rolling counter (+1 per frame sent, mod 16); bits 12..15 and
//    any byte not covered by a signal are reserved and sent as 0. Signals start at bit 16.
//  - Values are physical = raw * factor + offset; the codec refuses (encode) and rejects
//    (decode) anything outside [min, max] (half a resolution step of tolerance).
//  - Standard 11-bit identifiers; a lower identifier wins arbitration, so commands from the
//    operator (0x01x) beat control traffic (0x02x..0x03x) beat sensor streams and status.
// Classic vs FD: the bus runs CAN FD (ISO 11898-1:2015; every node FD-capable). Frames to and
// from simple actuator controllers (autopilot, servo head) are classic CAN with 8 bytes, which
// any controller handles; messages that do not fit 8 bytes with their E2E header and must stay
// atomic (one consistent sample, one command) are single CAN FD frames rather than multi-frame
// transfers: navigation (one time of validity for all fields), sonar beam (64-bit ping time),
// mission configure (box, resolution, depth, camera), heartbeat (counters), telemetry.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/core/common/sensors.hpp"

namespace uvp::proto {

// ---- Nodes --------------------------------------------------------------------------------
#define UVP_NODES(N)                                                          \
  N(fw, "UVP_FW", "the uvp-fw flight program (this firmware)")                \
  N(nav, "NAV", "navigation system (position, depth, attitude)")              \
  N(head, "SONAR_HEAD", "mechanically scanned profiling sonar and its servo") \
  N(autopilot, "AUTOPILOT", "vehicle low-level controller (thrusters)")       \
  N(topside, "TOPSIDE", "mission commander (operator console or mission computer)")

enum class Node : std::uint8_t {
#define UVP_NODE_ENUM(id, dbc, comment) id,
  UVP_NODES(UVP_NODE_ENUM)
#undef UVP_NODE_ENUM
      count
};
inline constexpr std::size_t kNodeCount = static_cast<std::size_t>(Node::count);
constexpr std::uint32_t nodeBit(Node n) { return 1u << static_cast<std::uint32_t>(n); }
inline constexpr std::uint32_t kAllNodes = (1u << kNodeCount) - 1u;

struct NodeDef {
  const char* dbc_name;
  const char* comment;
};
inline constexpr NodeDef kNodes[] = {
#define UVP_NODE_DEF(id, dbc, comment) NodeDef{dbc, comment},
    UVP_NODES(UVP_NODE_DEF)
#undef UVP_NODE_DEF
};

// ---- Value tables (enumerations on the wire) ------------------------------------------------
struct ValueName {
  std::int64_t value;
  const char* name;
};
struct ValueTable {
  const ValueName* entries;
  std::size_t count;
};

#define UVP_ENUM_MISSION_COMMAND(E) E(configure, 0) E(start, 1) E(pause, 2) E(resume, 3) E(abort, 4)
#define UVP_ENUM_REPLY_RESULT(E) E(accepted, 0) E(refused, 1)
// Why a command was refused. The firmware picks the first that applies.
#define UVP_ENUM_REFUSAL_REASON(E)                                                             \
  E(none, 0) E(wrong_state, 1) E(unknown_commander, 2) E(stale_counter, 3) E(box_too_large, 4) \
  E(bad_resolution, 5) E(bad_depth, 6) E(bad_value, 7) E(not_configured, 8) E(bad_crc, 9)
#define UVP_ENUM_FIRMWARE_STATE(E) \
  E(idle, 0) E(configured, 1) E(exploring, 2) E(paused, 3) E(complete, 4) E(aborted, 5) E(fault, 6)
#define UVP_ENUM_CAMERA_SIDE(E) E(left, 0) E(right, 1)

#define UVP_ENUM_MEMBER(name, value) name = value,
#define UVP_ENUM_ENTRY(name, value) ValueName{value, #name},
#define UVP_DEFINE_ENUM(Type, LIST)                                               \
  enum class Type : std::uint8_t { LIST(UVP_ENUM_MEMBER) };                       \
  inline constexpr ValueName k##Type##Names[] = {LIST(UVP_ENUM_ENTRY)};           \
  inline constexpr ValueTable k##Type##Values = {k##Type##Names,                  \
                                                 sizeof(k##Type##Names) / sizeof(ValueName)};

UVP_DEFINE_ENUM(MissionCommand, UVP_ENUM_MISSION_COMMAND)
UVP_DEFINE_ENUM(ReplyResult, UVP_ENUM_REPLY_RESULT)
UVP_DEFINE_ENUM(RefusalReason, UVP_ENUM_REFUSAL_REASON)
UVP_DEFINE_ENUM(FirmwareState, UVP_ENUM_FIRMWARE_STATE)
// The wire values of CameraSide are those of uvp::CameraSide (checked below).
inline constexpr ValueName kCameraSideNames[] = {UVP_ENUM_CAMERA_SIDE(UVP_ENUM_ENTRY)};
inline constexpr ValueTable kCameraSideValues = {kCameraSideNames, 2};
static_assert(static_cast<int>(CameraSide::left) == 0 && static_cast<int>(CameraSide::right) == 1);

// Bit masks carried in fault_bits fields.
namespace servo_fault {
inline constexpr std::uint8_t kStalled = 1u << 0;         // commanded to move, bearing not changing
inline constexpr std::uint8_t kNotHomed = 1u << 1;        // bearing reference not established
inline constexpr std::uint8_t kOverCurrent = 1u << 2;
inline constexpr std::uint8_t kCommandTimeout = 1u << 3;  // no ServoCommand within its timeout
inline constexpr std::uint8_t kPositionError = 1u << 4;   // reached bearing differs from the step
}  // namespace servo_fault
namespace fw_fault {
inline constexpr std::uint32_t kNavTimeout = 1u << 0;
inline constexpr std::uint32_t kSonarTimeout = 1u << 1;
inline constexpr std::uint32_t kServoFault = 1u << 2;
inline constexpr std::uint32_t kServoTimeout = 1u << 3;
inline constexpr std::uint32_t kBusDown = 1u << 4;
inline constexpr std::uint32_t kCycleOverrun = 1u << 5;
inline constexpr std::uint32_t kCapacity = 1u << 6;      // a fixed capacity was reached
inline constexpr std::uint32_t kConfigInvalid = 1u << 7;
inline constexpr std::uint32_t kNavInvalid = 1u << 8;    // nav system flags its solution invalid
// Bits 9..31 are free for the executive (document them in firmware/exec/sdd.md).
}  // namespace fw_fault

// ---- Signals ------------------------------------------------------------------------------
// X(field, type, start_bit, bits, is_signed, factor, offset, min, max, unit, values, comment)
// `values` is a ValueTable pointer or nullptr. Angles: radians; bearings relative to the bow,
// clockwise positive; headings clockwise from north in [-pi, pi]; positions local NED.
#define UVP_PI_LIM 3.1416

#define UVP_SIGNALS_MissionControl(X)                                                          \
  X(commander_id, std::uint8_t, 16, 8, false, 1, 0, 0, 255, "", nullptr,                       \
    "Sender of the command; only the configured commander is obeyed")                          \
  X(command, MissionCommand, 24, 8, false, 1, 0, 1, 4, "", &kMissionCommandValues,             \
    "start, pause, resume or abort (configure has its own message)")                           \
  X(request_seq, std::uint8_t, 32, 8, false, 1, 0, 0, 255, "", nullptr,                        \
    "Chosen by the commander, echoed in MissionReply")

#define UVP_SIGNALS_MissionConfigure(X)                                                        \
  X(commander_id, std::uint8_t, 16, 8, false, 1, 0, 0, 255, "", nullptr, "Sender of the command") \
  X(request_seq, std::uint8_t, 24, 8, false, 1, 0, 0, 255, "", nullptr, "Echoed in MissionReply") \
  X(camera_side, CameraSide, 32, 8, false, 1, 0, 0, 1, "", &kCameraSideValues,                 \
    "Side the inspection camera looks to")                                                     \
  X(origin_north_m, float, 48, 32, true, 0.01, 0, -32000, 32000, "m", nullptr,                 \
    "South-west corner of the box, north of the NED origin")                                   \
  X(origin_east_m, float, 80, 32, true, 0.01, 0, -32000, 32000, "m", nullptr,                  \
    "South-west corner of the box, east of the NED origin")                                    \
  X(size_north_m, float, 112, 16, false, 0.01, 0, 0, 655.35, "m", nullptr,                     \
    "Box extent to the north (the firmware refuses more than its grid holds)")                 \
  X(size_east_m, float, 128, 16, false, 0.01, 0, 0, 655.35, "m", nullptr, "Box extent to the east") \
  X(resolution_m, float, 144, 16, false, 0.001, 0, 0, 65.535, "m", nullptr, "Grid cell edge")  \
  X(depth_m, float, 160, 16, false, 0.01, 0, 0, 655.35, "m", nullptr,                          \
    "Safe exploration depth, positive down")

#define UVP_SIGNALS_MissionReply(X)                                                            \
  X(commander_id, std::uint8_t, 16, 8, false, 1, 0, 0, 255, "", nullptr, "Commander answered") \
  X(request_seq, std::uint8_t, 24, 8, false, 1, 0, 0, 255, "", nullptr, "Echo of the request") \
  X(command, MissionCommand, 32, 8, false, 1, 0, 0, 4, "", &kMissionCommandValues,             \
    "Command answered")                                                                        \
  X(result, ReplyResult, 40, 8, false, 1, 0, 0, 1, "", &kReplyResultValues, "accepted/refused") \
  X(reason, RefusalReason, 48, 8, false, 1, 0, 0, 9, "", &kRefusalReasonValues,                \
    "Why it was refused (none when accepted)")                                                 \
  X(state, FirmwareState, 56, 8, false, 1, 0, 0, 6, "", &kFirmwareStateValues,                 \
    "Mission state after the command")

#define UVP_SIGNALS_Setpoints(X)                                                               \
  X(surge_mps, float, 16, 16, true, 0.001, 0, -2, 2, "m/s", nullptr, "Forward speed demand")   \
  X(heading_rad, float, 32, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr,      \
    "Heading demand, clockwise from north")                                                    \
  X(depth_m, float, 48, 16, false, 0.01, 0, 0, 655.35, "m", nullptr, "Depth demand, positive down")

#define UVP_SIGNALS_ServoCommand(X)                                                            \
  X(left_limit_rad, float, 16, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr,   \
    "Counter-clockwise end of the sweep sector, relative to the bow")                          \
  X(right_limit_rad, float, 32, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr,  \
    "Clockwise end of the sweep sector, relative to the bow")                                  \
  X(step_rad, float, 48, 16, false, 0.0001, 0, 0, 1, "rad", nullptr,                           \
    "Head step between pings; the head sweeps back and forth by itself")

#define UVP_SIGNALS_ServoStatus(X)                                                             \
  X(head_bearing_rad, float, 16, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr, \
    "Bearing the head has reached, relative to the bow")                                       \
  X(fault_bits, std::uint8_t, 32, 8, false, 1, 0, 0, 255, "", nullptr,                         \
    "1 stalled, 2 not homed, 4 over-current, 8 command timeout, 16 position error")            \
  X(sweeping, bool, 40, 1, false, 1, 0, 0, 1, "", nullptr, "Head is sweeping the commanded sector")

#define UVP_SIGNALS_SonarBeam(X)                                                               \
  X(head_bearing_rad, float, 16, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr, \
    "Head bearing at which this ping was taken, relative to the bow")                          \
  X(range_m, float, 32, 16, false, 0.001, 0, 0, 65.535, "m", nullptr,                          \
    "Range of the detection (meaningless when detected = 0)")                                  \
  X(detected, bool, 48, 1, false, 1, 0, 0, 1, "", nullptr, "0: nothing returned within max range") \
  X(intensity, std::uint8_t, 56, 8, false, 1, 0, 0, 255, "", nullptr, "Echo strength")         \
  X(ping_time_us, std::uint64_t, 64, 64, false, 1, 0, 0, 18446744073709551615.0, "us", nullptr, \
    "Time of the ping, monotonic clock shared with the firmware")

#define UVP_SIGNALS_NavState(X)                                                                \
  X(north_m, float, 16, 32, true, 0.01, 0, -32000, 32000, "m", nullptr, "Position north (NED)") \
  X(east_m, float, 48, 32, true, 0.01, 0, -32000, 32000, "m", nullptr, "Position east (NED)")  \
  X(depth_m, float, 80, 16, true, 0.01, 0, -10, 327.67, "m", nullptr, "Depth, positive down")  \
  X(yaw_rad, float, 96, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr,          \
    "Heading, clockwise from north")                                                           \
  X(roll_rad, float, 112, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr, "Roll") \
  X(pitch_rad, float, 128, 16, true, 0.0001, 0, -UVP_PI_LIM, UVP_PI_LIM, "rad", nullptr, "Pitch") \
  X(surge_mps, float, 144, 16, true, 0.001, 0, -5, 5, "m/s", nullptr, "Forward speed")         \
  X(valid, bool, 160, 1, false, 1, 0, 0, 1, "", nullptr, "Navigation solution valid")          \
  X(time_of_validity_us, std::uint64_t, 192, 64, false, 1, 0, 0, 18446744073709551615.0, "us", \
    nullptr, "Time the sample is valid at, monotonic clock shared with the firmware")

#define UVP_SIGNALS_Heartbeat(X)                                                               \
  X(state, FirmwareState, 16, 8, false, 1, 0, 0, 6, "", &kFirmwareStateValues, "Mission state") \
  X(fault_bits, std::uint32_t, 32, 32, false, 1, 0, 0, 4294967295.0, "", nullptr,              \
    "1 nav timeout, 2 sonar timeout, 4 servo fault, 8 servo timeout, 16 bus down, 32 overrun, " \
    "64 capacity, 128 config invalid, 256 nav invalid")                                        \
  X(uptime_ms, std::uint32_t, 64, 32, false, 1, 0, 0, 4294967295.0, "ms", nullptr, "Since power-up") \
  X(rx_frames, std::uint32_t, 96, 32, false, 1, 0, 0, 4294967295.0, "", nullptr, "Frames received") \
  X(rx_rejected, std::uint32_t, 128, 32, false, 1, 0, 0, 4294967295.0, "", nullptr,            \
    "Frames rejected (unknown id, length, CRC, counter, range)")                               \
  X(cmd_refused, std::uint16_t, 160, 16, false, 1, 0, 0, 65535, "", nullptr, "Commands refused") \
  X(cycle_overruns, std::uint16_t, 176, 16, false, 1, 0, 0, 65535, "", nullptr, "Control ticks late") \
  X(bus_errors, std::uint16_t, 192, 16, false, 1, 0, 0, 65535, "", nullptr,                    \
    "Error frames, bus-downs and send failures")                                               \
  X(heap_allocs_after_init, std::uint16_t, 208, 16, false, 1, 0, 0, 65535, "", nullptr,        \
    "Heap allocations since the end of initialisation (must stay 0)")                          \
  X(tx_failed, std::uint16_t, 224, 16, false, 1, 0, 0, 65535, "", nullptr, "Frames not sent")

#define UVP_SIGNALS_Telemetry(X)                                                               \
  X(target_north_m, float, 16, 32, true, 0.01, 0, -32000, 32000, "m", nullptr, "Current viewpoint") \
  X(target_east_m, float, 48, 32, true, 0.01, 0, -32000, 32000, "m", nullptr, "Current viewpoint") \
  X(structures_done, std::uint8_t, 80, 8, false, 1, 0, 0, 255, "", nullptr, "Structures finished") \
  X(structures_total, std::uint8_t, 88, 8, false, 1, 0, 0, 255, "", nullptr, "Structures known") \
  X(progress, float, 96, 16, false, 0.0001, 0, 0, 1, "", nullptr, "Fraction of the work done") \
  X(viewpoints_left, std::uint16_t, 112, 16, false, 1, 0, 0, 65535, "", nullptr, "Open viewpoints")

// ---- Messages -----------------------------------------------------------------------------
// M(Name, id, fd, len, data_id, period_ms, timeout_ms, sender, receivers, comment)
// period 0: sent on event; timeout 0: no receive timeout.
#define UVP_RX(a) nodeBit(Node::a)
#define UVP_MESSAGES(M)                                                                        \
  M(MissionControl, 0x010, false, 8, 0x5510, 0, 0, topside, UVP_RX(fw),                        \
    "Start, pause, resume or abort the mission; answered by MissionReply")                     \
  M(MissionConfigure, 0x011, true, 24, 0x5511, 0, 0, topside, UVP_RX(fw),                      \
    "Configure the bounding box, resolution, depth and camera side; answered by MissionReply") \
  M(MissionReply, 0x018, false, 8, 0x5518, 0, 0, fw, UVP_RX(topside),                          \
    "Accept or refusal (with reason) of one mission command")                                  \
  M(Setpoints, 0x020, false, 8, 0x5520, 100, 300, fw, UVP_RX(autopilot),                       \
    "Surge, heading and depth demands at the 10 Hz control rate")                              \
  M(ServoCommand, 0x030, false, 8, 0x5530, 100, 500, fw, UVP_RX(head),                         \
    "Sweep sector limits and step for the sonar head")                                         \
  M(ServoStatus, 0x031, false, 8, 0x5531, 100, 500, head, UVP_RX(fw),                          \
    "Head bearing reached and fault bits")                                                     \
  M(SonarBeam, 0x040, true, 16, 0x5540, 33, 1000, head, UVP_RX(fw),                            \
    "One ping of the profiling sonar (up to ~30 per second)")                                  \
  M(NavState, 0x050, true, 32, 0x5550, 100, 300, nav, UVP_RX(fw),                              \
    "Navigation sample: position, depth, attitude, speed and their time of validity")          \
  M(Heartbeat, 0x060, true, 32, 0x5560, 500, 1500, fw, kAllNodes & ~UVP_RX(fw),                \
    "Firmware state, faults, uptime and counters, from power-up")                              \
  M(Telemetry, 0x070, true, 16, 0x5570, 1000, 3000, fw, UVP_RX(topside),                       \
    "Mission progress: target viewpoint, structures, progress")

// ---- Generated: tables --------------------------------------------------------------------
struct SignalDef {
  const char* name;
  std::uint16_t start_bit;
  std::uint8_t bits;
  bool is_signed;
  double factor;
  double offset;
  double min;  // physical
  double max;  // physical
  const char* unit;
  const ValueTable* values;
  const char* comment;
};

struct MessageDef {
  const char* name;
  std::uint32_t id;
  bool extended;
  bool fd;
  std::uint8_t len;
  std::uint16_t data_id;   // E2E data id, not transmitted
  std::uint32_t period_ms;
  std::uint32_t timeout_ms;
  Node sender;
  std::uint32_t receivers;  // nodeBit() mask
  const SignalDef* signals;
  std::size_t signal_count;
  const char* comment;
};

#define UVP_SIGNAL_DEF(field, type, start, bits, sgn, factor, offset, mn, mx, unit, values, comment) \
  SignalDef{#field, start, bits, sgn, factor, offset, mn, mx, unit, values, comment},
#define UVP_SIGNAL_TABLE(Name, ...) \
  inline constexpr SignalDef k##Name##Signals[] = {UVP_SIGNALS_##Name(UVP_SIGNAL_DEF)};
UVP_MESSAGES(UVP_SIGNAL_TABLE)
#undef UVP_SIGNAL_TABLE

enum class MessageIndex : std::uint8_t {
#define UVP_MSG_ENUM(Name, ...) Name,
  UVP_MESSAGES(UVP_MSG_ENUM)
#undef UVP_MSG_ENUM
      count
};
inline constexpr std::size_t kMessageCount = static_cast<std::size_t>(MessageIndex::count);

inline constexpr MessageDef kMessages[] = {
#define UVP_MSG_DEF(Name, id, fd, len, data_id, period, timeout, sender, rx, comment)            \
  MessageDef{#Name, id, false, fd, len, data_id, period, timeout, Node::sender, rx,               \
             k##Name##Signals, sizeof(k##Name##Signals) / sizeof(SignalDef), comment},
    UVP_MESSAGES(UVP_MSG_DEF)
#undef UVP_MSG_DEF
};

// ---- Generated: typed structs -------------------------------------------------------------
#define UVP_STRUCT_FIELD(field, type, ...) type field{};
#define UVP_MSG_STRUCT(Name, ...) \
  struct Name##Msg {              \
    UVP_SIGNALS_##Name(UVP_STRUCT_FIELD)                               \
  };
UVP_MESSAGES(UVP_MSG_STRUCT)
#undef UVP_MSG_STRUCT

// MessageTraits<XMsg>::kIndex names the table row of a struct; visitFields() walks its fields
// in signal order, calling v(field, SignalDef) and stopping at the first false.
template <typename Msg>
struct MessageTraits;

#define UVP_VISIT_FIELD(field, ...)              \
  if (!v(m.field, defs[k])) return false;        \
  ++k;
#define UVP_VISIT_BODY(Name)                                  \
  const SignalDef* defs = k##Name##Signals;                   \
  std::size_t k = 0;                                          \
  UVP_SIGNALS_##Name(UVP_VISIT_FIELD)                         \
  return k == sizeof(k##Name##Signals) / sizeof(SignalDef);
#define UVP_MSG_TRAITS(Name, ...)                                          \
  template <>                                                              \
  struct MessageTraits<Name##Msg> {                                        \
    static constexpr MessageIndex kIndex = MessageIndex::Name;             \
  };                                                                       \
  template <typename V>                                                    \
  inline bool visitFields(const Name##Msg& m, V& v) { UVP_VISIT_BODY(Name) } \
  template <typename V>                                                    \
  inline bool visitFields(Name##Msg& m, V& v) { UVP_VISIT_BODY(Name) }
UVP_MESSAGES(UVP_MSG_TRAITS)
#undef UVP_MSG_TRAITS
#undef UVP_VISIT_FIELD
#undef UVP_VISIT_BODY

template <typename Msg>
constexpr const MessageDef& messageDef() {
  return kMessages[static_cast<std::size_t>(MessageTraits<Msg>::kIndex)];
}

}  // namespace uvp::proto
