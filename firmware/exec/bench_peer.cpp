#include "firmware/exec/bench_peer.hpp"

#include <cmath>

namespace uvp::exec {

template <typename Msg>
hal::CanStatus BenchPeer::sendMsg(proto::TxChannel<Msg>& ch, const Msg& m) {
  hal::CanFrame f;
  if (ch.encode(m, f) != proto::CodecStatus::ok) return hal::CanStatus::invalid_frame;
  return bus_.send(f);
}

hal::CanStatus BenchPeer::sendRaw(const hal::CanFrame& frame) { return bus_.send(frame); }

hal::CanStatus BenchPeer::sendConfigure(const Vec2f& origin_ne, const Vec2f& size_ne,
                                        float resolution_m, float depth_m, CameraSide side) {
  proto::MissionConfigureMsg m;
  m.commander_id = commander_id_;
  m.request_seq = seq_++;
  m.camera_side = side;
  m.origin_north_m = origin_ne.x();
  m.origin_east_m = origin_ne.y();
  m.size_north_m = size_ne.x();
  m.size_east_m = size_ne.y();
  m.resolution_m = resolution_m;
  m.depth_m = depth_m;
  return sendMsg(tx_configure, m);
}

hal::CanStatus BenchPeer::sendControl(proto::MissionCommand command) {
  proto::MissionControlMsg m;
  m.commander_id = commander_id_;
  m.command = command;
  m.request_seq = seq_++;
  return sendMsg(tx_control, m);
}

hal::CanStatus BenchPeer::sendNav(const NavState& nav, bool valid) {
  proto::NavStateMsg m;
  m.north_m = nav.north_m;
  m.east_m = nav.east_m;
  m.depth_m = nav.depth_m;
  m.yaw_rad = wrapPi(nav.yaw_rad);
  m.roll_rad = nav.roll_rad;
  m.pitch_rad = nav.pitch_rad;
  m.surge_mps = nav.surge_mps;
  m.valid = valid;
  m.time_of_validity_us = static_cast<std::uint64_t>(nav.time_us > 0 ? nav.time_us : 0);
  return sendMsg(tx_nav, m);
}

hal::CanStatus BenchPeer::sendBeam(TimeUs ping_time_us, float bearing_rad, bool detected,
                                   float range_m) {
  proto::SonarBeamMsg m;
  m.head_bearing_rad = wrapPi(bearing_rad);
  m.range_m = detected ? range_m : 0.0f;
  m.detected = detected;
  m.intensity = detected ? 200 : 0;
  m.ping_time_us = static_cast<std::uint64_t>(ping_time_us > 0 ? ping_time_us : 0);
  return sendMsg(tx_beam, m);
}

hal::CanStatus BenchPeer::sendServoStatus(float bearing_rad, std::uint8_t fault_bits) {
  proto::ServoStatusMsg m;
  m.head_bearing_rad = wrapPi(bearing_rad);
  m.fault_bits = fault_bits;
  m.sweeping = true;
  return sendMsg(tx_servo, m);
}

void BenchPeer::poll(std::size_t max_frames) {
  hal::CanFrame f;
  for (std::size_t i = 0; i < max_frames; ++i) {
    if (bus_.receive(f) != hal::CanStatus::ok) break;
    ++inbox_.frames;
    const std::size_t idx = proto::findMessage(f.id, f.extended);
    bool ok = true;
    switch (static_cast<proto::MessageIndex>(idx)) {
      case proto::MessageIndex::Setpoints:
        ok = proto::decode(f, inbox_.last_setpoints) == proto::CodecStatus::ok;
        if (ok) ++inbox_.setpoints;
        break;
      case proto::MessageIndex::ServoCommand:
        ok = proto::decode(f, inbox_.last_servo) == proto::CodecStatus::ok;
        if (ok) ++inbox_.servo_commands;
        break;
      case proto::MessageIndex::Heartbeat:
        ok = proto::decode(f, inbox_.last_heartbeat) == proto::CodecStatus::ok;
        if (ok) ++inbox_.heartbeats;
        break;
      case proto::MessageIndex::MissionReply:
        ok = proto::decode(f, inbox_.last_reply) == proto::CodecStatus::ok;
        if (ok) ++inbox_.replies;
        break;
      case proto::MessageIndex::Telemetry:
        ok = proto::decode(f, inbox_.last_telemetry) == proto::CodecStatus::ok;
        if (ok) ++inbox_.telemetry;
        break;
      default: break;  // other nodes' traffic
    }
    if (!ok) ++inbox_.rejected;
  }
}

float BenchPeer::castRange(const Vec2f& p, const Vec2f& dir) const {
  float best = -1.0f;
  for (const Circle& k : scene) {
    const Vec2f oc = p - k.centre_ne;
    const float b = oc.dot(dir);
    const float disc = b * b - (oc.squaredNorm() - k.radius_m * k.radius_m);
    if (disc < 0.0f) continue;
    const float t = -b - std::sqrt(disc);
    if (t > 0.0f && t <= scene_max_range_m && (best < 0.0f || t < best)) best = t;
  }
  return best;
}

void BenchPeer::stepWorld(TimeUs now_us, TimeUs dt_us, int beams, float range_m) {
  const float dt_s = static_cast<float>(dt_us) * 1e-6f;
  // Kinematic vehicle: turns toward the heading demand at a bounded rate, goes at the demanded
  // surge, sits at the demanded depth (enough to exercise the executive, not a dynamics model).
  if (inbox_.setpoints > 0) {
    const proto::SetpointsMsg& sp = inbox_.last_setpoints;
    const float max_turn = degToRad(20.0f) * dt_s;
    float err = wrapPi(sp.heading_rad - vehicle.yaw_rad);
    if (err > max_turn) err = max_turn;
    if (err < -max_turn) err = -max_turn;
    vehicle.yaw_rad = wrapPi(vehicle.yaw_rad + err);
    vehicle.surge_mps = sp.surge_mps;
    vehicle.north_m += std::cos(vehicle.yaw_rad) * sp.surge_mps * dt_s;
    vehicle.east_m += std::sin(vehicle.yaw_rad) * sp.surge_mps * dt_s;
    vehicle.depth_m = sp.depth_m;
  }
  vehicle.time_us = now_us;
  if (!nav_silent) (void)sendNav(vehicle);
  if (head_silent) return;
  const bool have_cmd = inbox_.servo_commands > 0;
  const float left = have_cmd ? inbox_.last_servo.left_limit_rad : degToRad(-60.0f);
  const float right = have_cmd ? inbox_.last_servo.right_limit_rad : degToRad(60.0f);
  const float step = have_cmd && inbox_.last_servo.step_rad > 0.0f ? inbox_.last_servo.step_rad
                                                                   : degToRad(1.8f);
  const int n = beams < 0 ? 0 : (beams > 64 ? 64 : beams);
  for (int i = 0; i < n; ++i) {
    if (!head_stuck) {
      head_bearing_rad += head_dir_ * step;
      if (head_bearing_rad > right) {
        head_bearing_rad = right;
        head_dir_ = -1.0f;
      }
      if (head_bearing_rad < left) {
        head_bearing_rad = left;
        head_dir_ = 1.0f;
      }
    }
    const TimeUs ping = now_us - dt_us + (dt_us * (i + 1)) / (n + 1);
    float r = range_m;
    if (!scene.empty()) {
      r = castRange(Vec2f(vehicle.north_m, vehicle.east_m),
                    headingVector(vehicle.yaw_rad + head_bearing_rad));
    }
    (void)sendBeam(ping, head_bearing_rad, r > 0.0f, r > 0.0f ? r : 0.0f);
  }
  (void)sendServoStatus(head_bearing_rad, head_fault_bits);
}

}  // namespace uvp::exec
