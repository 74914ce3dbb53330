#include "host/sim/firmware_autonomy.hpp"

#include <chrono>
#include <nlohmann/json.hpp>
#include <cmath>

#include "firmware/core/mission/explorer.hpp"
#include "firmware/exec/flight_app.hpp"
#include "firmware/support/heap_monitor.hpp"
#include "hal/candump_log.hpp"
#include "hal/clock.hpp"
#include "hal/inprocess/inprocess_bus.hpp"
#include "host/replay/firmware_view.hpp"
#include "host/replay/replay.hpp"
#include "host/sim/cli.hpp"
#include "protocols/channel.hpp"
#include "protocols/codec.hpp"

namespace uvp::sim {

namespace {
constexpr std::uint8_t kCommanderId = 1;  // the simulator plays the topside commander
constexpr std::int64_t kRepliesWaitTicks = 5;
}  // namespace

struct FirmwareAutonomy::Impl {
  hal::ManualClock clock{0};
  hal::InProcessHub hub{clock};
  hal::InProcessEndpoint* fw_bus = nullptr;
  hal::InProcessEndpoint* sim_bus = nullptr;
  Explorer explorer;
  exec::FlightApp app{explorer, *(fw_bus = hub.attach())};
  // The simulated nodes' transmit channels (each owns its E2E counter).
  proto::TxChannel<proto::NavStateMsg> nav_tx;
  proto::TxChannel<proto::SonarBeamMsg> beam_tx;
  proto::TxChannel<proto::ServoStatusMsg> servo_tx;
  proto::TxChannel<proto::MissionConfigureMsg> configure_tx;
  proto::TxChannel<proto::MissionControlMsg> control_tx;
  TimeUs last_servo_status_us = -1;
  std::uint8_t request_seq = 0;
};

FirmwareAutonomy::FirmwareAutonomy() : impl_(std::make_unique<Impl>()) {
  impl_->sim_bus = impl_->hub.attach();
  status_.reply_commander = kCommanderId;
}
FirmwareAutonomy::FirmwareAutonomy(const ExplorerTuning& tuning,
                                   std::vector<TuneSetting> overrides)
    : FirmwareAutonomy() {
  impl_->explorer.setTuning(tuning);
  tuning_overrides_ = std::move(overrides);
}
FirmwareAutonomy::~FirmwareAutonomy() = default;

bool FirmwareAutonomy::sendFromSim(const hal::CanFrame& frame) {
  hal::CanFrame stamped = frame;
  stamped.timestamp_us = impl_->clock.nowUs();
  bus_frames_.push_back(stamped);
  return impl_->sim_bus->send(frame) == hal::CanStatus::ok;
}

void FirmwareAutonomy::pumpFirmware(TimeUs now, bool measure) {
  (void)impl_->clock.sleepUntil(now);
  const std::uint64_t allocs_before = heap::threadAllocations();
  const auto t0 = std::chrono::steady_clock::now();
  impl_->app.pollBus(now);
  impl_->app.tick(now);
  const auto t1 = std::chrono::steady_clock::now();
  const std::uint64_t allocs = heap::threadAllocations() - allocs_before;
  if (measure) {
    heap_after_init_ += static_cast<std::int64_t>(allocs);
    cycle_us_.push_back(static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(t1 - t0).count()));
  }
}

void FirmwareAutonomy::drainReplies(ActuatorCommands* out) {
  hal::CanFrame f;
  for (int guard = 0; guard < 4096 && impl_->sim_bus->receive(f) == hal::CanStatus::ok; ++guard) {
    bus_frames_.push_back(f);
    (void)replay::decodeFirmwareFrame(f, out, status_);
  }
}

bool FirmwareAutonomy::start(const MissionSetup& setup, std::string& err) {
  // One mapping from the mission setup to the firmware's config, shared with uvp-replay (which
  // must rebuild exactly this firmware to reproduce the map).
  const exec::FwConfig cfg = replay::fwConfigForSetup(setup);
  if (impl_->app.init(cfg, 0) != exec::AppError::ok) {
    err = "firmware refused its configuration";
    return false;
  }
  // The operator's commands, as the topside sends them: configure, then start.
  auto command = [&](const hal::CanFrame& frame, const char* what) -> bool {
    status_.got_reply = false;
    if (!sendFromSim(frame)) {
      err = std::string("could not send the ") + what + " command";
      return false;
    }
    for (std::int64_t k = 0; k < kRepliesWaitTicks && !status_.got_reply; ++k) {
      pumpFirmware(impl_->clock.nowUs(), false);
      drainReplies(nullptr);
    }
    if (!status_.got_reply || !status_.reply_accepted) {
      err = std::string("firmware refused the ") + what + " command (reason " +
            std::to_string(status_.reply_reason) + ")";
      return false;
    }
    return true;
  };
  const proto::MissionConfigureMsg c = replay::configureCommand(setup, kCommanderId, ++impl_->request_seq);
  hal::CanFrame frame;
  if (impl_->configure_tx.encode(c, frame) != proto::CodecStatus::ok) {
    err = "mission configuration does not fit the protocol's ranges";
    return false;
  }
  if (!command(frame, "configure")) return false;
  const proto::MissionControlMsg s =
      replay::controlCommand(proto::MissionCommand::start, kCommanderId, ++impl_->request_seq);
  if (impl_->control_tx.encode(s, frame) != proto::CodecStatus::ok) {
    err = "start command does not encode";
    return false;
  }
  if (!command(frame, "start")) return false;
  heap_after_init_ = 0;
  return true;
}

