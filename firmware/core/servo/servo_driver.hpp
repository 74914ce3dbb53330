// Sonar-head servo driver: turns the view planner's sector choice into sector commands for a
// mechanically scanned head, follows the head's position feedback, and detects a stalled or a
// silent head (then falls back to the forward sector with a fault bit, and recovers by itself).
//
// The head sweeps back and forth between the commanded limits by itself, one ping per step (the
// lead's decision, see protocols/). So the driver does not step the head: it decides WHICH sector
// to command and WHEN to (re-)send it, and it watches the status the head reports.
//
// Pure logic: no I/O, no clock (time is passed in), no allocation. Every function is O(1).
// Angles are bearings relative to the bow, clockwise positive, wrapped to [-pi, pi).
// Thread-safety: not thread-safe; the executive's control thread owns it.
#pragma once

#include <cstdint>

#include "firmware/core/common/geometry.hpp"

namespace uvp::servo {

// Fault bits of the driver (a bit set = the condition holds now).
enum ServoFaultBits : std::uint8_t {
  kServoFaultSilent = 1u << 0,      // no status within status_timeout_us
  kServoFaultStalled = 1u << 1,     // bearing did not change for stall_timeout_us while sweeping
  kServoFaultHeadReported = 1u << 2,  // the head itself reported a fault in its status
  kServoFaultFallback = 1u << 3,    // the forward sector is commanded instead of the planner's
};

struct ServoConfig {
  float half_sector_rad = degToRad(60.0f);    // half of the 120 deg sweep
  float max_centre_offset_rad = degToRad(60.0f);  // planner centre is clamped to +- this
  float step_rad = degToRad(1.8f);            // head step between pings
  // Rate limit: a new centre is sent only when it differs from the commanded one by at least
  // this much AND min_recommand_interval_us has passed since the commanded centre last changed. Why: every new
  // sector makes the head turn around, and a planner that jitters by a degree would otherwise
  // keep the head from ever completing a sweep.
  float recommand_threshold_rad = degToRad(10.0f);
  TimeUs min_recommand_interval_us = 2000000;
  // The current command is repeated at this period (lost frames, head power-cycled).
  TimeUs refresh_period_us = 1000000;
  TimeUs status_timeout_us = 500000;   // silent head after this long without status
  TimeUs stall_timeout_us = 1500000;   // stalled head after this long without motion
  float stall_epsilon_rad = degToRad(0.5f);   // smaller changes do not count as motion
  TimeUs recovery_hold_us = 1000000;   // healthy for this long before leaving the fallback
  // Beam cross-check: a beam bearing must lie within tolerance + max_head_rate * |dt| of the
  // last reported status bearing (dt = ping time - status time). No check against the commanded
  // sector: while the head turns toward a new sector its pings are real, just outside it.
  float bearing_tolerance_rad = degToRad(5.0f);
  float max_head_rate_rad_s = degToRad(120.0f);
};

enum class ServoConfigError : std::uint8_t {
  ok = 0,
  bad_sector,      // half sector not in (0, pi] or not finite
  bad_offset,      // max centre offset not in [0, pi] or not finite
  bad_step,        // step not in (0, half sector]
  bad_threshold,   // recommand threshold / stall epsilon / tolerance negative or not finite
  bad_timing,      // a period or timeout <= 0, or stall timeout not above the status timeout
  bad_rate,        // max head rate not > 0
};
const char* describe(ServoConfigError e);

// What the head must do: sweep between two bearings (left < right, relative to the bow).
struct SectorCommand {
  float left_rad = 0.0f;
  float right_rad = 0.0f;
  float step_rad = 0.0f;
};

// What the head reported (decoded servo status).
struct HeadStatus {
  float bearing_rad = 0.0f;     // bearing reached, relative to the bow
  std::uint8_t head_faults = 0; // the head's own fault bits (0 = healthy)
};

// Verdict on one beam's bearing.
enum class BeamBearingCheck : std::uint8_t {
  consistent = 0,   // agrees with the status and the commanded sector
  unchecked,        // no fresh status to compare with: accepted on the beam frame's word
  inconsistent,     // disagrees: the caller drops the beam (a wrong bearing corrupts the map)
};

struct ServoCounters {
  std::uint32_t commands_sent = 0;      // update() returned true
  std::uint32_t commands_suppressed = 0;  // centre changed but the rate limit held it back
  std::uint32_t status_received = 0;
  std::uint32_t status_rejected = 0;    // non-finite bearing
  std::uint32_t silent_events = 0;      // transitions into "silent"
  std::uint32_t stall_events = 0;       // transitions into "stalled"
  std::uint32_t head_fault_events = 0;  // transitions into "head reported fault"
  std::uint32_t recoveries = 0;         // fallback left
  std::uint32_t beams_consistent = 0;
  std::uint32_t beams_unchecked = 0;
  std::uint32_t beams_inconsistent = 0;
};

class ServoDriver {
 public:
  // Adopts a configuration and resets all state (head considered silent until its first status,
  // once status_timeout_us has passed since `now_us`). Refuses a bad one (state unchanged). O(1).
  ServoConfigError configure(const ServoConfig& config, TimeUs now_us);

  // The planner's wish: sector centre relative to the bow; clamped to +-max_centre_offset_rad.
  // A non-finite value is ignored. O(1), cannot fail.
  void setDesiredCentre(float centre_rad);

  // A servo status arrived at `rx_time_us`. Non-finite bearings are counted and ignored. O(1).
  void onStatus(const HeadStatus& status, TimeUs rx_time_us);

  // Periodic step: updates the fault state at `now_us` and decides whether a command is due.
  // Returns true and fills `out` when the caller must send `out` now; false otherwise.
  // O(1), cannot fail.
  bool update(TimeUs now_us, SectorCommand& out);

  // Cross-checks the bearing a beam frame carries (ping at `ping_time_us`) against the latest
  // status and the commanded sector; counts the verdict. O(1).
  BeamBearingCheck checkBeamBearing(float beam_bearing_rad, TimeUs ping_time_us);

  std::uint8_t faults() const { return faults_; }
  // True while no fault bit is set: the head follows the planner's sector.
  bool healthy() const { return faults_ == 0; }
  bool configured() const { return configured_; }
  float commandedCentreRad() const { return commanded_centre_rad_; }
  float desiredCentreRad() const { return desired_centre_rad_; }
  float lastBearingRad() const { return last_bearing_rad_; }
  bool hasStatus() const { return has_status_; }
  const ServoCounters& counters() const { return counters_; }
  const SectorCommand& lastCommand() const { return last_command_; }

 private:
  void updateFaults(TimeUs now_us);
  SectorCommand sectorAround(float centre_rad) const;

  ServoConfig config_{};
  bool configured_ = false;
  TimeUs configured_at_us_ = 0;

  float desired_centre_rad_ = 0.0f;
  float commanded_centre_rad_ = 0.0f;
  bool command_sent_ = false;
  bool commanded_fallback_ = false;
  TimeUs last_command_us_ = 0;
  TimeUs last_centre_change_us_ = 0;
  SectorCommand last_command_{};

  bool has_status_ = false;
  TimeUs last_status_us_ = 0;
  float last_bearing_rad_ = 0.0f;
  std::uint8_t last_head_faults_ = 0;
  float motion_ref_rad_ = 0.0f;   // bearing at the last detected motion
  TimeUs last_motion_us_ = 0;     // when the bearing last moved by more than stall_epsilon

  std::uint8_t faults_ = 0;
  TimeUs healthy_since_us_ = 0;   // start of the current run without any raw fault
  ServoCounters counters_{};
};

}  // namespace uvp::servo
