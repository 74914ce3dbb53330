// uvp-fw --self-check: a quick built-in test without a CAN interface.
//
// Wires a FlightApp to an in-process hub with a manual clock, a BenchPeer on the other
// endpoint, and runs a short scripted mission: heartbeat from the first tick, configure and
// start accepted, setpoints and servo commands every tick, a navigation dropout answered by zero
// surge and the nav fault bit, recovery, a forged command refused, and zero heap allocations
// during the steady-state ticks. Writes one line per check to `report` (NUL-terminated, at
// most `cap` bytes). Returns true when all checks pass.
// Uses about 400 KB of static storage (hub, app); call once, from one thread.
#pragma once

#include <cstddef>

#include "firmware/core/mission/explorer.hpp"
#include "firmware/exec/fw_config.hpp"

namespace uvp::exec {

bool runSelfCheck(MissionCore& core, const FwConfig& config, char* report, std::size_t cap);

}  // namespace uvp::exec
