// StandInCore: a MissionCore that holds station, for uvp-fw builds without the lead's Explorer.
//
// Why it exists: uvp-fw, its self-check and its vcan tests must run before the real
// uvp::Explorer lands. This core accepts and checks a mission spec exactly like a real core must
// (the grid box through GridGeometry::make, depth, ranges), counts the beams it is given, and
// answers every step with zero surge, the current heading, the mission depth and a forward
// sonar sector. It never drives the vehicle anywhere. uvp-fw uses it only when the build has
// no Explorer (see CMakeLists.txt, UVP_FW_HAVE_EXPLORER).
// No allocation after construction (the grid is inside the object). Not thread-safe.
#pragma once

#include <cstdint>

#include "firmware/core/mission/explorer.hpp"

namespace uvp::exec {

class StandInCore final : public MissionCore {
 public:
  ExplorerError configure(const MissionSpec& spec, GridConfigError& grid_error) override;
  void addBeam(const Beam& beam) override;
  void step(TimeUs now_us, const NavState& nav, std::uint32_t planner_iterations,
            ExplorerOutput& out) override;
  const Grid& grid() const override { return grid_; }

  std::uint32_t beams() const { return beams_; }
  std::uint32_t steps() const { return steps_; }

 private:
  Grid grid_{};
  MissionSpec spec_{};
  bool configured_ = false;
  std::uint32_t beams_ = 0;
  std::uint32_t steps_ = 0;
};

}  // namespace uvp::exec
