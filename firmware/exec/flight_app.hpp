// FlightApp: the executive of uvp-fw. Wires the mission core to the CAN bus, owns the mission
// state machine and the supervisor, and bounds everything it sends.
//
// Per control tick the caller (uvp-fw's loop, the self-check, tests, the simulator) calls
//   pollBus(now)  - reads at most rx_frames_per_tick frames (non-blocking), decodes them with E2E
//                   checks and routes them: navigation -> history + mailbox, sonar beams -> a
//                   bounded beam queue (pose at the ping from the history), servo status -> the
//                   servo driver, mission commands -> authentication -> state machine -> reply;
//   tick(now)     - supervisor (timeouts, servo, bus), state machine, at most beams_per_tick
//                   beams into the core, one core step of at most planner_iterations_per_tick
//                   RRT* iterations while exploring, bounded setpoints every tick, servo commands
//                   when due, heartbeat (from power-up, at its period and at once on a change
//                   of state or safety fault bits) and telemetry at their periods.
// Safe stop: while navigation or sonar is silent past its timeout, the servo is faulty or the bus
// is down, the setpoints are zero surge, held heading and the mission depth, and a fault bit is
// set, starting with the first tick at which the condition is seen (one tick after the timeout
// at most). When all are healthy again, exploration resumes by itself.
//
// Memory: everything is inside the object (make it static); init() is the only set-up step and
// nothing allocates afterwards. Not thread-safe: one thread calls pollBus() and tick().
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/core/map/beam_ring.hpp"
#include "firmware/core/mission/explorer.hpp"
#include "firmware/core/servo/servo_driver.hpp"
#include "firmware/exec/fw_config.hpp"
#include "firmware/exec/fw_wire.hpp"
#include "firmware/exec/mission_fsm.hpp"
#include "firmware/exec/nav_history.hpp"
#include "hal/can_bus.hpp"

namespace uvp::exec {

// Fault bits of the heartbeat (bit set = condition holds now). Bits 0..8 are protocols'
// fw_fault values; bits 9.. are the executive's own (documented in sdd.md).
enum FaultBits : std::uint32_t {
  kFaultNavTimeout = 1u << 0,     // no navigation within nav_timeout_ms
  kFaultSonarTimeout = 1u << 1,   // no usable sonar beam (posed, bearing consistent) within sonar_timeout_ms
  kFaultServo = 1u << 2,          // servo stalled or reporting a fault
  kFaultServoTimeout = 1u << 3,   // servo status silent
  kFaultBusDown = 1u << 4,        // CAN interface down / bus-off
  kFaultOverrun = 1u << 5,        // informational: a tick overran in the last heartbeat period
  kFaultCapacity = 1u << 6,       // informational: beams overwritten, or frames dropped by the kernel, in the last period
  kFaultConfigInvalid = 1u << 7,  // (reserved: uvp-fw never starts with a bad config)
  kFaultNavInvalid = 1u << 8,     // the navigation system flags its solution invalid
  kFaultServoFallback = 1u << 9,  // informational: forward sonar sector in force
  kFaultHeapAfterInit = 1u << 10, // informational: something allocated after init (a bug)
  kFaultBeamsRejected = 1u << 11, // informational: beams without pose / with a wrong bearing
};
// The bits that stop the vehicle (zero surge, hold heading and depth).
inline constexpr std::uint32_t kSafetyFaults = kFaultNavTimeout | kFaultSonarTimeout |
                                               kFaultServo | kFaultServoTimeout | kFaultBusDown |
                                               kFaultNavInvalid;

enum class AppError : std::uint8_t { ok = 0, bad_config, bad_servo_config };
const char* describe(AppError e);

struct AppCounters {
  std::uint32_t ticks = 0;
  std::uint32_t overruns = 0;            // reported by the loop (noteOverrun)
  std::uint32_t rx_frames = 0;           // frames read from the bus
  std::uint32_t rx_unknown_id = 0;
  std::uint32_t rx_bad_length = 0;
  std::uint32_t rx_bad_crc = 0;
  std::uint32_t rx_stale = 0;            // repeated E2E counters (replays)
  std::uint32_t rx_counter_jumps = 0;    // lost frames detected by E2E (frames still used)
  std::uint32_t rx_bad_value = 0;
  std::uint32_t rx_budget_hits = 0;      // ticks where the read budget ran out
  std::uint32_t nav_accepted = 0;
  std::uint32_t nav_refused = 0;         // out of order / non-finite
  std::uint32_t nav_invalid = 0;         // flagged invalid by the navigation system
  std::uint32_t nav_resyncs = 0;         // history restarted: nav time jumped back
  std::uint32_t beams_received = 0;
  std::uint32_t beams_integrated = 0;
  std::uint32_t beams_no_pose = 0;       // no navigation around the ping time
  std::uint32_t beams_bad_bearing = 0;   // bearing disagrees with the servo status
  std::uint32_t beams_overwritten = 0;   // queue full: oldest dropped
  std::uint32_t beams_idle = 0;          // received while no mission is configured
  std::uint32_t servo_status = 0;
  std::uint32_t servo_commands = 0;
  std::uint32_t cmd_received = 0;
  std::uint32_t cmd_accepted = 0;
  std::uint32_t cmd_refused = 0;
  std::uint32_t cmd_bad_crc = 0;
  std::uint32_t cmd_stale = 0;
  std::uint32_t cmd_wrong_sender = 0;
  std::uint32_t tx_frames = 0;
  std::uint32_t tx_failed = 0;           // the bus refused a frame (counted, never retried here)
  std::uint32_t tx_encode_failed = 0;
  std::uint32_t setpoints_sent = 0;
  std::uint32_t setpoints_clamped = 0;   // a core output was outside its bound and was clamped
  std::uint32_t setpoints_rejected = 0;  // non-finite output or target outside the box: zero surge
  std::uint32_t safe_stop_ticks = 0;
  std::uint32_t nav_timeouts = 0;        // transitions into each fault
  std::uint32_t sonar_timeouts = 0;
  std::uint32_t servo_faults = 0;
  std::uint32_t bus_downs = 0;
  std::uint32_t heartbeats = 0;
  std::uint32_t telemetry = 0;
};

class FlightApp {
 public:
  FlightApp(MissionCore& core, hal::CanBus& bus) : core_(core), bus_(bus) {}
  FlightApp(const FlightApp&) = delete;
  FlightApp& operator=(const FlightApp&) = delete;

