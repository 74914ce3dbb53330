// --tune KEY=VALUE for the in-process firmware: sets one field of the Explorer's tuning
// (firmware/core/mission/explorer.hpp, ExplorerTuning) before the mission is configured, so that
// a sensitivity campaign (host/sim/doc/views-ceiling.md) runs from the command line instead of an
// edited and rebuilt default. Only plain numeric fields are offered; each key is the field's name
// as written in ExplorerTuning (unit's own parameters as `unit.field`), values in the field's
// unit (metres, radians, seconds as the name says). The firmware still checks what it is given:
// a value it refuses ends the mission as a fault with its reason (bad_tuning).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "firmware/core/mission/explorer.hpp"

namespace uvp::sim {

using TuneSetting = std::pair<std::string, double>;  // key, value

// Applies `settings` in order to `tuning`. Returns "" or a message that names the first bad key
// (unknown, or a count field given a value that is not a whole number >= 0) and lists the keys.
std::string applyTuning(const std::vector<TuneSetting>& settings, ExplorerTuning& tuning);

// The keys applyTuning knows, in the order they are listed in messages.
std::vector<std::string> tuningKeys();

}  // namespace uvp::sim
