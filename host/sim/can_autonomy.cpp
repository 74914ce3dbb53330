#include "host/sim/can_autonomy.hpp"

#include "host/replay/firmware_view.hpp"

#include <algorithm>
#include <iostream>

#include <nlohmann/json.hpp>

#include "firmware/exec/fw_config.hpp"
#include "hal/candump_log.hpp"
#include "hal/clock.hpp"
#include "hal/socketcan/socketcan_bus.hpp"
#include "hal/time_scaled.hpp"
#include "host/replay/replay.hpp"
#include "protocols/channel.hpp"
#include "protocols/codec.hpp"

namespace uvp::sim {

namespace {
constexpr std::uint8_t kCommanderId = 1;  // the simulator plays the topside commander
}

struct CanAutonomy::Io {
  explicit Io(std::int32_t k) : clock(mono, k), bus(socket, k) {}
  hal::MonotonicClock mono;
  hal::SocketCanBus socket;
  hal::TimeScaledClock clock;
  hal::TimeScaledBus bus;
  proto::TxChannel<proto::NavStateMsg> nav_tx;
  proto::TxChannel<proto::SonarBeamMsg> beam_tx;
  proto::TxChannel<proto::ServoStatusMsg> servo_tx;
  proto::TxChannel<proto::MissionConfigureMsg> configure_tx;
  proto::TxChannel<proto::MissionControlMsg> control_tx;
};

CanAutonomy::CanAutonomy(CanAutonomyOptions options)
    : opt_(std::move(options)), io_(std::make_unique<Io>(opt_.time_scale)) {}
CanAutonomy::~CanAutonomy() = default;

bool CanAutonomy::sendFrame(const hal::CanFrame& f) {
  hal::CanFrame stamped = f;
  stamped.timestamp_us = io_->clock.nowUs();
  const hal::CanStatus s = io_->bus.send(f);
  if (s != hal::CanStatus::ok && s != hal::CanStatus::queued) return false;
  frames_.push_back(stamped);
  return true;
}

void CanAutonomy::receiveAll(ActuatorCommands* out) {
  io_->bus.service(io_->clock.nowUs());
  hal::CanFrame f;
  for (int guard = 0; guard < 100000 && io_->bus.receive(f) == hal::CanStatus::ok; ++guard) {
    if (f.timestamp_us <= 0) f.timestamp_us = io_->clock.nowUs();
    frames_.push_back(f);
    // Decoded per frame, so that a reply counts only when it answers our latest request.
    replay::FirmwareStatus st{};
    st.reply_commander = kCommanderId;
    if (!replay::decodeFirmwareFrame(f, out, st)) continue;
    if (st.got_heartbeat) {
      got_heartbeat_ = true;
      last_state_ = st.state;
      heap_after_init_ = st.heap_allocs_after_init;
    }
    if (st.got_reply && st.reply_seq == request_seq_) {
      got_reply_ = true;
      last_accepted_ = st.reply_accepted;
      last_reason_ = st.reply_reason;
      last_state_ = st.state;
    }
  }
}

bool CanAutonomy::start(const MissionSetup& setup, std::string& err) {
  setup_ = setup;
  if (!hal::validTimeScale(opt_.time_scale)) {
    err = "--time-scale must be 1..1000";
    return false;
  }
  const hal::CanStatus os = io_->socket.open(opt_.iface.c_str(), nullptr, 0);
  if (os != hal::CanStatus::ok) {
    err = "--can " + opt_.iface + ": " + hal::describe(os) + " (errno " + std::to_string(io_->socket.lastErrno()) + ")";
    return false;
  }
  // Real-time waits (the scaled clock only multiplies): poll every 5 ms of wall time.
  auto waitFor = [&](double wall_s, const bool& flag) {
    const std::int64_t until = io_->mono.nowUs() + static_cast<std::int64_t>(wall_s * 1e6);
    while (!flag && io_->mono.nowUs() < until) {
      receiveAll(nullptr);
      if (flag) break;
      (void)io_->mono.sleepUntil(io_->mono.nowUs() + 5000);
    }
    return flag;
  };
  if (!waitFor(opt_.startup_timeout_s, got_heartbeat_)) {
    err = "no heartbeat from uvp-fw on " + opt_.iface + " within " + std::to_string(opt_.startup_timeout_s) + " s";
    return false;
  }
  auto command = [&](const hal::CanFrame& frame, const char* what) -> bool {
    got_reply_ = false;
    if (!sendFrame(frame)) {
      err = std::string("could not send the ") + what + " command";
      return false;
    }
    if (!waitFor(opt_.reply_timeout_s, got_reply_) || !last_accepted_) {
      err = std::string("firmware ") + (got_reply_ ? "refused" : "did not answer") + " the " + what +
            " command (reason " + std::to_string(last_reason_) + ")";
      return false;
    }
    return true;
  };
  const proto::MissionConfigureMsg c = replay::configureCommand(setup, kCommanderId, ++request_seq_);
  hal::CanFrame frame;
  if (io_->configure_tx.encode(c, frame) != proto::CodecStatus::ok) {
    err = "mission configuration does not fit the protocol's ranges";
    return false;
  }
  if (!command(frame, "configure")) return false;
  const proto::MissionControlMsg s =
      replay::controlCommand(proto::MissionCommand::start, kCommanderId, ++request_seq_);
  if (io_->control_tx.encode(s, frame) != proto::CodecStatus::ok) {
    err = "start command does not encode";
    return false;
  }
  if (!command(frame, "start")) return false;
  t0_us_ = io_->clock.nowUs();  // simulation t = 0 on the bus timeline
  return true;
}

void CanAutonomy::step(TimeUs now, const SensorBatch& in, ActuatorCommands& out) {
  // Pace: simulation time `now` happens at bus time t0 + now.
  if (io_->clock.sleepUntil(t0_us_ + now) == hal::ClockStatus::deadline_passed) ++late_steps_;
  receiveAll(&out);
  hal::CanFrame frame;
  std::size_t n = 0, p = 0;
  while (n < in.nav_samples.size() || p < in.pings.size()) {
    const bool take_nav = p >= in.pings.size() ||
                          (n < in.nav_samples.size() && in.nav_samples[n].time_us <= in.pings[p].time_us);
    if (take_nav) {
      const NavState& st = in.nav_samples[n++];
      proto::NavStateMsg m;
      m.north_m = st.north_m;
      m.east_m = st.east_m;
      m.depth_m = st.depth_m;
      m.yaw_rad = st.yaw_rad;
      m.roll_rad = st.roll_rad;
      m.pitch_rad = st.pitch_rad;
      m.surge_mps = st.surge_mps;
      m.valid = true;
      m.time_of_validity_us = static_cast<std::uint64_t>(t0_us_ + st.time_us);
      if (io_->nav_tx.encode(m, frame) == proto::CodecStatus::ok) (void)sendFrame(frame);
    } else {
      const PingReport& r = in.pings[p++];
      proto::SonarBeamMsg m;
      m.head_bearing_rad = r.head_bearing_rad;
      m.detected = r.detected;
      m.range_m = r.detected ? std::min(r.range_m, 65.0f) : 0.0f;
      m.intensity = r.intensity;
      m.ping_time_us = static_cast<std::uint64_t>(t0_us_ + r.time_us);
      if (io_->beam_tx.encode(m, frame) == proto::CodecStatus::ok) (void)sendFrame(frame);
    }
  }
  proto::ServoStatusMsg st;
  st.head_bearing_rad = in.servo.head_bearing_rad;
  st.fault_bits = 0;
  st.sweeping = true;
  if (io_->servo_tx.encode(st, frame) == proto::CodecStatus::ok) (void)sendFrame(frame);
  const auto state = static_cast<proto::FirmwareState>(last_state_);
  out.mission_complete = state == proto::FirmwareState::complete;
  out.fault = state == proto::FirmwareState::aborted;
}

std::vector<hal::CanFrame> CanAutonomy::busOrder() const {
  std::vector<hal::CanFrame> v = frames_;
  std::stable_sort(v.begin(), v.end(), [](const hal::CanFrame& a, const hal::CanFrame& b) {
    return a.timestamp_us < b.timestamp_us;
  });
  return v;
}

void CanAutonomy::ensureReplay() const {
  if (replay_) return;
  replay_ = std::make_unique<replay::Replayer>();
  exec::FwConfig cfg = replay::fwConfigForSetup(setup_);
  if (!opt_.fw_config_text.empty()) {
    exec::FwConfig parsed;
    exec::ConfigDiagnostic diag;
    if (exec::parseConfig(opt_.fw_config_text.data(), opt_.fw_config_text.size(), parsed, diag) ==
        exec::ConfigError::ok) {
      cfg = parsed;
    }
  }
  cfg.lock_memory = false;
  std::string err;
  if (!replay_->setConfig(cfg, err) && !opt_.quiet) std::cerr << "[uvp-sim] replay: " << err << "\n";
  // Bus order: by timestamp (sent frames are stamped when sent, received ones with their kernel
  // receive time, and the two sources interleave by a few microseconds in recording order).
  for (const hal::CanFrame& f : busOrder()) replay_->feed(f);
  if (!opt_.quiet) {
    const replay::ReplayStats& s = replay_->stats();
    std::cerr << "[uvp-sim] replayed " << s.frames << " recorded frames through the firmware core: " << s.ticks
              << " ticks, firmware frames identical " << s.matching_frames << "/" << s.firmware_frames
              << ", late steps " << late_steps_ << "\n";
  }
}

const Grid* CanAutonomy::labelGrid() const {
  ensureReplay();
  return replay_->configured() ? &replay_->grid() : nullptr;
}
std::vector<ViewpointMark> CanAutonomy::selectedViewpoints() const {
  ensureReplay();
  return replay_->selectedViewpoints();
}
std::vector<ViewpointMark> CanAutonomy::discardedViewpoints() const {
  ensureReplay();
  return replay_->discardedViewpoints();
}
std::vector<Vec2f> CanAutonomy::plannedPath() const {
  ensureReplay();
  return replay_->plannedPath();
}
bool CanAutonomy::riskLayer(FloatLayer& out) const {
  ensureReplay();
  return replay_->riskLayer(out);
}
std::vector<std::uint32_t> CanAutonomy::cycleTimesUs() const {
  ensureReplay();
  return replay_->tickTimesUs();
}

std::string CanAutonomy::diagnosticsJson() const {
  ensureReplay();
  const replay::ReplayStats& s = replay_->stats();
  nlohmann::json j;
  j["mode"] = "can";
  j["iface"] = opt_.iface;
  j["time_scale"] = opt_.time_scale;
  j["frames_recorded"] = frames_.size();
  j["late_steps"] = late_steps_;
  j["replay"] = {{"ticks", s.ticks},
                 {"injected", s.injected},
                 {"firmware_frames_recorded", s.firmware_frames},
                 {"firmware_frames_matching", s.matching_frames},
                 {"final_state", exec::describe(replay_->state())}};
  return j.dump();
}

bool CanAutonomy::writeBusLog(const std::string& path) const {
  hal::CandumpWriter writer;
  if (writer.open(path.c_str()) != hal::LogStatus::ok) return false;
  for (const hal::CanFrame& f : busOrder()) {
    if (writer.write(f, opt_.iface.c_str()) != hal::LogStatus::ok) return false;
  }
  writer.close();
  return true;
}

}  // namespace uvp::sim
