// MissionRunner: one closed-loop mission of an Autonomy in a World.
//
// Physics (vehicle, contacts, clearance) advance at a fixed dt (10 ms); sonar pings and camera
// frames happen at their own periods on the same integer-microsecond clock; Autonomy::step is
// called every control period (100 ms, the first at t = 0) with the sensor data gathered since
// the previous call. The mission ends when the autonomy reports mission_complete or a fault, at
// the time limit, or (only with stop_on_collision) at the first contact. Contacts are resolved
// by pushing the vehicle back to touching, so it cannot pass through a structure.
// Deterministic: the same world, options and seed give the same metrics, provided the autonomy
// is itself deterministic (wall-clock cycle times excepted).
// Host code: allocates; not thread-safe per runner (independent runners may run in parallel).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "host/sim/autonomy.hpp"
#include "host/sim/metrics.hpp"
#include "host/sim/truth.hpp"
#include "host/sim/world.hpp"

namespace uvp::sim {

struct RunOptions {
  std::uint64_t seed = 1;
  NoisePreset noise = NoisePreset::default_noise;
  double max_time_s = 0.0;          // <= 0: defaultMaxTime(world)
  TimeUs physics_dt_us = 10000;
  TimeUs control_period_us = 100000;
  TimeUs nav_period_us = 50000;     // navigation messages at 20 Hz (SensorBatch::nav_samples)
  V2 current_ne{0.0, 0.0};          // constant water current [m/s]
  bool stop_on_collision = false;
  int trajectory_every_n_steps = 5; // record the trajectory every n control steps (2 Hz)
  double progress_interval_s = 0.0; // > 0: call `progress` every so many simulated seconds
  std::function<void(double t_s, double coverage, double path_m)> progress;
};

// Generous time limit scaled to the area: 600 s plus four times a lawn-mower survey of the box
// with a swath of twice the camera range at the vehicle's top speed; at least 1800 s.
double defaultMaxTime(const World& world);

struct TrajectorySample {
  double t_s = 0.0;
  V2 truth_ne{0, 0};
  double truth_depth_m = 0.0, truth_yaw_rad = 0.0;
  V2 nav_ne{0, 0};
  double nav_depth_m = 0.0, nav_yaw_rad = 0.0;
  double surge_mps = 0.0;
};

// One camera frame, as the ground-truth scorer saw it (camera_frames.csv).
struct FrameSample {
  double t_s = 0.0;
  V2 truth_ne{0.0, 0.0};
  double truth_yaw_rad = 0.0;
  double surge_mps = 0.0;
  double yaw_rate_rad_s = 0.0;
  bool on_structure = false;
  double axis_angle_deg = 0.0;  // angle between the reversed optical axis and the normal
  int samples_new = 0;          // outline samples seen for the first time
  std::string activity;         // Autonomy::activity() when the frame was taken
};

struct RunResult {
  Metrics metrics;
  std::string message;  // why it ended, one line (fault reason, start error, ...)
  std::vector<TrajectorySample> trajectory;
  std::vector<FrameSample> frames_log;  // every camera frame
  // Every autonomy step: (mission time [s], the step's CPU time on the simulator thread [us]);
  // the firmware's tick plus the in-process bus in firmware mode (cycle_us.csv, soak trends).
  std::vector<std::pair<double, std::uint32_t>> step_times;
  std::vector<OutlineSample> outline;  // scored outline samples
  std::vector<bool> outline_seen;      // camera coverage per sample
  std::vector<double> coverage_by_structure;
  std::uint64_t pings = 0, frames = 0, autonomy_steps = 0;
  double wall_time_s = 0.0;
  bool started = false;  // false: Autonomy::start refused the mission
};

class MissionRunner {
 public:
  MissionRunner(const World& world, RunOptions options);
  // The mission setup the autonomy receives (operator inputs and sensor specs only).
  MissionSetup setup() const;
  // Runs the mission to its end. Never throws for autonomy behaviour; exceptions only on
  // internal errors (bad_alloc and the like).
  RunResult run(Autonomy& autonomy);

 private:
  const World& world_;
  RunOptions opt_;
};

}  // namespace uvp::sim
