// Compiles beam_ring.hpp under the firmware flag set (header-only class).
#include "firmware/core/map/beam_ring.hpp"

namespace uvp {
static_assert(BeamRing::capacity() == config::kBeamRingCapacity, "ring sized from the config");
}  // namespace uvp
