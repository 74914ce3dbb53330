// uvp_replay: feeds a recorded candump log (the simulator's bus.log, or a log taken on the
// vehicle with `candump -l`) through the flight firmware offline, to reproduce its map.
//
// Mechanism (host/replay/sdd.md): the firmware (exec::FlightApp driving the real Explorer) sits
// on an in-process CAN hub with a manual clock. The log is walked in order:
//  - a frame sent by another node (protocols' MessageDef::sender != Node::fw, or an identifier
//    the message set does not know) is injected as it was recorded (same bytes, so the E2E
//    counters and CRCs are the original ones), stamped with its recorded time;
//  - the firmware's own frames are not injected: they mark the firmware's tick schedule. Once
//    the mission is configured the firmware sends exactly one Setpoints frame per tick, so each
//    recorded Setpoints frame is one tick (pollBus(T) + tick(T) at its time T, unless the tick
//    that belongs to it already ran, see below). Before the first Setpoints frame, the first
//    firmware frame with a time T later than the last tick triggers a tick at T (idle ticks
//    only send heartbeats and replies). A tick triggered that way is "open" until the next
//    Setpoints frame, which then belongs to it (the configure tick: reply, heartbeat, setpoints).
//    So the replay ticks when the original firmware ticked, having received exactly what it
//    had received.
//  - The replayed firmware's frames are compared in order with the recorded ones (counted per
//    message), which shows at once whether the replay stayed on the original's track.
// Bad lines are counted and skipped, never fatal.
//
// Host code: allocates (the firmware objects, several MB, live on the heap); not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/exec/fw_config.hpp"
#include "firmware/exec/mission_fsm.hpp"
#include "hal/can_frame.hpp"
#include "host/sim/autonomy.hpp"
#include "protocols/message_set.hpp"

namespace uvp::replay {

struct ReplayStats {
  std::uint64_t lines = 0;              // frame lines read (good and bad)
  std::uint64_t bad_lines = 0;          // malformed or unsupported lines, skipped
  std::uint32_t first_bad_line = 0;     // 1-based line number of the first one (0: none)
  std::uint64_t frames = 0;             // frames parsed
  std::uint64_t injected = 0;           // frames of other nodes handed to the firmware
  std::uint64_t inject_refused = 0;     // the in-process bus refused one (queue full)
  std::uint64_t unknown_ids = 0;        // identifiers outside the message set (injected too)
  std::uint64_t time_went_back = 0;     // frames older than the one before (clock held)
  std::uint64_t firmware_frames = 0;    // recorded frames sent by the firmware
  std::uint64_t ticks = 0;              // pollBus + tick pairs run
  std::uint64_t replayed_frames = 0;    // frames the replayed firmware sent
  std::uint64_t matching_frames = 0;    // recorded firmware frames equal to the replayed one
  // Per message (protocols' MessageIndex): recorded firmware frames and how many matched.
  std::array<std::uint64_t, proto::kMessageCount> recorded_by_msg{};
  std::array<std::uint64_t, proto::kMessageCount> matching_by_msg{};
  std::int64_t first_us = 0, last_us = 0;  // recorded time span
  bool diverged = false;                   // some recorded firmware frame was not reproduced
  std::int64_t first_mismatch_us = 0;      // recorded time of the first one
  std::uint32_t first_mismatch_id = 0;     // and its identifier
};

// The firmware configuration the simulator gives FirmwareAutonomy for this setup (vehicle,
// sonar and camera specs, seed; lock_memory off). Kept equal to host/sim/firmware_autonomy.cpp.
exec::FwConfig fwConfigForSetup(const sim::MissionSetup& setup);
// The config as uvp-fw's `key = value` file (exec::parseConfig reads it back unchanged).
std::string formatFwConfig(const exec::FwConfig& cfg);

class Replayer {
 public:
  Replayer();
  ~Replayer();
  Replayer(const Replayer&) = delete;
  Replayer& operator=(const Replayer&) = delete;

  // Uses `cfg` for the firmware (validated: false with a one-line reason). Call once, first.
  bool setConfig(const exec::FwConfig& cfg, std::string& err);
  // Feeds one recorded frame, in log order (the first frame's time is the firmware's power-up).
  void feed(const hal::CanFrame& frame);
  // Replays a whole candump log file. False (with a one-line reason) only when the file cannot
  // be opened; bad lines are counted in stats().
  bool replayFile(const std::string& path, std::string& err);

  const ReplayStats& stats() const { return stats_; }
  exec::MissionState state() const;
  bool configured() const;  // the firmware's grid got a mission box
  const Grid& grid() const;
  std::vector<sim::ViewpointMark> selectedViewpoints() const;
  std::vector<sim::ViewpointMark> discardedViewpoints() const;
  std::vector<Vec2f> plannedPath() const;
  bool riskLayer(sim::FloatLayer& out) const;
  // The replayed planner's cost parameters (radius, gain, influence, camera term).
  const RiskParams& plannerRiskParams() const;
  // The navigation samples of the log (decoded NavState frames, reported pose), in order.
  const std::vector<NavState>& navTrack() const { return nav_track_; }
  std::uint32_t cameraFrames() const;
  // Wall time of each replayed pollBus + tick pair [us] (the firmware core's compute per tick,
  // measured on this host).
  const std::vector<std::uint32_t>& tickTimesUs() const { return tick_us_; }

 private:
  struct Impl;
  void tickAt(std::int64_t t_us);
  void drainReplayed();
  void compareRecorded(const hal::CanFrame& frame, std::size_t msg_index);
  void matchStreams();

  std::unique_ptr<Impl> impl_;
  ReplayStats stats_{};
  std::vector<NavState> nav_track_;
  std::vector<std::uint32_t> tick_us_;
  bool have_config_ = false;
  bool started_ = false;        // init() ran at the first frame's time
  bool have_tick_ = false;
  std::int64_t last_tick_us_ = 0;
  std::int64_t last_frame_us_ = 0;
  bool seen_setpoints_ = false; // a recorded Setpoints frame was seen: one tick per Setpoints
  bool tick_open_ = false;      // a tick ran that no Setpoints frame has claimed yet
  std::vector<hal::CanFrame> replayed_;  // the replayed firmware's frames not yet compared
  std::size_t replayed_head_ = 0;
  std::vector<hal::CanFrame> recorded_;  // recorded firmware frames not yet compared
  std::size_t recorded_head_ = 0;
};

}  // namespace uvp::replay
