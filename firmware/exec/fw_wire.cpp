#include "firmware/exec/fw_wire.hpp"

#include <cmath>

#include "protocols/codec.hpp"

namespace uvp::exec {

namespace {

DecodeStatus fromCodec(proto::CodecStatus s) {
  switch (s) {
    case proto::CodecStatus::ok: return DecodeStatus::ok;
    case proto::CodecStatus::wrong_id: return DecodeStatus::unknown_id;
    case proto::CodecStatus::wrong_format:
    case proto::CodecStatus::wrong_length: return DecodeStatus::bad_length;
    case proto::CodecStatus::bad_crc: return DecodeStatus::bad_crc;
    case proto::CodecStatus::out_of_range:
    case proto::CodecStatus::not_finite:
    case proto::CodecStatus::bad_counter:
    case proto::CodecStatus::bad_definition: return DecodeStatus::bad_value;
  }
  return DecodeStatus::bad_value;
}

E2eVerdict fromE2e(proto::E2eStatus s) {
  switch (s) {
    case proto::E2eStatus::ok: return E2eVerdict::ok;
    case proto::E2eStatus::jump: return E2eVerdict::jump;
    case proto::E2eStatus::repeated: return E2eVerdict::repeated;
    case proto::E2eStatus::bad_crc: return E2eVerdict::bad_crc;
    case proto::E2eStatus::stale:
    case proto::E2eStatus::no_data:
    case proto::E2eStatus::fresh: return E2eVerdict::ok;  // poll() answers, not frame verdicts
  }
  return E2eVerdict::bad_crc;
}

// Times on the wire are unsigned 64-bit microseconds; the firmware's clock (TimeUs) is signed.
// No working clock reads more than 2^62 us (146,000 years): a larger time is refused as a bad
// value, which also keeps the difference of any two accepted times representable (a time of
// 2^63 or more would turn negative, and its difference with the clock overflow).
constexpr std::uint64_t kMaxWireTimeUs = std::uint64_t{1} << 62;

// Streams (nav, beams, servo status): only usable frames reach the executive; the others are
// classified for its counters.
DecodeStatus streamStatus(const proto::RxResult& r, Inbound& out) {
  if (r.codec != proto::CodecStatus::ok) return fromCodec(r.codec);
  out.e2e = fromE2e(r.e2e);
  if (r.e2e == proto::E2eStatus::repeated) return DecodeStatus::stale_counter;
  return DecodeStatus::ok;
}

// Best-effort read of a raw field of a command whose CRC or range check failed, so that the
// refusal can name the command and echo the sequence number. 0 when unreadable.
std::uint8_t rawByte(const hal::CanFrame& f, std::uint16_t start_bit) {
  std::uint64_t raw = 0;
  if (!proto::getBits(f.data.data(), f.len, start_bit, 8, raw)) return 0;
  return static_cast<std::uint8_t>(raw);
}

MissionCommand fromWire(proto::MissionCommand c) {
  switch (c) {
    case proto::MissionCommand::configure: return MissionCommand::configure;
    case proto::MissionCommand::start: return MissionCommand::start;
    case proto::MissionCommand::pause: return MissionCommand::pause;
    case proto::MissionCommand::resume: return MissionCommand::resume;
    case proto::MissionCommand::abort: return MissionCommand::abort;
  }
  return MissionCommand::abort;
}

proto::MissionCommand toWire(MissionCommand c) {
  switch (c) {
    case MissionCommand::configure: return proto::MissionCommand::configure;
    case MissionCommand::start: return proto::MissionCommand::start;
    case MissionCommand::pause: return proto::MissionCommand::pause;
    case MissionCommand::resume: return proto::MissionCommand::resume;
    case MissionCommand::abort: return proto::MissionCommand::abort;
  }
  return proto::MissionCommand::abort;
}

proto::RefusalReason toWire(RefusalReason r) {
  switch (r) {
    case RefusalReason::none: return proto::RefusalReason::none;
    // The message set has no CRC reason (yet): a frame that fails its CRC is "bad value".
    case RefusalReason::bad_crc: return proto::RefusalReason::bad_crc;
    case RefusalReason::stale_counter: return proto::RefusalReason::stale_counter;
    case RefusalReason::wrong_commander: return proto::RefusalReason::unknown_commander;
    case RefusalReason::wrong_state: return proto::RefusalReason::wrong_state;
    case RefusalReason::box_too_large: return proto::RefusalReason::box_too_large;
    case RefusalReason::bad_resolution: return proto::RefusalReason::bad_resolution;
    case RefusalReason::bad_depth: return proto::RefusalReason::bad_depth;
    case RefusalReason::bad_value: return proto::RefusalReason::bad_value;
  }
  return proto::RefusalReason::bad_value;
}

proto::FirmwareState toWire(MissionState s) {
  switch (s) {
    case MissionState::idle: return proto::FirmwareState::idle;
    case MissionState::configured: return proto::FirmwareState::configured;
    case MissionState::exploring: return proto::FirmwareState::exploring;
    case MissionState::paused: return proto::FirmwareState::paused;
    case MissionState::complete: return proto::FirmwareState::complete;
    case MissionState::aborted: return proto::FirmwareState::aborted;
    case MissionState::fault: return proto::FirmwareState::fault;
  }
  return proto::FirmwareState::fault;
}

std::uint16_t sat16(std::uint32_t v) { return v > 0xFFFFu ? 0xFFFFu : static_cast<std::uint16_t>(v); }
std::uint8_t sat8(std::uint32_t v) { return v > 0xFFu ? 0xFFu : static_cast<std::uint8_t>(v); }

// Clamp into a signal's range so that a bounded-but-odd value (e.g. -pi vs the table's
// +-3.1416) never makes an encoder refuse a safety frame.
float clampTo(float v, const proto::SignalDef& s) {
  const float lo = static_cast<float>(s.min);
  const float hi = static_cast<float>(s.max);
  return v < lo ? lo : (v > hi ? hi : v);
}

}  // namespace

std::size_t Wire::rxFilters(hal::CanFilter* filters, std::size_t max_filters) {
  return proto::rxFilters(proto::Node::fw, filters, max_filters);
}

DecodeStatus Wire::decode(const hal::CanFrame& frame, Inbound& out) {
  out = Inbound{};
  const std::size_t idx = proto::findMessage(frame.id, frame.extended);
  if (idx >= proto::kMessageCount) return DecodeStatus::unknown_id;
  switch (static_cast<proto::MessageIndex>(idx)) {
    case proto::MessageIndex::NavState: {
      proto::NavStateMsg m;
      const proto::RxResult r = rx_nav_.receive(frame, m);
      const DecodeStatus st = streamStatus(r, out);
      if (st != DecodeStatus::ok) return st;
      if (m.time_of_validity_us > kMaxWireTimeUs) return DecodeStatus::bad_value;
      out.kind = InKind::nav;
      out.nav.time_us = static_cast<TimeUs>(m.time_of_validity_us);
      out.nav.north_m = m.north_m;
      out.nav.east_m = m.east_m;
      out.nav.depth_m = m.depth_m;
      out.nav.yaw_rad = m.yaw_rad;
      out.nav.roll_rad = m.roll_rad;
      out.nav.pitch_rad = m.pitch_rad;
      out.nav.surge_mps = m.surge_mps;
      out.nav_valid = m.valid;
      return DecodeStatus::ok;
    }
    case proto::MessageIndex::SonarBeam: {
      proto::SonarBeamMsg m;
      const proto::RxResult r = rx_beam_.receive(frame, m);
      const DecodeStatus st = streamStatus(r, out);
      if (st != DecodeStatus::ok) return st;
      if (m.ping_time_us > kMaxWireTimeUs) return DecodeStatus::bad_value;
      out.kind = InKind::beam;
      out.beam.ping_time_us = static_cast<TimeUs>(m.ping_time_us);
      out.beam.head_bearing_rad = m.head_bearing_rad;
      out.beam.detected = m.detected;
      out.beam.range_m = m.range_m;
      out.beam.intensity = m.intensity;
      return DecodeStatus::ok;
    }
    case proto::MessageIndex::ServoStatus: {
      proto::ServoStatusMsg m;
      const proto::RxResult r = rx_servo_.receive(frame, m);
      const DecodeStatus st = streamStatus(r, out);
      if (st != DecodeStatus::ok) return st;
      out.kind = InKind::servo_status;
      out.servo.bearing_rad = m.head_bearing_rad;
      out.servo.head_faults = m.fault_bits;
      return DecodeStatus::ok;
    }
    case proto::MessageIndex::MissionControl:
    case proto::MessageIndex::MissionConfigure: {
      // Commands are answered even when they fail their checks, so they come out as
      // mission_command with the verdict attached; only a wrong length/format is dropped
      // (no trustworthy content to answer).
      const bool configure = static_cast<proto::MessageIndex>(idx) ==
                             proto::MessageIndex::MissionConfigure;
      proto::RxResult r;
      proto::MissionControlMsg ctl;
      proto::MissionConfigureMsg cfg;
      r = configure ? rx_configure_.receive(frame, cfg) : rx_control_.receive(frame, ctl);
      if (r.codec == proto::CodecStatus::wrong_format ||
          r.codec == proto::CodecStatus::wrong_length || r.codec == proto::CodecStatus::wrong_id) {
        return fromCodec(r.codec);
      }
      InMissionCommand& c = out.command;
      out.kind = InKind::mission_command;
      if (r.codec != proto::CodecStatus::ok) {
        c.e2e = r.codec == proto::CodecStatus::bad_crc ? E2eVerdict::bad_crc : E2eVerdict::ok;
        c.malformed = r.codec != proto::CodecStatus::bad_crc;
        c.sender_id = rawByte(frame, 16);
        c.request_seq = rawByte(frame, configure ? 24 : 32);
        const std::uint8_t raw_cmd = configure ? 0 : rawByte(frame, 24);
        c.command = (raw_cmd >= 1 && raw_cmd <= 4)
                        ? fromWire(static_cast<proto::MissionCommand>(raw_cmd))
                        : (configure ? MissionCommand::configure : MissionCommand::abort);
        if (!configure && !(raw_cmd >= 1 && raw_cmd <= 4)) c.malformed = true;
        out.e2e = c.e2e;
        return DecodeStatus::ok;
      }
      c.e2e = fromE2e(r.e2e);
      out.e2e = c.e2e;
      if (!proto::usable(r.e2e)) {
        // A replay: the channel keeps the content to itself, but the CRC is good, so read it
        // again for the refusal's echo (command, sender, sequence number).
        if (configure) {
          (void)proto::decode(frame, cfg);
        } else {
          (void)proto::decode(frame, ctl);
        }
      }
      if (configure) {
        c.command = MissionCommand::configure;
        c.sender_id = cfg.commander_id;
        c.request_seq = cfg.request_seq;
        c.box_origin_ne = Vec2f(cfg.origin_north_m, cfg.origin_east_m);
        c.box_size_ne = Vec2f(cfg.size_north_m, cfg.size_east_m);
        c.resolution_m = cfg.resolution_m;
        c.depth_m = cfg.depth_m;
        c.camera_side = cfg.camera_side;
      } else {
        c.command = fromWire(ctl.command);
        c.sender_id = ctl.commander_id;
        c.request_seq = ctl.request_seq;
      }
      return DecodeStatus::ok;
    }
    case proto::MessageIndex::MissionReply:
    case proto::MessageIndex::Setpoints:
    case proto::MessageIndex::ServoCommand:
    case proto::MessageIndex::Heartbeat:
    case proto::MessageIndex::Telemetry:
    case proto::MessageIndex::count:
      out.kind = InKind::own_or_other;  // another node's traffic (or ours, looped back)
      return DecodeStatus::ok;
  }
  return DecodeStatus::unknown_id;
}

bool Wire::encode(const OutSetpoints& m, hal::CanFrame& frame) {
  const proto::MessageDef& d = proto::messageDef<proto::SetpointsMsg>();
  proto::SetpointsMsg w;
  w.surge_mps = clampTo(m.surge_mps, d.signals[0]);
  w.heading_rad = clampTo(m.heading_rad, d.signals[1]);
  w.depth_m = clampTo(m.depth_m, d.signals[2]);
  return tx_setpoints_.encode(w, frame) == proto::CodecStatus::ok;
}

bool Wire::encode(const OutServoCommand& m, hal::CanFrame& frame) {
  const proto::MessageDef& d = proto::messageDef<proto::ServoCommandMsg>();
  proto::ServoCommandMsg w;
  w.left_limit_rad = clampTo(m.left_rad, d.signals[0]);
  w.right_limit_rad = clampTo(m.right_rad, d.signals[1]);
  w.step_rad = clampTo(m.step_rad, d.signals[2]);
  return tx_servo_.encode(w, frame) == proto::CodecStatus::ok;
}

bool Wire::encode(const OutCommandReply& m, hal::CanFrame& frame) {
  proto::MissionReplyMsg w;
  w.commander_id = m.sender_id;
  w.request_seq = m.request_seq;
  w.command = toWire(m.command);
  w.result = m.accepted ? proto::ReplyResult::accepted : proto::ReplyResult::refused;
  w.reason = toWire(m.reason);
  w.state = toWire(m.state);
  return tx_reply_.encode(w, frame) == proto::CodecStatus::ok;
}

bool Wire::encode(const OutHeartbeat& m, hal::CanFrame& frame) {
  proto::HeartbeatMsg w;
  w.state = toWire(m.state);
  w.fault_bits = m.fault_bits;
  w.uptime_ms = m.uptime_ms;
  w.rx_frames = m.rx_frames;
  w.rx_rejected = m.rx_rejected;
  w.cmd_refused = sat16(m.cmd_refused);
  w.cycle_overruns = sat16(m.overruns);
  w.bus_errors = sat16(m.bus_errors);
  w.heap_allocs_after_init = sat16(m.heap_after_init);
  w.tx_failed = sat16(m.tx_failed);
  return tx_heartbeat_.encode(w, frame) == proto::CodecStatus::ok;
}

bool Wire::encode(const OutTelemetry& m, hal::CanFrame& frame) {
  const proto::MessageDef& d = proto::messageDef<proto::TelemetryMsg>();
  proto::TelemetryMsg w;
  const bool finite = isFinite(m.target_ne);
  w.target_north_m = (m.has_target && finite) ? clampTo(m.target_ne.x(), d.signals[0]) : 0.0f;
  w.target_east_m = (m.has_target && finite) ? clampTo(m.target_ne.y(), d.signals[1]) : 0.0f;
  w.structures_done = sat8(m.structures_done);
  w.structures_total = sat8(m.structures_total);
  w.progress = isFinite(m.progress) ? clampTo(m.progress, d.signals[4]) : 0.0f;
  w.viewpoints_left = m.viewpoints_left;
  return tx_telemetry_.encode(w, frame) == proto::CodecStatus::ok;
}

}  // namespace uvp::exec