  // Adopts a (validated) config and resets everything; `now_us` is power-up time. O(1).
  AppError init(const FwConfig& config, TimeUs now_us);

  // Reads and routes at most rx_frames_per_tick frames. O(frames * max(frame, nav depth)).
  void pollBus(TimeUs now_us);
  // One control tick (see the file comment). O(beams_per_tick * beam cost + core step).
  void tick(TimeUs now_us);
  // The loop reports a missed deadline.
  void noteOverrun() { ++counters_.overruns; overrun_in_period_ = true; }

  // Routes one decoded message (what pollBus does per frame); public for tests and replay.
  void route(const Inbound& in, TimeUs rx_time_us);

  MissionState state() const { return fsm_.state(); }
  std::uint32_t faultBits() const { return fault_bits_; }
  const AppCounters& counters() const { return counters_; }
  const servo::ServoDriver& servo() const { return servo_; }
  const OutSetpoints& lastSetpoints() const { return last_setpoints_; }
  const ExplorerOutput& lastCoreOutput() const { return core_out_; }
  const MissionSpec& spec() const { return spec_; }
  const FwConfig& config() const { return config_; }
  bool hasNav() const { return !nav_.empty(); }

 private:
  void handleCommand(const InMissionCommand& cmd);
  void reply(const InMissionCommand& cmd, const CommandAnswer& a);
  void supervise(TimeUs now_us);
  void feedBeams();
  void dropQueuedBeams();
  void computeSetpoints(TimeUs now_us);
  void publish(TimeUs now_us);
  bool sendFrame(const hal::CanFrame& f);
  template <typename M>
  void sendMessage(const M& m);

  MissionCore& core_;
  hal::CanBus& bus_;
  Wire wire_{};
  FwConfig config_{};
  bool initialised_ = false;
  TimeUs start_us_ = 0;
  MissionStateMachine fsm_{};
  servo::ServoDriver servo_{};
  NavHistory nav_{};
  TimeUs last_nav_rx_us_ = 0;
  bool has_beam_ = false;
  TimeUs last_beam_rx_us_ = 0;
  // Beams waiting for the core: the map's SPSC ring (here producer and consumer share one
  // thread; uvp-fw could move pollBus() to a bus thread unchanged). Full: oldest overwritten.
  BeamRing beams_{};
  MissionSpec spec_{};
  bool mission_configured_ = false;
  ExplorerOutput core_out_{};
  OutSetpoints last_setpoints_{};
  float hold_heading_rad_ = 0.0f;
  bool holding_ = true;
  std::uint32_t fault_bits_ = 0;
  bool nav_invalid_ = false;
  bool overrun_in_period_ = false;
  std::uint32_t beams_overwritten_at_last_hb_ = 0;
  std::uint32_t rx_overflow_at_last_hb_ = 0;  // bus_.counters().rx_overflow at the last heartbeat
  std::uint32_t beams_rejected_at_last_hb_ = 0;
  TimeUs next_heartbeat_us_ = 0;
  MissionState last_hb_state_ = MissionState::idle;
  std::uint32_t last_hb_faults_ = 0;
  TimeUs next_telemetry_us_ = 0;
  AppCounters counters_{};
};

}  // namespace uvp::exec
