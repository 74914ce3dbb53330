// CanAutonomy: the simulator's side of `uvp-sim --can IFACE` — the flight firmware runs as a
// separate process (uvp-fw --can IFACE) and this class plays the rest of the vehicle on the
// interface with the real protocol: the navigation system (NavState), the sonar head (SonarBeam,
// ServoStatus) and the topside commander (MissionConfigure, MissionControl). It reads the
// firmware's Setpoints, ServoCommand, Heartbeat and MissionReply frames.
//
// Time: mission time = CLOCK_MONOTONIC * K (K = time_scale; hal/time_scaled.hpp), the same
// timeline uvp-fw uses with the same --time-scale. start() takes the bus time t0 at which the
// simulation's t = 0 happens; step(now) first sleeps until bus time t0 + now (so the simulator
// paces itself to the scaled wall clock), then sends the batch (every time in a frame is
// t0 + simulation time) and takes the firmware's latest commands. Setpoints arrive
// asynchronously, as on the vehicle: the firmware ticks on its own schedule.
//
// Every frame sent and received is recorded (sent: stamped when sent; received: kernel receive
// time, scaled) and written as bus.log. The map and figures come from replaying that recording
// through the firmware core offline (host/replay), so both modes draw what the firmware core
// built. Cycle times are those of the replayed ticks (the process's own are not on the bus);
// heap allocations after init are those the firmware reports in its heartbeat.
// Host code: allocates, blocks in step() by design. Not thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/can_frame.hpp"
#include "host/sim/autonomy.hpp"

namespace uvp::replay {
class Replayer;
}

namespace uvp::sim {

struct CanAutonomyOptions {
  std::string iface;              // SocketCAN interface, e.g. vcan0
  std::int32_t time_scale = 1;    // K: TEST AID, 1 = real time
  double startup_timeout_s = 30;  // wall seconds to wait for the firmware's first heartbeat
  double reply_timeout_s = 5;     // wall seconds to wait for each command's reply
  std::string fw_config_text;     // the config uvp-fw runs with (for the replay); empty: derived
  bool quiet = false;
};

class CanAutonomy final : public Autonomy {
 public:
  explicit CanAutonomy(CanAutonomyOptions options);
  ~CanAutonomy() override;

  bool start(const MissionSetup& setup, std::string& err) override;
  void step(TimeUs now, const SensorBatch& in, ActuatorCommands& out) override;

  const Grid* labelGrid() const override;
  std::vector<ViewpointMark> selectedViewpoints() const override;
  std::vector<ViewpointMark> discardedViewpoints() const override;
  std::vector<Vec2f> plannedPath() const override;
  bool riskLayer(FloatLayer& out) const override;
  std::vector<std::uint32_t> cycleTimesUs() const override;
  std::int64_t heapAllocationsAfterInit() const override { return heap_after_init_; }
  bool writeBusLog(const std::string& path) const override;
  // Frames recorded, late steps, and the replay's counts (ticks, frames matching the recording).
  std::string diagnosticsJson() const override;
  std::string name() const override { return "firmware over CAN (uvp-fw on " + opt_.iface + ")"; }

  const std::vector<hal::CanFrame>& busFrames() const { return frames_; }
  std::uint32_t lateSteps() const { return late_steps_; }  // steps that started behind the clock

 private:
  struct Io;
  bool sendFrame(const hal::CanFrame& f);
  void receiveAll(ActuatorCommands* out);
  void ensureReplay() const;
  std::vector<hal::CanFrame> busOrder() const;  // the recording sorted by timestamp (stable)

  CanAutonomyOptions opt_;
  std::unique_ptr<Io> io_;
  MissionSetup setup_{};
  std::int64_t t0_us_ = 0;
  std::vector<hal::CanFrame> frames_;
  std::int64_t heap_after_init_ = -1;
  std::uint8_t last_state_ = 0;
  bool got_heartbeat_ = false;
  bool got_reply_ = false;
  bool last_accepted_ = false;
  std::uint8_t last_reason_ = 0;
  std::uint8_t request_seq_ = 0;
  std::uint32_t late_steps_ = 0;
  mutable std::unique_ptr<replay::Replayer> replay_;
};

}  // namespace uvp::sim
