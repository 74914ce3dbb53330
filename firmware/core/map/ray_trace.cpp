#include "firmware/core/map/ray_trace.hpp"

namespace uvp {

const char* describe(TraceStatus s) {
  switch (s) {
    case TraceStatus::ok: return "ok";
    case TraceStatus::missed_box: return "segment does not meet the box";
    case TraceStatus::non_finite: return "refused: non-finite endpoint";
    case TraceStatus::out_of_range: return "refused: endpoint absurdly far from the box";
    case TraceStatus::no_grid: return "refused: grid has no cells";
  }
  return "invalid status";
}

}  // namespace uvp
