#include "firmware/exec/flight_app.hpp"

#include <cmath>

#include "firmware/support/heap_monitor.hpp"

namespace uvp::exec {

const char* describe(AppError e) {
  switch (e) {
    case AppError::ok: return "ok";
    case AppError::bad_config: return "invalid firmware config";
    case AppError::bad_servo_config: return "servo parameters derived from the config are invalid";
  }
  return "unknown app error";
}

namespace {
constexpr TimeUs msToUs(std::int32_t ms) { return static_cast<TimeUs>(ms) * 1000; }
}  // namespace

AppError FlightApp::init(const FwConfig& config, TimeUs now_us) {
  ConfigDiagnostic diag;
  if (validateConfig(config, diag) != ConfigError::ok) return AppError::bad_config;
  servo::ServoConfig sc;
  sc.half_sector_rad = degToRad(0.5f * config.sonar_sector_deg);
  sc.step_rad = degToRad(config.sonar_step_deg);
  sc.status_timeout_us = msToUs(config.servo_status_timeout_ms);
  sc.stall_timeout_us = msToUs(config.servo_stall_timeout_ms);
  sc.min_recommand_interval_us = msToUs(config.servo_min_recommand_interval_ms);
  sc.recommand_threshold_rad = degToRad(config.servo_recommand_threshold_deg);
  servo::ServoDriver fresh_servo;
  if (fresh_servo.configure(sc, now_us) != servo::ServoConfigError::ok) {
    return AppError::bad_servo_config;
  }
  config_ = config;
  servo_ = fresh_servo;
  fsm_ = MissionStateMachine{};
  nav_.clear();
  dropQueuedBeams();
  wire_ = Wire{};
  start_us_ = now_us;
  last_nav_rx_us_ = now_us;
  has_beam_ = false;
  last_beam_rx_us_ = now_us;
  spec_ = MissionSpec{};
  mission_configured_ = false;
  core_out_ = ExplorerOutput{};
  last_setpoints_ = OutSetpoints{};
  hold_heading_rad_ = 0.0f;
  holding_ = true;
  fault_bits_ = 0;
  nav_invalid_ = false;
  overrun_in_period_ = false;
  beams_overwritten_at_last_hb_ = 0;
  rx_overflow_at_last_hb_ = bus_.counters().rx_overflow;
  beams_rejected_at_last_hb_ = 0;
  next_heartbeat_us_ = now_us;  // first heartbeat on the first tick: "from power-up"
  last_hb_state_ = MissionState::idle;
  last_hb_faults_ = 0;
  next_telemetry_us_ = now_us;
  counters_ = AppCounters{};
  initialised_ = true;
  return AppError::ok;
}

void FlightApp::pollBus(TimeUs now_us) {
  if (!initialised_) return;
  bus_.service(now_us);
  const std::int32_t budget = config_.rx_frames_per_tick;
  std::int32_t n = 0;
  hal::CanFrame frame;
  for (; n < budget; ++n) {
    if (bus_.receive(frame) != hal::CanStatus::ok) break;
    ++counters_.rx_frames;
    Inbound in;
    const DecodeStatus ds = wire_.decode(frame, in);
    switch (ds) {
      case DecodeStatus::ok: break;
      case DecodeStatus::unknown_id: ++counters_.rx_unknown_id; continue;
      case DecodeStatus::bad_length: ++counters_.rx_bad_length; continue;
      case DecodeStatus::bad_crc: ++counters_.rx_bad_crc; continue;
      case DecodeStatus::stale_counter: ++counters_.rx_stale; continue;
      case DecodeStatus::bad_value: ++counters_.rx_bad_value; continue;
    }
    if (in.e2e == E2eVerdict::jump) ++counters_.rx_counter_jumps;
    // Kernel receive time when the backend gave one; else the time of this poll.
    route(in, frame.timestamp_us > 0 ? frame.timestamp_us : now_us);
  }
  if (n == budget) ++counters_.rx_budget_hits;
}

void FlightApp::route(const Inbound& in, TimeUs rx_time_us) {
  switch (in.kind) {
    case InKind::nav:
      // An invalid solution is not navigation: it does not refresh the timeout and is not used
      // for beams, and the flag itself stops the vehicle until a valid sample arrives.
      nav_invalid_ = !in.nav_valid;
      if (!in.nav_valid) {
        ++counters_.nav_invalid;
      } else if (nav_.push(in.nav)) {
        ++counters_.nav_accepted;
        last_nav_rx_us_ = rx_time_us;
      } else if (!nav_.empty() &&
                 nav_.newest().time_us - in.nav.time_us > msToUs(config_.nav_timeout_ms)) {
        // Time went back by more than a timeout: the navigation system restarted its clock.
        // Start the history afresh rather than refuse every sample until it catches up.
        nav_.clear();
        ++counters_.nav_resyncs;
        if (nav_.push(in.nav)) {
          ++counters_.nav_accepted;
          last_nav_rx_us_ = rx_time_us;
        } else {
          ++counters_.nav_refused;
        }
      } else {
        ++counters_.nav_refused;
      }
      break;
    case InKind::beam: {
      ++counters_.beams_received;
      has_beam_ = true;  // any beam proves the sonar alive, even one we cannot use
      if (!mission_configured_) {
        last_beam_rx_us_ = rx_time_us;  // idle: liveness is all the watchdog asks
        ++counters_.beams_idle;
        break;
      }
      if (servo_.checkBeamBearing(in.beam.head_bearing_rad, in.beam.ping_time_us) ==
          servo::BeamBearingCheck::inconsistent) {
        ++counters_.beams_bad_bearing;
        break;
      }
      Beam b;
      const NavLookup look =
          nav_.poseAt(in.beam.ping_time_us, 2 * msToUs(config_.control_period_ms), b.pose);
      if (look != NavLookup::interpolated && look != NavLookup::held_newest) {
        ++counters_.beams_no_pose;
        break;
      }
      // Only a beam the map can use feeds the sonar watchdog (EXE-35): beams that cannot be
      // posed (navigation stamped far from the sonar's time) or whose bearing contradicts the
      // head mean the map has stopped growing, and the vehicle must not drive on blind.
      last_beam_rx_us_ = rx_time_us;
      b.ping_time_us = in.beam.ping_time_us;
      b.head_bearing_rad = in.beam.head_bearing_rad;
      b.detected = in.beam.detected;
      b.range_m = in.beam.range_m;
      b.intensity = in.beam.intensity;
      (void)beams_.push(b);  // full: the oldest is overwritten; the consumer counts it
      break;
    }
    case InKind::servo_status:
      ++counters_.servo_status;
      servo_.onStatus(servo::HeadStatus{in.servo.bearing_rad, in.servo.head_faults}, rx_time_us);
      break;
    case InKind::mission_command: handleCommand(in.command); break;
    case InKind::none:
    case InKind::nav_partial:
    case InKind::own_or_other: break;
  }
}

void FlightApp::handleCommand(const InMissionCommand& cmd) {
  ++counters_.cmd_received;
  // Authentication first, in this order: a frame with a bad CRC has no trustworthy sender.
  if (cmd.e2e == E2eVerdict::bad_crc) {
    ++counters_.cmd_bad_crc;
    reply(cmd, CommandAnswer{false, RefusalReason::bad_crc});
    return;
  }
  if (cmd.malformed) {
    reply(cmd, CommandAnswer{false, RefusalReason::bad_value});
    return;
  }
  if (cmd.e2e == E2eVerdict::repeated || cmd.e2e == E2eVerdict::not_protected) {
    ++counters_.cmd_stale;
    reply(cmd, CommandAnswer{false, RefusalReason::stale_counter});
    return;
  }
  if (cmd.sender_id != config_.commander_id) {
    ++counters_.cmd_wrong_sender;
    reply(cmd, CommandAnswer{false, RefusalReason::wrong_commander});
    return;
  }
  if (cmd.command != MissionCommand::configure) {
    reply(cmd, fsm_.apply(cmd.command));
    return;
  }
  CommandAnswer a = fsm_.check(MissionCommand::configure);
  if (!a.accepted) {
    reply(cmd, a);
    return;
  }
  if (!(cmd.depth_m <= config_.max_depth_m)) {  // also refuses NaN
    reply(cmd, CommandAnswer{false, RefusalReason::bad_depth});
    return;
  }
  MissionSpec spec;
  spec.box_origin_ne = cmd.box_origin_ne;
  spec.box_size_ne = cmd.box_size_ne;
  spec.resolution_m = cmd.resolution_m;
  spec.depth_m = cmd.depth_m;
  spec.sonar.min_range_m = config_.sonar_min_range_m;
  spec.sonar.max_range_m = config_.sonar_max_range_m;
  spec.sonar.step_rad = degToRad(config_.sonar_step_deg);
  spec.sonar.sector_rad = degToRad(config_.sonar_sector_deg);
  spec.camera.side = cmd.camera_side;
  spec.camera.hfov_rad = degToRad(config_.camera_hfov_deg);
  spec.camera.min_range_m = config_.camera_min_range_m;
  spec.camera.max_range_m = config_.camera_max_range_m;
  spec.vehicle.radius_m = config_.vehicle_radius_m;
  spec.vehicle.max_speed_mps = config_.max_speed_mps;
  spec.vehicle.max_yaw_rate_rad_s = degToRad(config_.max_yaw_rate_deg_s);
  spec.seed = static_cast<std::uint32_t>(config_.seed);
  GridConfigError grid_error = GridConfigError::ok;
  const ExplorerError err = core_.configure(spec, grid_error);
  RefusalReason why = RefusalReason::none;
  switch (err) {
    case ExplorerError::ok: break;
    case ExplorerError::bad_box:
      why = (grid_error == GridConfigError::exceeds_cell_capacity ||
             grid_error == GridConfigError::exceeds_side_capacity)
                ? RefusalReason::box_too_large
                : (grid_error == GridConfigError::resolution_not_positive
                       ? RefusalReason::bad_resolution
                       : RefusalReason::bad_value);
      break;
    case ExplorerError::bad_depth: why = RefusalReason::bad_depth; break;
    case ExplorerError::bad_sonar:
    case ExplorerError::bad_camera:
    case ExplorerError::bad_vehicle:
    case ExplorerError::bad_tuning:
    case ExplorerError::not_configured: why = RefusalReason::bad_value; break;
  }
  a = fsm_.apply(MissionCommand::configure, why);
  if (a.accepted) {
    spec_ = spec;
    mission_configured_ = true;
    dropQueuedBeams();
    core_out_ = ExplorerOutput{};
    core_out_.depth_m = spec.depth_m;
    holding_ = true;
    hold_heading_rad_ = nav_.empty() ? 0.0f : nav_.newest().yaw_rad;
  }
  reply(cmd, a);
}

void FlightApp::reply(const InMissionCommand& cmd, const CommandAnswer& a) {
  if (a.accepted) {
    ++counters_.cmd_accepted;
  } else {
    ++counters_.cmd_refused;
  }
  OutCommandReply r;
  r.command = cmd.command;
  r.sender_id = cmd.sender_id;
  r.request_seq = cmd.request_seq;
  r.accepted = a.accepted;
  r.reason = a.reason;
  r.state = fsm_.state();
  sendMessage(r);
}

void FlightApp::supervise(TimeUs now_us) {
  std::uint32_t bits = 0;
  if (now_us - last_nav_rx_us_ > msToUs(config_.nav_timeout_ms)) bits |= kFaultNavTimeout;
  if (nav_invalid_) bits |= kFaultNavInvalid;
  if (now_us - last_beam_rx_us_ > msToUs(config_.sonar_timeout_ms)) bits |= kFaultSonarTimeout;
  const std::uint8_t sf = servo_.faults();
  if ((sf & (servo::kServoFaultStalled | servo::kServoFaultHeadReported)) != 0) bits |= kFaultServo;
  if ((sf & servo::kServoFaultSilent) != 0) bits |= kFaultServoTimeout;
  if ((sf & servo::kServoFaultFallback) != 0) bits |= kFaultServoFallback;
  const hal::BusState bs = bus_.state();
  if (bs == hal::BusState::down || bs == hal::BusState::closed ||
      bs == hal::BusState::bus_off) {
    bits |= kFaultBusDown;
  }
  if (overrun_in_period_) bits |= kFaultOverrun;
  if (heap::allocationsSinceInit() > 0) bits |= kFaultHeapAfterInit;
  // Capacity: beams overwritten in our queue, or frames the kernel dropped before we read them
  // (its socket buffer overflowed: a burst larger than one tick's reading). Either way data was
  // lost, and the heartbeat says so (the HAL counts the kernel's drops in rx_overflow).
  if (counters_.beams_overwritten != beams_overwritten_at_last_hb_ ||
      bus_.counters().rx_overflow != rx_overflow_at_last_hb_) {
    bits |= kFaultCapacity;
  }
  if (counters_.beams_no_pose + counters_.beams_bad_bearing != beams_rejected_at_last_hb_) {
    bits |= kFaultBeamsRejected;
  }
  const std::uint32_t newly = bits & ~fault_bits_;
  if ((newly & kFaultNavTimeout) != 0) ++counters_.nav_timeouts;
  if ((newly & kFaultSonarTimeout) != 0) ++counters_.sonar_timeouts;
  if ((newly & (kFaultServo | kFaultServoTimeout)) != 0) ++counters_.servo_faults;
  if ((newly & kFaultBusDown) != 0) ++counters_.bus_downs;
  fault_bits_ = bits;
  fsm_.onHealth((bits & kSafetyFaults) == 0);
}

void FlightApp::feedBeams() {
  // In batches (the core integrates a batch faster than the same beams one by one).
  constexpr std::int32_t kBatch = 16;
  Beam batch[kBatch];
  std::int32_t left = config_.beams_per_tick;
  while (left > 0) {  // bound: beams_per_tick / kBatch + 1 batches
    std::int32_t n = 0;
    while (n < kBatch && n < left && beams_.pop(batch[n])) ++n;
    if (n == 0) break;
    core_.addBeams(batch, static_cast<std::size_t>(n));
    counters_.beams_integrated += static_cast<std::uint32_t>(n);
    left -= n;
    if (n < kBatch) break;  // the ring is empty
  }
  counters_.beams_overwritten = static_cast<std::uint32_t>(beams_.overwrittenCount());
}

void FlightApp::dropQueuedBeams() {
  Beam b;
  for (std::size_t i = 0; i < BeamRing::capacity() && beams_.pop(b); ++i) {
  }
  counters_.beams_overwritten = static_cast<std::uint32_t>(beams_.overwrittenCount());
}

void FlightApp::computeSetpoints(TimeUs now_us) {
  (void)now_us;
  OutSetpoints sp;
  sp.depth_m = spec_.depth_m;  // always the mission depth
  bool drive = fsm_.driving();
  if (drive) {
    const ExplorerOutput& o = core_out_;
    const bool finite = isFinite(o.surge_mps) && isFinite(o.heading_rad) && isFinite(o.depth_m);
    GridGeometry geo;
    const bool geo_ok = GridGeometry::make(spec_.box_origin_ne, spec_.box_size_ne,
                                           spec_.resolution_m, geo) == GridConfigError::ok;
    const bool target_ok = !o.has_target || (geo_ok && geo.contains(o.target_ne));
    if (!finite || !target_ok) {
      ++counters_.setpoints_rejected;
      drive = false;
    } else {
      const float vmax = config_.max_speed_mps < spec_.vehicle.max_speed_mps
                             ? config_.max_speed_mps
                             : spec_.vehicle.max_speed_mps;
      float v = o.surge_mps;
      if (v < 0.0f) v = 0.0f;  // the planner never reverses
      if (v > vmax) v = vmax;
      if (v != o.surge_mps || std::fabs(o.depth_m - spec_.depth_m) > 1e-3f) {
        ++counters_.setpoints_clamped;
      }
      sp.surge_mps = v;
      sp.heading_rad = wrapPi(o.heading_rad);
      holding_ = false;
    }
  }
  if (!drive) {
    // Safe stop / not driving: zero surge, hold the heading we had, stay at mission depth.
    if (!holding_) {
      hold_heading_rad_ = nav_.empty() ? last_setpoints_.heading_rad : nav_.newest().yaw_rad;
      holding_ = true;
    }
    sp.surge_mps = 0.0f;
    sp.heading_rad = hold_heading_rad_;
    if (fsm_.state() == MissionState::fault) ++counters_.safe_stop_ticks;
  }
  last_setpoints_ = sp;
}

void FlightApp::tick(TimeUs now_us) {
  if (!initialised_) return;
  ++counters_.ticks;
  // Servo first: its fault state feeds the supervisor of this very tick.
  servo::SectorCommand sector;
  const bool servo_due = servo_.update(now_us, sector);
  supervise(now_us);
  if (mission_configured_) feedBeams();
  if (fsm_.driving()) {
    core_.step(now_us, nav_.newest(), static_cast<std::uint32_t>(config_.planner_iterations_per_tick),
               core_out_);
    servo_.setDesiredCentre(core_out_.sonar_sector_centre_rad);
    if (core_out_.phase == ExplorerPhase::complete) fsm_.onComplete();
  }
  computeSetpoints(now_us);

  if (mission_configured_) {
    sendMessage(last_setpoints_);
    ++counters_.setpoints_sent;
  }
  if (servo_due) {
    OutServoCommand c;
    c.left_rad = sector.left_rad;
    c.right_rad = sector.right_rad;
    c.step_rad = sector.step_rad;
    sendMessage(c);
    ++counters_.servo_commands;
  }
  publish(now_us);
}

void FlightApp::publish(TimeUs now_us) {
  // Besides its period, a heartbeat goes out at once when the state or a safety fault bit
  // changes, so that the commander sees a safe stop in the tick it happens.
  const bool changed = fsm_.state() != last_hb_state_ ||
                       ((fault_bits_ ^ last_hb_faults_) & kSafetyFaults) != 0;
  if (now_us >= next_heartbeat_us_ || changed) {
    OutHeartbeat hb;
    hb.state = fsm_.state();
    hb.fault_bits = fault_bits_;
    const TimeUs up_ms = (now_us - start_us_) / 1000;
    hb.uptime_ms = static_cast<std::uint32_t>(up_ms > 0 ? up_ms : 0);
    hb.rx_frames = counters_.rx_frames;
    hb.rx_rejected = counters_.rx_unknown_id + counters_.rx_bad_length + counters_.rx_bad_crc +
                     counters_.rx_stale + counters_.rx_bad_value;
    hb.cmd_refused = counters_.cmd_refused;
    hb.overruns = counters_.overruns;
    const hal::CanCounters& bc = bus_.counters();
    hb.bus_errors = bc.error_frames + bc.bus_down_events + bc.tx_errors + counters_.tx_failed;
    hb.tx_failed = counters_.tx_failed + counters_.tx_encode_failed;
    const std::uint64_t heap_after = heap::allocationsSinceInit();
    hb.heap_after_init =
        heap_after > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<std::uint32_t>(heap_after);
    sendMessage(hb);
    ++counters_.heartbeats;
    last_hb_state_ = hb.state;
    last_hb_faults_ = hb.fault_bits;
    overrun_in_period_ = false;
    beams_overwritten_at_last_hb_ = counters_.beams_overwritten;
    rx_overflow_at_last_hb_ = bus_.counters().rx_overflow;
    beams_rejected_at_last_hb_ = counters_.beams_no_pose + counters_.beams_bad_bearing;
    const TimeUs period = msToUs(config_.heartbeat_period_ms);
    if (now_us >= next_heartbeat_us_) next_heartbeat_us_ += period;  // an event keeps the phase
    if (next_heartbeat_us_ <= now_us) next_heartbeat_us_ = now_us + period;  // after a stall
  }
  if (mission_configured_ && now_us >= next_telemetry_us_) {
    OutTelemetry t;
    t.has_target = core_out_.has_target;
    t.target_ne = core_out_.target_ne;
    t.structures_total = core_out_.structures_total;
    t.structures_done = core_out_.structures_done;
    t.viewpoints_left = core_out_.viewpoints_left;
    if (fsm_.state() == MissionState::complete) {
      t.progress = 1.0f;
    } else if (t.structures_total > 0) {
      t.progress = static_cast<float>(t.structures_done) / static_cast<float>(t.structures_total);
    }
    sendMessage(t);
    ++counters_.telemetry;
    const TimeUs period = msToUs(config_.telemetry_period_ms);
    next_telemetry_us_ += period;
    if (next_telemetry_us_ <= now_us) next_telemetry_us_ = now_us + period;
  }
}

bool FlightApp::sendFrame(const hal::CanFrame& f) {
  const hal::CanStatus st = bus_.send(f);
  // queued: the backend retries it; it counts as sent from the executive's point of view.
  if (st == hal::CanStatus::ok || st == hal::CanStatus::queued) {
    ++counters_.tx_frames;
    return true;
  }
  ++counters_.tx_failed;
  return false;
}

template <typename M>
void FlightApp::sendMessage(const M& m) {
  hal::CanFrame f;
  if (!wire_.encode(m, f)) {
    ++counters_.tx_encode_failed;
    return;
  }
  (void)sendFrame(f);  // a refusal is counted in sendFrame; the next period sends afresh
}

}  // namespace uvp::exec
