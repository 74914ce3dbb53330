// FirmwareAutonomy: the real firmware (uvp::exec::FlightApp driving uvp::Explorer) behind the
// simulator's Autonomy boundary, talking to the simulated vehicle only through CAN frames.
//
// In-process mode: the simulator side and the firmware side are two endpoints of one in-process
// CAN hub with a manual clock. Every sensor report is encoded by the real codec (with E2E) and
// sent as the navigation system, the sonar head and the topside commander would send it; every
// actuator command is decoded from the frames the firmware sends. So the firmware sees exactly
// what it would see on the vehicle, the bus traffic can be written as a candump log (bus.log)
// and replayed, and nothing of the ground truth can leak in.
//
// Heap: allocations are counted on this thread inside FlightApp::pollBus/tick only (after init).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hal/can_frame.hpp"
#include "host/replay/firmware_view.hpp"
#include "firmware/core/mission/explorer.hpp"
#include "host/sim/autonomy.hpp"
#include "host/sim/firmware_tuning.hpp"

namespace uvp::sim {

class FirmwareAutonomy final : public Autonomy {
 public:
  FirmwareAutonomy();
  // With the Explorer's tuning replaced (--tune); `overrides` lists what was set, for
  // autonomy.json.
  FirmwareAutonomy(const ExplorerTuning& tuning,
                   std::vector<TuneSetting> overrides);
  ~FirmwareAutonomy() override;

  bool start(const MissionSetup& setup, std::string& err) override;
  void step(TimeUs now, const SensorBatch& in, ActuatorCommands& out) override;

  const Grid* labelGrid() const override;
  std::vector<ViewpointMark> selectedViewpoints() const override;
  std::vector<ViewpointMark> discardedViewpoints() const override;
  std::vector<Vec2f> plannedPath() const override;
  bool riskLayer(FloatLayer& out) const override;
  bool plannerRiskParams(RiskParams& out) const override;
  std::vector<std::uint32_t> cycleTimesUs() const override { return cycle_us_; }
  std::int64_t heapAllocationsAfterInit() const override { return heap_after_init_; }
  bool writeBusLog(const std::string& path) const override;
  std::string diagnosticsJson() const override;
  std::string name() const override { return "firmware"; }
  const char* activity() const override;  // describe(Explorer::activity())

  // The frames of the whole mission, both directions, in bus order (for tests and replay).
  const std::deque<hal::CanFrame>& busFrames() const { return bus_frames_; }

 private:
  struct Impl;  // the firmware objects (several MB): kept off the caller's stack
  void pumpFirmware(TimeUs now, bool measure);
  void drainReplies(ActuatorCommands* out);
  bool sendFromSim(const hal::CanFrame& frame);

  std::unique_ptr<Impl> impl_;
  std::vector<std::uint32_t> cycle_us_;
  // A deque, not a vector: a three-hour mission records millions of frames, and a vector's
  // doubling copied them all inside one control step (a 157 ms step in the soak).
  std::deque<hal::CanFrame> bus_frames_;
  std::int64_t heap_after_init_ = 0;
  std::vector<TuneSetting> tuning_overrides_;
  replay::FirmwareStatus status_{};  // what the firmware's frames said (heartbeat, replies)
};

}  // namespace uvp::sim
