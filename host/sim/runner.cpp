#include "host/sim/runner.hpp"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "firmware/support/heap_monitor.hpp"
#include "host/common/thread_cpu_time.hpp"
#include "host/sim/camera.hpp"
#include "host/sim/sonar.hpp"
#include "host/sim/vehicle.hpp"

namespace uvp::sim {

double defaultMaxTime(const World& w) {
  const double area = w.area_size_ne.x() * w.area_size_ne.y();
  const double survey = area / (2.0 * w.camera.max_range_m * w.vehicle.max_speed_mps);
  return std::max(1800.0, 600.0 + 4.0 * survey);
}

MissionRunner::MissionRunner(const World& world, RunOptions options)
    : world_(world), opt_(std::move(options)) {}

MissionSetup MissionRunner::setup() const {
  MissionSetup s;
  s.box_origin_ne = Vec2f(static_cast<float>(world_.area_origin_ne.x()),
                          static_cast<float>(world_.area_origin_ne.y()));
  s.box_size_ne = Vec2f(static_cast<float>(world_.area_size_ne.x()),
                        static_cast<float>(world_.area_size_ne.y()));
  s.resolution_m = static_cast<float>(world_.resolution_m);
  s.depth_m = static_cast<float>(world_.depth_m);
  s.camera_side = world_.camera_side;
  s.sonar = world_.sonarParams();
  s.camera = world_.cameraParams();
  s.vehicle = world_.vehicleParams();
  s.seed = opt_.seed;
  return s;
}

RunResult MissionRunner::run(Autonomy& autonomy) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunResult res;
  Metrics& m = res.metrics;
  m.world = world_.name;
  m.seed = opt_.seed;

  const NoiseModel noise = world_.noise(opt_.noise);
  const Scene scene(world_.polygons());
  CameraCoverage camera(world_, scene);
  SonarHead sonar(world_.sonar, noise, opt_.seed);
  VehicleState init;
  init.position_ne = world_.start_ne;
  init.yaw_rad = world_.start_yaw_rad;
  init.depth_m = 0.0;  // starts at the surface; the autonomy commands the dive
  VehicleLimits lim{world_.vehicle.max_speed_mps, world_.vehicle.max_yaw_rate_deg_s * M_PI / 180.0};
  Vehicle vehicle(lim, init, opt_.current_ne, noise.drift_per_m, opt_.seed);
  ContactCounter contacts;

  const double max_time_s = opt_.max_time_s > 0 ? opt_.max_time_s : defaultMaxTime(world_);
  const TimeUs t_end = static_cast<TimeUs>(std::llround(max_time_s * 1e6));
  const TimeUs dt = std::max<TimeUs>(1, opt_.physics_dt_us);
  const TimeUs ping_period = sonar.pingPeriodUs();
  const TimeUs frame_period = static_cast<TimeUs>(std::llround(1e6 / world_.camera.frame_hz));
  const double radius = world_.vehicle.radius_m;

  std::string err;
  const MissionSetup ms = setup();
  if (!autonomy.start(ms, err)) {
    m.end_reason = EndReason::fault;
    res.message = "autonomy refused the mission: " + err;
  } else {
    res.started = true;
  }

  SensorBatch batch;
  batch.pings.reserve(64);
  batch.nav_samples.reserve(64);
  const TimeUs nav_period = std::max<TimeUs>(dt, opt_.nav_period_us);
  TimeUs next_nav = 0;
  ActuatorCommands cmd;
  cmd.depth_m = 0.0f;
  cmd.heading_rad = static_cast<float>(init.yaw_rad);
  std::vector<std::uint32_t> step_wall_us;
  std::uint64_t step_allocs = 0;
  TimeUs t = 0, next_control = 0, next_ping = ping_period, next_frame = frame_period;
  double next_progress = opt_.progress_interval_s;
  bool ended = !res.started;
  std::uint64_t control_steps = 0;

  auto record = [&](TimeUs now) {
    const VehicleState& s = vehicle.truth();
    const NavState n = vehicle.reported(now);
    res.trajectory.push_back(TrajectorySample{static_cast<double>(now) * 1e-6, s.position_ne,
                                              s.depth_m, s.yaw_rad, V2(n.north_m, n.east_m),
                                              n.depth_m, n.yaw_rad, s.surge_mps});
  };

  // Initial clearance.
  m.min_clearance_m = scene.clearance(world_.start_ne, radius);

