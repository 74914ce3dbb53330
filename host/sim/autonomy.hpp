// The typed boundary between the simulator and the vehicle's autonomy (the firmware, through the
// in-process HAL or over CAN; or a test driver).
//
// The simulator gives the autonomy only what the vehicle's own sensors would report (drifting
// navigation, sonar pings, servo status) and the operator's mission inputs; ground truth never
// crosses this boundary. The autonomy answers with actuator setpoints.
// Calling sequence (MissionRunner): start() once; then step() every control period with the
// sensor data gathered since the previous step; figure accessors after the mission ends.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/core/plan/risk_map.hpp"

namespace uvp::sim {

// The operator's inputs and the vehicle's own sensor and vehicle specifications.
struct MissionSetup {
  Vec2f box_origin_ne{0.0f, 0.0f};  // [m] south-west corner of the exploration box
  Vec2f box_size_ne{0.0f, 0.0f};    // [m] north extent, east extent
  float resolution_m = 0.5f;        // grid cell edge
  float depth_m = 1.5f;             // exploration depth, positive down
  CameraSide camera_side = CameraSide::right;
  SonarParams sonar{};
  CameraParams camera{};
  VehicleParams vehicle{};
  std::uint64_t seed = 1;           // for the autonomy's own randomised parts (e.g. RRT*)
};

// One sonar ping as the sonar head reports it.
struct PingReport {
  TimeUs time_us = 0;             // when the ping was taken
  float head_bearing_rad = 0.0f;  // head angle reached, relative to the bow, clockwise +
  float range_m = 0.0f;           // meaningful when detected
  bool detected = false;
  std::uint8_t intensity = 0;     // 0..255
};

struct ServoStatus {
  TimeUs time_us = 0;
  float head_bearing_rad = 0.0f;  // where the head is now
  bool sector_commanded = false;  // the head follows a commanded sector (else the default one)
};

// What the vehicle's sensors reported since the previous step.
struct SensorBatch {
  TimeUs time_us = 0;
  NavState nav{};                 // reported (drifting) navigation state at time_us
  // Navigation messages since the previous step, in time order, at the navigation system's
  // own rate (RunOptions::nav_period_us, 20 Hz by default), so that pings can be matched with
  // the pose at their own time. The last one is at or before time_us.
  std::vector<NavState> nav_samples;
  std::vector<PingReport> pings;  // in time order; the runner reuses its capacity
  ServoStatus servo{};
};

struct ActuatorCommands {
  float surge_mps = 0.0f;     // forward speed setpoint
  float heading_rad = 0.0f;   // clockwise from north
  float depth_m = 0.0f;       // positive down
  bool has_sonar_sector = false;   // false: keep the previous sector (default sweep if none yet)
  float sonar_left_rad = 0.0f;     // sector limits relative to the bow, clockwise +
  float sonar_right_rad = 0.0f;
  float sonar_step_rad = 0.0f;
  bool mission_complete = false;   // no viewpoint left: the mission ends
  bool fault = false;              // the autonomy gave up (safe stop)
};

// An arrow on the map: a viewpoint's position and the vehicle heading it asks for.
struct ViewpointMark {
  Vec2f position_ne{0.0f, 0.0f};
  float heading_rad = 0.0f;
};

// A float layer over the grid (e.g. the risk map), row-major like Grid (north * cells_east + east).
struct FloatLayer {
  GridGeometry geometry{};
  std::vector<float> values;
};

class Autonomy {
 public:
  virtual ~Autonomy();
  // Configures the mission. False with a one-line reason when it cannot fly it.
  virtual bool start(const MissionSetup& setup, std::string& err) = 0;
  // One control period: consume the batch, write the setpoints. `out` holds the previous
  // period's commands on entry, so an autonomy may change only what it wants to change.
  virtual void step(TimeUs now, const SensorBatch& in, ActuatorCommands& out) = 0;

  // What the autonomy is doing now, in its own words (camera_frames.csv's `activity`); empty
  // when it does not say (the test drivers, a firmware in another process).
  virtual const char* activity() const { return ""; }

  // --- Data for figures and metrics (called after the mission; defaults: nothing) ---
  virtual const Grid* labelGrid() const { return nullptr; }
  virtual std::vector<ViewpointMark> selectedViewpoints() const { return {}; }
  virtual std::vector<ViewpointMark> discardedViewpoints() const { return {}; }
  virtual std::vector<Vec2f> plannedPath() const { return {}; }
  virtual bool riskLayer(FloatLayer& /*out*/) const { return false; }
  // The path planner's cost parameters, for the planning query of the map snapshot; false when
  // the autonomy does not expose them (the query then carries kSnapshotRisk*).
  virtual bool plannerRiskParams(RiskParams& /*out*/) const { return false; }
  // Planning-cycle compute times measured by the autonomy itself [us]. When empty the runner
  // reports the wall time of each step() call instead.
  virtual std::vector<std::uint32_t> cycleTimesUs() const { return {}; }
  // Heap allocations the autonomy made after its initialisation, or -1 when it does not know
  // (the runner then counts the allocations made inside step() calls on its thread).
  virtual std::int64_t heapAllocationsAfterInit() const { return -1; }
  // The autonomy's own counters as one JSON object (for diagnosis; "{}" when it has none).
  virtual std::string diagnosticsJson() const { return "{}"; }
  // Writes the mission's bus traffic as a candump -l log; false when the autonomy has none.
  virtual bool writeBusLog(const std::string& /*path*/) const { return false; }
  // A short name for reports ("firmware", "scripted test driver").
  virtual std::string name() const = 0;
};

}  // namespace uvp::sim