void FirmwareAutonomy::step(TimeUs now, const SensorBatch& in, ActuatorCommands& out) {
  (void)impl_->clock.sleepUntil(now);
  hal::CanFrame frame;
  // Navigation samples and pings in time order, as they would appear on the bus.
  std::size_t n = 0, p = 0;
  while (n < in.nav_samples.size() || p < in.pings.size()) {
    const bool take_nav = p >= in.pings.size() ||
                          (n < in.nav_samples.size() && in.nav_samples[n].time_us <= in.pings[p].time_us);
    if (take_nav) {
      const NavState& s = in.nav_samples[n++];
      proto::NavStateMsg m;
      m.north_m = s.north_m;
      m.east_m = s.east_m;
      m.depth_m = s.depth_m;
      m.yaw_rad = s.yaw_rad;
      m.roll_rad = s.roll_rad;
      m.pitch_rad = s.pitch_rad;
      m.surge_mps = s.surge_mps;
      m.valid = true;
      m.time_of_validity_us = static_cast<std::uint64_t>(s.time_us);
      if (impl_->nav_tx.encode(m, frame) == proto::CodecStatus::ok) (void)sendFromSim(frame);
    } else {
      const PingReport& r = in.pings[p++];
      proto::SonarBeamMsg m;
      m.head_bearing_rad = r.head_bearing_rad;
      m.detected = r.detected;
      m.range_m = r.detected ? std::min(r.range_m, 65.0f) : 0.0f;
      m.intensity = r.intensity;
      m.ping_time_us = static_cast<std::uint64_t>(r.time_us);
      if (impl_->beam_tx.encode(m, frame) == proto::CodecStatus::ok) (void)sendFromSim(frame);
    }
  }
  proto::ServoStatusMsg st;
  st.head_bearing_rad = in.servo.head_bearing_rad;
  st.fault_bits = 0;
  st.sweeping = true;
  if (impl_->servo_tx.encode(st, frame) == proto::CodecStatus::ok) (void)sendFromSim(frame);

  pumpFirmware(now, true);
  drainReplies(&out);
  const auto state = static_cast<proto::FirmwareState>(status_.state);
  out.mission_complete = state == proto::FirmwareState::complete;
  out.fault = state == proto::FirmwareState::aborted;
}

const Grid* FirmwareAutonomy::labelGrid() const { return &impl_->explorer.grid(); }
std::vector<ViewpointMark> FirmwareAutonomy::selectedViewpoints() const {
  return replay::selectedViewpoints(impl_->explorer);
}
std::vector<ViewpointMark> FirmwareAutonomy::discardedViewpoints() const {
  return replay::discardedViewpoints(impl_->explorer);
}
std::vector<Vec2f> FirmwareAutonomy::plannedPath() const {
  return replay::plannedPath(impl_->explorer);
}
bool FirmwareAutonomy::plannerRiskParams(RiskParams& out) const {
  out = impl_->explorer.riskMap().params();
  return true;
}

bool FirmwareAutonomy::riskLayer(FloatLayer& out) const {
  return replay::riskLayer(impl_->explorer, out);
}

const char* FirmwareAutonomy::activity() const { return describe(impl_->explorer.activity()); }

