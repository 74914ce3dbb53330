#include "firmware/core/servo/servo_driver.hpp"

#include <cmath>
#include <limits>

namespace uvp::servo {

const char* describe(ServoConfigError e) {
  switch (e) {
    case ServoConfigError::ok: return "ok";
    case ServoConfigError::bad_sector: return "half sector must be finite and in (0, pi]";
    case ServoConfigError::bad_offset: return "max centre offset must be finite and in [0, pi]";
    case ServoConfigError::bad_step: return "step must be in (0, half sector]";
    case ServoConfigError::bad_threshold:
      return "recommand threshold, stall epsilon and bearing tolerance must be finite and >= 0";
    case ServoConfigError::bad_timing:
      return "periods and timeouts must be > 0 and the stall timeout above the status timeout";
    case ServoConfigError::bad_rate: return "max head rate must be finite and > 0";
  }
  return "unknown servo config error";
}

namespace {
bool finiteNonNegative(float v) { return std::isfinite(v) && v >= 0.0f; }
}  // namespace

ServoConfigError ServoDriver::configure(const ServoConfig& c, TimeUs now_us) {
  if (!std::isfinite(c.half_sector_rad) || c.half_sector_rad <= 0.0f || c.half_sector_rad > kPi) {
    return ServoConfigError::bad_sector;
  }
  if (!std::isfinite(c.max_centre_offset_rad) || c.max_centre_offset_rad < 0.0f ||
      c.max_centre_offset_rad > kPi) {
    return ServoConfigError::bad_offset;
  }
  if (!std::isfinite(c.step_rad) || c.step_rad <= 0.0f || c.step_rad > c.half_sector_rad) {
    return ServoConfigError::bad_step;
  }
  if (!finiteNonNegative(c.recommand_threshold_rad) || !finiteNonNegative(c.stall_epsilon_rad) ||
      !finiteNonNegative(c.bearing_tolerance_rad)) {
    return ServoConfigError::bad_threshold;
  }
  if (c.min_recommand_interval_us <= 0 || c.refresh_period_us <= 0 || c.status_timeout_us <= 0 ||
      c.recovery_hold_us <= 0 || c.stall_timeout_us <= c.status_timeout_us) {
    return ServoConfigError::bad_timing;
  }
  if (!std::isfinite(c.max_head_rate_rad_s) || c.max_head_rate_rad_s <= 0.0f) {
    return ServoConfigError::bad_rate;
  }
  *this = ServoDriver{};
  config_ = c;
  configured_ = true;
  configured_at_us_ = now_us;
  last_motion_us_ = now_us;
  healthy_since_us_ = now_us;
  // Until the head has spoken it is not known to work: start in the fallback (forward sector).
  faults_ = kServoFaultFallback;
  return ServoConfigError::ok;
}

void ServoDriver::setDesiredCentre(float centre_rad) {
  if (!std::isfinite(centre_rad)) return;
  const float m = config_.max_centre_offset_rad;
  const float c = wrapPi(centre_rad);
  desired_centre_rad_ = c < -m ? -m : (c > m ? m : c);
}

void ServoDriver::onStatus(const HeadStatus& status, TimeUs rx_time_us) {
  if (!std::isfinite(status.bearing_rad)) {
    ++counters_.status_rejected;
    return;
  }
  ++counters_.status_received;
  const float bearing = wrapPi(status.bearing_rad);
  if (!has_status_) {
    motion_ref_rad_ = bearing;
    last_motion_us_ = rx_time_us;
  } else if (std::fabs(wrapPi(bearing - motion_ref_rad_)) > config_.stall_epsilon_rad) {
    motion_ref_rad_ = bearing;
    last_motion_us_ = rx_time_us;
  }
  has_status_ = true;
  last_status_us_ = rx_time_us;
  last_bearing_rad_ = bearing;
  last_head_faults_ = status.head_faults;
}

void ServoDriver::updateFaults(TimeUs now_us) {
  std::uint8_t raw = 0;
  const TimeUs since_status = has_status_ ? now_us - last_status_us_ : now_us - configured_at_us_;
  const bool silent = since_status > config_.status_timeout_us;
  if (silent) raw |= kServoFaultSilent;
  // Stall: the head should always be sweeping once commanded (step > 0, sector > 0). A silent
  // head is reported as silent, not stalled: we do not know where it is.
  if (!silent && has_status_ && command_sent_ && now_us - last_motion_us_ > config_.stall_timeout_us) {
    raw |= kServoFaultStalled;
  }
  if (!silent && has_status_ && last_head_faults_ != 0) raw |= kServoFaultHeadReported;

  const std::uint8_t newly = static_cast<std::uint8_t>(raw & ~faults_);
  if ((newly & kServoFaultSilent) != 0) ++counters_.silent_events;
  if ((newly & kServoFaultStalled) != 0) ++counters_.stall_events;
  if ((newly & kServoFaultHeadReported) != 0) ++counters_.head_fault_events;

  bool fallback = (faults_ & kServoFaultFallback) != 0;
  if (raw != 0) {
    fallback = true;
    healthy_since_us_ = now_us;
  } else if (fallback && now_us - healthy_since_us_ >= config_.recovery_hold_us) {
    fallback = false;
    ++counters_.recoveries;
  }
  faults_ = static_cast<std::uint8_t>(raw | (fallback ? kServoFaultFallback : 0));
}

SectorCommand ServoDriver::sectorAround(float centre_rad) const {
  SectorCommand cmd;
  cmd.left_rad = centre_rad - config_.half_sector_rad;
  cmd.right_rad = centre_rad + config_.half_sector_rad;
  cmd.step_rad = config_.step_rad;
  return cmd;
}

bool ServoDriver::update(TimeUs now_us, SectorCommand& out) {
  if (!configured_) return false;
  updateFaults(now_us);
  const bool fallback = (faults_ & kServoFaultFallback) != 0;
  const float target = fallback ? 0.0f : desired_centre_rad_;
  const TimeUs since_cmd = now_us - last_command_us_;

  bool send = false;
  float centre = commanded_centre_rad_;
  if (!command_sent_ || fallback != commanded_fallback_) {
    // First command, or entering/leaving the fallback: no rate limit, safety first.
    send = true;
    centre = target;
  } else if (std::fabs(target - commanded_centre_rad_) >= config_.recommand_threshold_rad) {
    // The interval runs from the last CENTRE change, not the last refresh, else a refresh
    // period shorter than the interval would hold every change back for ever.
    if (now_us - last_centre_change_us_ >= config_.min_recommand_interval_us) {
      send = true;
      centre = target;
    } else {
      ++counters_.commands_suppressed;
    }
  }
  if (!send && since_cmd >= config_.refresh_period_us) {
    send = true;  // repeat the current command
  }
  if (!send) return false;

  if (!command_sent_ || centre != commanded_centre_rad_) last_centre_change_us_ = now_us;
  commanded_centre_rad_ = centre;
  commanded_fallback_ = fallback;
  command_sent_ = true;
  last_command_us_ = now_us;
  last_command_ = sectorAround(centre);
  out = last_command_;
  ++counters_.commands_sent;
  return true;
}

BeamBearingCheck ServoDriver::checkBeamBearing(float beam_bearing_rad, TimeUs ping_time_us) {
  if (!std::isfinite(beam_bearing_rad)) {
    ++counters_.beams_inconsistent;
    return BeamBearingCheck::inconsistent;
  }
  // |ping - status| for any pair of times: a difference that does not fit is older than any
  // timeout (fuzz_executive reached this with a ping time of -2^63 before the wire refused it).
  TimeUs age_us = 0;
  const bool overflow = __builtin_sub_overflow(ping_time_us, last_status_us_, &age_us);
  const TimeUs abs_age_us = overflow || age_us == std::numeric_limits<TimeUs>::min()
                                ? std::numeric_limits<TimeUs>::max()
                                : (age_us < 0 ? -age_us : age_us);
  if (!has_status_ || abs_age_us > config_.status_timeout_us) {
    ++counters_.beams_unchecked;
    return BeamBearingCheck::unchecked;
  }
  const float allowed =
      config_.bearing_tolerance_rad +
      config_.max_head_rate_rad_s * (static_cast<float>(abs_age_us) * 1e-6f);
  if (std::fabs(wrapPi(beam_bearing_rad - last_bearing_rad_)) > allowed) {
    ++counters_.beams_inconsistent;
    return BeamBearingCheck::inconsistent;
  }
  ++counters_.beams_consistent;
  return BeamBearingCheck::consistent;
}

}  // namespace uvp::servo
