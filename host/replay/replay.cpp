#include "host/replay/replay.hpp"

#include "host/replay/firmware_view.hpp"

#include <chrono>
#include <cstring>
#include <sstream>

#include "firmware/core/mission/explorer.hpp"
#include "firmware/exec/flight_app.hpp"
#include "hal/candump_log.hpp"
#include "hal/clock.hpp"
#include "hal/inprocess/inprocess_bus.hpp"
#include "protocols/codec.hpp"

namespace uvp::replay {

exec::FwConfig fwConfigForSetup(const sim::MissionSetup& setup) {
  // The one mapping from a mission setup to the firmware config: FirmwareAutonomy (the
  // in-process simulator) uses it too, so a replay rebuilds exactly the firmware that flew.
  exec::FwConfig cfg;
  cfg.commander_id = 1;  // the simulator plays topside commander 1
  cfg.lock_memory = false;
  cfg.max_speed_mps = setup.vehicle.max_speed_mps;
  cfg.max_yaw_rate_deg_s = radToDeg(setup.vehicle.max_yaw_rate_rad_s);
  cfg.vehicle_radius_m = setup.vehicle.radius_m;
  cfg.sonar_min_range_m = setup.sonar.min_range_m;
  cfg.sonar_max_range_m = setup.sonar.max_range_m;
  cfg.sonar_step_deg = radToDeg(setup.sonar.step_rad);
  cfg.sonar_sector_deg = radToDeg(setup.sonar.sector_rad);
  cfg.camera_hfov_deg = radToDeg(setup.camera.hfov_rad);
  cfg.camera_min_range_m = setup.camera.min_range_m;
  cfg.camera_max_range_m = setup.camera.max_range_m;
  cfg.seed = static_cast<std::int32_t>(setup.seed & 0x7fffffff);
  return cfg;
}

std::string formatFwConfig(const exec::FwConfig& c) {
  std::ostringstream o;
  o.precision(9);  // floats round-trip exactly through the decimal text
  o << "# uvp-fw configuration (key = value), written by uvp-sim for replay and --can runs\n";
  auto b = [](bool v) { return v ? "true" : "false"; };
  o << "commander_id = " << c.commander_id << "\n"
    << "control_period_ms = " << c.control_period_ms << "\n"
    << "nav_timeout_ms = " << c.nav_timeout_ms << "\n"
    << "sonar_timeout_ms = " << c.sonar_timeout_ms << "\n"
    << "servo_status_timeout_ms = " << c.servo_status_timeout_ms << "\n"
    << "servo_stall_timeout_ms = " << c.servo_stall_timeout_ms << "\n"
    << "servo_min_recommand_interval_ms = " << c.servo_min_recommand_interval_ms << "\n"
    << "servo_recommand_threshold_deg = " << std::fixed << c.servo_recommand_threshold_deg << "\n"
    << std::defaultfloat
    << "planner_iterations_per_tick = " << c.planner_iterations_per_tick << "\n"
    << "rx_frames_per_tick = " << c.rx_frames_per_tick << "\n"
    << "beams_per_tick = " << c.beams_per_tick << "\n"
    << "heartbeat_period_ms = " << c.heartbeat_period_ms << "\n"
    << "telemetry_period_ms = " << c.telemetry_period_ms << "\n"
    << "rt_priority = " << c.rt_priority << "\n"
    << "lock_memory = " << b(c.lock_memory) << "\n"
    << std::fixed
    << "max_speed_mps = " << c.max_speed_mps << "\n"
    << "max_yaw_rate_deg_s = " << c.max_yaw_rate_deg_s << "\n"
    << "vehicle_radius_m = " << c.vehicle_radius_m << "\n"
    << "max_depth_m = " << c.max_depth_m << "\n"
    << "sonar_min_range_m = " << c.sonar_min_range_m << "\n"
    << "sonar_max_range_m = " << c.sonar_max_range_m << "\n"
    << "sonar_step_deg = " << c.sonar_step_deg << "\n"
    << "sonar_sector_deg = " << c.sonar_sector_deg << "\n"
    << "camera_hfov_deg = " << c.camera_hfov_deg << "\n"
    << "camera_min_range_m = " << c.camera_min_range_m << "\n"
    << "camera_max_range_m = " << c.camera_max_range_m << "\n"
    << std::defaultfloat
    << "seed = " << c.seed << "\n";
  return o.str();
}

struct Replayer::Impl {
  hal::ManualClock clock{0};
  hal::InProcessHub hub{clock};
  hal::InProcessEndpoint* fw_bus = hub.attach();
  hal::InProcessEndpoint* log_bus = hub.attach();  // injects the log, hears the firmware
  Explorer explorer;
  exec::FlightApp app{explorer, *fw_bus};
  exec::FwConfig cfg{};
};

Replayer::Replayer() : impl_(std::make_unique<Impl>()) {}
Replayer::~Replayer() = default;

bool Replayer::setConfig(const exec::FwConfig& cfg, std::string& err) {
  exec::ConfigDiagnostic diag;
  if (exec::validateConfig(cfg, diag) != exec::ConfigError::ok) {
    char msg[160];
    err = std::string("firmware configuration refused: ") + exec::formatDiagnostic(diag, msg, sizeof msg);
    return false;
  }
  impl_->cfg = cfg;
  have_config_ = true;
  return true;
}

void Replayer::drainReplayed() {
  hal::CanFrame f;
  for (int guard = 0; guard < 4096 && impl_->log_bus->receive(f) == hal::CanStatus::ok; ++guard) {
    replayed_.push_back(f);
    ++stats_.replayed_frames;
  }
  matchStreams();
}

void Replayer::tickAt(std::int64_t t_us) {
  impl_->clock.set(t_us);
  const std::int64_t now = impl_->clock.nowUs();
  const auto w0 = std::chrono::steady_clock::now();
  impl_->app.pollBus(now);
  impl_->app.tick(now);
  const auto w1 = std::chrono::steady_clock::now();
  tick_us_.push_back(static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(w1 - w0).count()));
  ++stats_.ticks;
  have_tick_ = true;
  last_tick_us_ = now;
  tick_open_ = true;
  drainReplayed();
}