std::string FirmwareAutonomy::diagnosticsJson() const {
  const ExplorerCounters& e = impl_->explorer.counters();
  const MapperCounters& m = impl_->explorer.mapper().counters();
  const exec::AppCounters& a = impl_->app.counters();
  nlohmann::json j;
  j["explorer"] = {{"steps", e.steps}, {"view_cycles", e.view_cycles}, {"beams_added", e.beams_added},
                   {"camera_frames", e.camera_frames}, {"targets_chosen", e.targets_chosen},
                   {"targets_reached", e.targets_reached}, {"targets_unreachable", e.targets_unreachable},
                   {"paths_flown", e.paths_flown}, {"paths_invalidated", e.paths_invalidated},
                   {"start_escapes", e.start_escapes}, {"paths_joined", e.paths_joined},
                   {"stale_plan_restarts", e.stale_plan_restarts},
                   {"turn_in_place_holds", e.turn_in_place_holds}, {"planner_errors", e.planner_errors},
                   {"fresh_returns", e.fresh_returns}, {"fresh_return_holds", e.fresh_return_holds},
                   {"fresh_return_give_ups", e.fresh_return_give_ups},
                   {"fallback_viewpoints", e.fallback_viewpoints},
                   {"wide_frontier_viewpoints", e.wide_frontier_viewpoints},
                   {"viewed_layer_skips", e.viewed_layer_skips},
                   {"viewpoints_unreachable", e.viewpoints_unreachable},
                   {"viewpoints_beyond_water", e.viewpoints_beyond_water},
                   {"face_runs", e.face_runs}, {"face_runs_refused", e.face_runs_refused},
                   {"face_flights_capped", e.face_flights_capped},
                   {"run_repeats_dropped", e.run_repeats_dropped},
                   {"face_run_resumes", e.face_run_resumes},
                   {"long_way_turns", e.long_way_turns},
                   {"face_run_extensions", e.face_run_extensions},
                   {"inspection_pass_steps", e.inspection_pass_steps},
                   {"pivot_transits", e.pivot_transits},
                   {"line_start_pivots", e.line_start_pivots},
                   {"neighbour_cut_lines", e.neighbour_cut_lines},
                   {"phase", static_cast<int>(impl_->explorer.phase())},
                   {"last_planner_error", describe(impl_->explorer.lastPlannerError())},
                   {"viewpoints_left", impl_->explorer.viewpoints().size()}};
  {
    const Explorer& x = impl_->explorer;
    const GenerateStats& g = x.viewpointStats();
    nlohmann::json discarded = nlohmann::json::object();
    for (int r = 0; r < kDiscardReasonCount; ++r) {
      discarded[describe(static_cast<DiscardReason>(r))] = g.discarded[static_cast<std::size_t>(r)];
    }
    nlohmann::json structures = nlohmann::json::array();
    for (const uvp::Structure& st : x.objects().structures()) {
      if (st.ignored) continue;
      structures.push_back({{"id", st.id}, {"cells", st.cell_count}, {"viewed", st.viewed_cells},
                            {"area_m2", st.area_m2}});
    }
    j["viewpoints"] = {{"range_candidates", g.range_candidates},
                       {"camera_candidates", g.camera_candidates},
                       {"skipped_no_structure", g.skipped_no_structure},
                       {"range_turned", g.range_turned},
                       {"flipped", g.flipped},
                       {"merged", g.merged},
                       {"camera_fallback_candidates", g.camera_fallback_candidates},
                       {"camera_fallback_kept", g.camera_fallback_kept},
                       {"camera_viewed_layer_skipped", g.camera_viewed_layer_skipped},
                       {"dropped_capacity", g.dropped_capacity},
                       {"discarded", discarded},
                       {"structures", structures}};
  }
  j["mapper"] = {{"beams_in", m.beams_in}, {"beams_integrated", m.beams_integrated},
                 {"beams_rejected", m.beams_rejected}, {"beams_outside_box", m.beams_outside_box},
                 {"beams_trace_refused", m.beams_trace_refused}, {"label_changes", m.label_changes},
                 {"camera_frames", m.camera_frames}, {"camera_cells_viewed", m.camera_cells_viewed}};
  j["exec"] = {{"ticks", a.ticks}, {"rx_frames", a.rx_frames}, {"rx_bad_crc", a.rx_bad_crc},
               {"rx_stale", a.rx_stale}, {"rx_counter_jumps", a.rx_counter_jumps},
               {"beams_received", a.beams_received}, {"beams_integrated", a.beams_integrated},
               {"beams_no_pose", a.beams_no_pose}, {"beams_bad_bearing", a.beams_bad_bearing},
               {"beams_overwritten", a.beams_overwritten}, {"safe_stop_ticks", a.safe_stop_ticks},
               {"setpoints_clamped", a.setpoints_clamped}, {"setpoints_rejected", a.setpoints_rejected},
               {"nav_timeouts", a.nav_timeouts}, {"sonar_timeouts", a.sonar_timeouts},
               {"servo_faults", a.servo_faults}, {"cmd_refused", a.cmd_refused}};
  if (!tuning_overrides_.empty()) j["tuning_overrides"] = tuningOverridesJson(tuning_overrides_);
  return j.dump(2);
}

bool FirmwareAutonomy::writeBusLog(const std::string& path) const {
  hal::CandumpWriter writer;
  if (writer.open(path.c_str()) != hal::LogStatus::ok) return false;
  for (const hal::CanFrame& f : bus_frames_) {
    if (writer.write(f, "vcan0") != hal::LogStatus::ok) return false;
  }
  writer.close();
  return true;
}

}  // namespace uvp::sim
