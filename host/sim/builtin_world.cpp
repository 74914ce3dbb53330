// The built-in default world: a verbatim copy of ../shared/worlds/single-block.yaml, loaded by the
// same loader as a file (a unit test checks that both load to the same world).
#include "host/sim/world.hpp"

namespace uvp::sim {

const char* builtinWorldYaml() {
  return R"yaml(version: 1
name: single-block
area: {origin: [-20, -20], size: [40, 40], resolution: 0.5}
depth: 1.5
start: {north: -15, east: 0, yaw: 0}
camera: right
structures:
  - name: block-1
    polygon: [[0, -5], [6, -5], [6, 5], [0, 5]]
)yaml";
}

World builtinWorld() { return loadWorldText(builtinWorldYaml(), "<built-in single-block>"); }

}  // namespace uvp::sim
