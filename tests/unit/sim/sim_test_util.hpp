// Helpers shared by the simulator's unit tests.
#pragma once

#include <string>

#include "host/sim/world.hpp"

namespace uvp::sim::test {

// Directory of the sample worlds (tests/sim/worlds, copies of ../shared/worlds), set by CMake.
inline std::string worldsDir() { return UVP_SIM_WORLDS_DIR; }

// A small valid world; `extra` is appended as further top-level YAML.
inline std::string minimalWorld(const std::string& structures =
                                    "structures:\n  - name: b\n    polygon: [[0, -5], [6, -5], [6, 5], [0, 5]]\n",
                                const std::string& extra = "",
                                const std::string& start = "start: {north: -15, east: 0, yaw: 0}\n",
                                const std::string& area = "area: {origin: [-20, -20], size: [40, 40], resolution: 0.5}\n") {
  return "version: 1\nname: t\n" + area + "depth: 1.5\n" + start + "camera: right\n" + structures + extra;
}

}  // namespace uvp::sim::test
