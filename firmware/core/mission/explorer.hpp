// Explorer: the inspection method of Vidal et al. (2017) as one pure, steppable object.
//
// It ties the core units together — beams into the labelled grid, camera footprints, structures,
// viewpoints, next-best view, risk map, RRT*, LOS control and the sonar sector — and is stepped with
// explicit time by the executive (uvp-fw) or by anything else that feeds it (replay, tests).
// No I/O, no clock, no allocation after configure(); deterministic given its inputs and seed.
//
// Thread-safety: not thread-safe; one thread configures and steps it.
#pragma once

#include <cstdint>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/sensors.hpp"

namespace uvp {

// What the operator gives (the mission command "configure") plus the vehicle's own specs.
struct MissionSpec {
  Vec2f box_origin_ne{0.0f, 0.0f};  // [m] south-west corner of the exploration box
  Vec2f box_size_ne{0.0f, 0.0f};    // [m] (north extent, east extent)
  float resolution_m = 0.5f;        // cell edge
  float depth_m = 1.5f;             // exploration depth, positive down
  SonarParams sonar{};
  CameraParams camera{};
  VehicleParams vehicle{};
  std::uint32_t seed = 1;           // planner PRNG seed
};

enum class ExplorerError : std::uint8_t {
  ok = 0,
  bad_box,            // see the GridConfigError in `grid_error`
  bad_depth,          // depth must be finite and > 0
  bad_sonar,          // ranges/step/sector out of order or non-finite
  bad_camera,
  bad_vehicle,
  not_configured,
};
const char* describe(ExplorerError e);

enum class ExplorerPhase : std::uint8_t {
  idle = 0,       // not configured / not started
  searching,      // nothing detected yet: heading for the unseen part of the box
  inspecting,     // a viewpoint is chosen and being approached
  complete,       // no viewpoint left
};

// Outputs of one step, all bounded by the mission spec.
struct ExplorerOutput {
  float surge_mps = 0.0f;           // [0, vehicle.max_speed_mps]
  float heading_rad = 0.0f;         // desired heading, clockwise from north
  float depth_m = 0.0f;             // always the mission depth
  float sonar_sector_centre_rad = 0; // relative to the bow, within +-60 deg
  ExplorerPhase phase = ExplorerPhase::idle;
  bool has_target = false;
  Vec2f target_ne{0.0f, 0.0f};      // viewpoint being approached
  float target_heading_rad = 0.0f;
  std::uint16_t structures_total = 0;      // structures above the area threshold
  std::uint16_t structures_done = 0;       // of those, with no work left
  std::uint16_t viewpoints_left = 0;
};

// The interface the executive drives. Explorer (explorer.hpp's implementation, in this folder)
// is the real one; tests of the executive may substitute their own.
class MissionCore {
 public:
  virtual ~MissionCore() = default;
  // Resets all state and adopts a mission; refuses a bad spec (nothing changes then).
  // `grid_error` receives the grid's reason when the answer is bad_box. O(cells).
  virtual ExplorerError configure(const MissionSpec& spec, GridConfigError& grid_error) = 0;
  // Integrates one sonar beam (filter, ray trace, labels). O(max_range / resolution).
  virtual void addBeam(const Beam& beam) = 0;
  // One control step at time `now_us` with the latest navigation state. Runs at most
  // `planner_iterations` RRT* iterations. Never fails; outputs are always bounded.
  virtual void step(TimeUs now_us, const NavState& nav, std::uint32_t planner_iterations,
                    ExplorerOutput& out) = 0;
  // The labelled map (for snapshots, telemetry and figures).
  virtual const Grid& grid() const = 0;
};

}  // namespace uvp