void Replayer::compareRecorded(const hal::CanFrame& frame, std::size_t msg_index) {
  // Both streams are compared in order, whatever frame of them comes first: the recorded reply
  // to a command precedes the Setpoints frame that marks its tick.
  ++stats_.recorded_by_msg[msg_index];
  recorded_.push_back(frame);
  matchStreams();
}

void Replayer::matchStreams() {
  while (recorded_head_ < recorded_.size() && replayed_head_ < replayed_.size()) {
    const hal::CanFrame& a = recorded_[recorded_head_++];
    const hal::CanFrame& r = replayed_[replayed_head_++];
    const bool same = r.id == a.id && r.extended == a.extended && r.fd == a.fd && r.len == a.len &&
                      std::memcmp(r.data.data(), a.data.data(), a.len) == 0;
    if (same) {
      ++stats_.matching_frames;
      const std::size_t idx = proto::findMessage(a.id, a.extended);
      if (idx < proto::kMessageCount) ++stats_.matching_by_msg[idx];
    } else if (!stats_.diverged) {
      stats_.diverged = true;
      stats_.first_mismatch_us = a.timestamp_us;
      stats_.first_mismatch_id = a.id;
    }
  }
  if (recorded_head_ == recorded_.size()) {
    recorded_.clear();
    recorded_head_ = 0;
  }
  if (replayed_head_ == replayed_.size()) {
    replayed_.clear();
    replayed_head_ = 0;
  }
}