  batch.nav_samples.push_back(vehicle.reported(0));
  next_nav = nav_period;
  while (!ended) {
    if (t >= next_control) {
      batch.time_us = t;
      batch.nav = vehicle.reported(t);
      batch.servo.time_us = t;
      batch.servo.head_bearing_rad = static_cast<float>(sonar.headBearing());
      batch.servo.sector_commanded = sonar.commanded();
      const std::uint64_t a0 = heap::threadAllocations();
      const auto w0 = std::chrono::steady_clock::now();
      const double cpu0 = host::threadCpuSeconds();
      autonomy.step(t, batch, cmd);
      const double cpu1 = host::threadCpuSeconds();
      const auto w1 = std::chrono::steady_clock::now();
      step_allocs += heap::threadAllocations() - a0;
      step_wall_us.push_back(static_cast<std::uint32_t>(
          std::chrono::duration_cast<std::chrono::microseconds>(w1 - w0).count()));
      // CPU time of this thread: the step's own work, not the machine's other load.
      res.step_times.emplace_back(static_cast<double>(t) * 1e-6,
                                  static_cast<std::uint32_t>(std::lround((cpu1 - cpu0) * 1e6)));
      batch.pings.clear();
      batch.nav_samples.clear();
      ++res.autonomy_steps;
      if (cmd.has_sonar_sector) {
        (void)sonar.command(SonarSectorCommand{cmd.sonar_left_rad, cmd.sonar_right_rad, cmd.sonar_step_rad});
      }
      if (control_steps % static_cast<std::uint64_t>(std::max(1, opt_.trajectory_every_n_steps)) == 0) {
        record(t);
      }
      ++control_steps;
      if (cmd.fault) {
        m.end_reason = EndReason::fault;
        res.message = "the autonomy reported a fault";
        break;
      }
      if (cmd.mission_complete) {
        m.end_reason = EndReason::complete;
        res.message = "the autonomy reported the mission complete";
        break;
      }
      next_control += opt_.control_period_us;
    }
    if (t >= t_end) {
      m.end_reason = EndReason::timeout;
      res.message = "time limit reached";
      break;
    }

    // Physics.
    m.path_length_m += vehicle.step(VehicleCommand{cmd.surge_mps, cmd.heading_rad, cmd.depth_m},
                                    static_cast<double>(dt) * 1e-6);
    t += dt;
    V2 closest;
    const double sd = scene.signedDistance(vehicle.truth().position_ne, nullptr, &closest);
    const double clearance = sd - radius;
    m.min_clearance_m = std::min(m.min_clearance_m, clearance);
    const bool new_contact = contacts.update(clearance);
    if (clearance < 0.0) {
      // Resolve the contact: back to touching along the contact normal.
      V2& p = vehicle.mutableTruth().position_ne;
      V2 n = p - closest;
      const double len = n.norm();
      n = len > 1e-12 ? V2(n / len) : dirOf(vehicle.truth().yaw_rad + M_PI);
      if (sd < 0.0) n = -n;
      p = closest + n * radius;
    }
    if (new_contact && opt_.stop_on_collision) {
      m.end_reason = EndReason::collision;
      res.message = "collision with a structure";
      break;
    }

    // Sensors.
    const VehicleState& s = vehicle.truth();
    while (t >= next_nav) {
      batch.nav_samples.push_back(vehicle.reported(t));
      next_nav += nav_period;
    }
    while (t >= next_ping) {
      const SonarPing p = sonar.ping(t, scene, s.position_ne, s.yaw_rad);
      batch.pings.push_back(PingReport{p.time_us, p.head_bearing_rad, p.range_m, p.detected, p.intensity});
      ++res.pings;
      next_ping += ping_period;
    }
    while (t >= next_frame) {
      const FrameResult fr = camera.frame(s.position_ne, s.yaw_rad, s.depth_m);
      res.frames_log.push_back(FrameSample{static_cast<double>(t) * 1e-6, s.position_ne, s.yaw_rad,
                                           s.surge_mps, s.yaw_rate_rad_s, fr.on_structure,
                                           fr.axis_angle_deg, fr.samples_new, autonomy.activity()});
      ++res.frames;
      next_frame += frame_period;
    }
    if (opt_.progress && opt_.progress_interval_s > 0 && static_cast<double>(t) * 1e-6 >= next_progress) {
      opt_.progress(static_cast<double>(t) * 1e-6, camera.coverage(), m.path_length_m);
      next_progress += opt_.progress_interval_s;
    }
  }
  record(t);

  m.mission_time_s = static_cast<double>(t) * 1e-6;
  m.coverage = camera.coverage();
  m.frames_on_structure = camera.framesOnStructure();
  m.views_within_5deg = camera.framesOnStructure() > 0
                            ? static_cast<double>(camera.framesSquare()) / camera.framesOnStructure()
                            : 0.0;
  m.collisions = contacts.contacts();
  res.coverage_by_structure = camera.coverageByStructure();
  for (double c : res.coverage_by_structure) {
    if (c < 0) continue;
    ++m.structures_total;
    if (c >= 0.95) ++m.structures_completed;
  }
  std::vector<std::uint32_t> cyc = autonomy.cycleTimesUs();
  m.cycle_us = cycleStats(cyc.empty() ? step_wall_us : cyc);
  const std::int64_t own = autonomy.heapAllocationsAfterInit();
  m.heap_allocs_after_init = own >= 0 ? own : static_cast<std::int64_t>(step_allocs);
  res.outline = camera.samples();
  res.outline_seen = camera.seen();
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace uvp::sim
