#include "host/sim/autonomy.hpp"

namespace uvp::sim {
Autonomy::~Autonomy() = default;
}  // namespace uvp::sim