void Replayer::feed(const hal::CanFrame& frame) {
  if (!have_config_) {
    std::string ignored;
    (void)setConfig(exec::FwConfig{}, ignored);  // defaults always validate
  }
  ++stats_.frames;
  std::int64_t t = frame.timestamp_us;
  if (!started_) {
    // Power-up at the first recorded frame (the simulator's logs start at 0).
    impl_->clock.set(t);  // starts at 0; recorded times are >= 0
    if (impl_->app.init(impl_->cfg, t) != exec::AppError::ok) return;
    started_ = true;
    stats_.first_us = t;
    last_frame_us_ = t;
  }
  if (t < last_frame_us_) {
    ++stats_.time_went_back;
    t = last_frame_us_;  // the manual clock never goes back
  }
  last_frame_us_ = t;
  stats_.last_us = t;

  const std::size_t idx = proto::findMessage(frame.id, frame.extended);
  const bool from_fw = idx < proto::kMessageCount && proto::kMessages[idx].sender == proto::Node::fw;
  if (!from_fw) {
    if (idx >= proto::kMessageCount) ++stats_.unknown_ids;
    if (idx == static_cast<std::size_t>(proto::MessageIndex::NavState)) {
      proto::NavStateMsg m;
      if (proto::decode(frame, m) == proto::CodecStatus::ok && m.valid) {
        NavState s;
        s.time_us = static_cast<TimeUs>(m.time_of_validity_us);
        s.north_m = m.north_m;
        s.east_m = m.east_m;
        s.depth_m = m.depth_m;
        s.yaw_rad = m.yaw_rad;
        s.roll_rad = m.roll_rad;
        s.pitch_rad = m.pitch_rad;
        s.surge_mps = m.surge_mps;
        nav_track_.push_back(s);
      }
    }
    impl_->clock.set(t);  // the hub stamps the frame with its recorded time
    hal::CanFrame f = frame;
    if (impl_->log_bus->send(f) == hal::CanStatus::ok) {
      ++stats_.injected;
    } else {
      ++stats_.inject_refused;
    }
    return;
  }

  ++stats_.firmware_frames;
  const bool is_setpoints = idx == static_cast<std::size_t>(proto::MessageIndex::Setpoints);
  if (is_setpoints) {
    // One Setpoints frame per tick once configured: it belongs to the open tick if one ran
    // since the previous Setpoints frame, else it marks a tick of its own.
    if (!tick_open_) tickAt(t);
    tick_open_ = false;
    seen_setpoints_ = true;
  } else if (!seen_setpoints_ && (!have_tick_ || t > last_tick_us_)) {
    // Not configured yet: ticks show only through heartbeats and replies.
    tickAt(t);
  }
  compareRecorded(frame, idx);
}

bool Replayer::replayFile(const std::string& path, std::string& err) {
  hal::CandumpReader reader;
  if (reader.open(path.c_str()) != hal::LogStatus::ok) {
    err = path + ": cannot open";
    return false;
  }
  hal::CanFrame f;
  char iface[hal::kCandumpMaxIface];
  for (std::uint64_t guard = 0; guard < (1ull << 40); ++guard) {
    const hal::LogStatus s = reader.next(f, iface, sizeof iface);
    if (s == hal::LogStatus::end) break;
    ++stats_.lines;
    if (s != hal::LogStatus::ok) {
      ++stats_.bad_lines;
      if (stats_.first_bad_line == 0) stats_.first_bad_line = reader.lineNumber();
      if (s == hal::LogStatus::io_error) break;
      continue;
    }
    feed(f);
  }
  return true;
}

exec::MissionState Replayer::state() const { return impl_->app.state(); }
bool Replayer::configured() const { return impl_->explorer.grid().configured(); }
const Grid& Replayer::grid() const { return impl_->explorer.grid(); }
std::uint32_t Replayer::cameraFrames() const {
  return static_cast<std::uint32_t>(impl_->explorer.counters().camera_frames);
}

std::vector<sim::ViewpointMark> Replayer::selectedViewpoints() const {
  return replay::selectedViewpoints(impl_->explorer);
}
std::vector<sim::ViewpointMark> Replayer::discardedViewpoints() const {
  return replay::discardedViewpoints(impl_->explorer);
}
std::vector<Vec2f> Replayer::plannedPath() const { return replay::plannedPath(impl_->explorer); }
bool Replayer::riskLayer(sim::FloatLayer& out) const {
  return replay::riskLayer(impl_->explorer, out);
}

const RiskParams& Replayer::plannerRiskParams() const { return impl_->explorer.riskMap().params(); }

}  // namespace uvp::replay
