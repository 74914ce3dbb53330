#include "firmware/exec/standin_core.hpp"

namespace uvp::exec {

ExplorerError StandInCore::configure(const MissionSpec& spec, GridConfigError& grid_error) {
  GridGeometry geo;
  grid_error = GridGeometry::make(spec.box_origin_ne, spec.box_size_ne, spec.resolution_m, geo);
  if (grid_error != GridConfigError::ok) return ExplorerError::bad_box;
  if (!isFinite(spec.depth_m) || spec.depth_m <= 0.0f) return ExplorerError::bad_depth;
  const SonarParams& s = spec.sonar;
  if (!isFinite(s.min_range_m) || !isFinite(s.max_range_m) || s.min_range_m < 0.0f ||
      s.min_range_m >= s.max_range_m || !(s.step_rad > 0.0f)) {
    return ExplorerError::bad_sonar;
  }
  if (!(spec.vehicle.max_speed_mps > 0.0f) || !(spec.vehicle.radius_m > 0.0f)) {
    return ExplorerError::bad_vehicle;
  }
  grid_error = grid_.configure(geo);
  if (grid_error != GridConfigError::ok) return ExplorerError::bad_box;
  spec_ = spec;
  configured_ = true;
  beams_ = 0;
  steps_ = 0;
  return ExplorerError::ok;
}

void StandInCore::addBeam(const Beam& beam) {
  (void)beam;
  if (configured_) ++beams_;
}

void StandInCore::step(TimeUs now_us, const NavState& nav, std::uint32_t planner_iterations,
                       ExplorerOutput& out) {
  (void)now_us;
  (void)planner_iterations;
  ++steps_;
  out = ExplorerOutput{};
  out.surge_mps = 0.0f;
  out.heading_rad = isFinite(nav.yaw_rad) ? nav.yaw_rad : 0.0f;
  out.depth_m = spec_.depth_m;
  out.sonar_sector_centre_rad = 0.0f;
  out.phase = configured_ ? ExplorerPhase::searching : ExplorerPhase::idle;
}

}  // namespace uvp::exec
