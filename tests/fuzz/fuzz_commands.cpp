// fuzz_commands: arbitrary sequences of bus traffic into uvp::exec::FlightApp with the real
// uvp::Explorer core on the in-process bus, one control tick after every operation. The
// operations, the byte format and the executive's invariants are command_harness.hpp's; op 11
// here adds a round structure (centre, radius: any value) to what the peer's sonar sees (at
// most 8), so the Explorer maps, plans and flies.
//
// Each input runs up to 256 ticks of the real mission logic, so this target is deep and slow
// (a few hundred executions per second); fuzz_executive drives the same operations through a
// core whose answers are fuzzed, at thousands per second.
// Memory: the Explorer (about 3.5 MB) is static and reset by the mission configure.
// fuzz-libs: uvp_exec uvp_mission uvp_hal uvp_protocols
#include "tests/fuzz/command_harness.hpp"

using namespace uvp;

namespace {

// Operations (= control ticks) per input: 256 ticks = 25.6 s of mission, enough for the initial
// scan turn and the first planned legs.
constexpr int kMaxOps = 256;

Explorer g_explorer;

void addStructure(fuzz::commands::Rig& r, fuzz::Reader& in) {
  exec::BenchPeer::Circle c;
  c.centre_ne = Vec2f(in.value(-40.0f, 40.0f), in.value(-40.0f, 40.0f));
  c.radius_m = in.value(0.0f, 10.0f);
  if (!r.peer.scene.full()) (void)r.peer.scene.push_back(c);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::commands::Hooks hooks;
  hooks.core_op = addStructure;
  fuzz::commands::runInput(g_explorer, data, size, kMaxOps, hooks);
  return 0;
}
