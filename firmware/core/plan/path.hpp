// A planned path: waypoints from the start to the goal and its cost (risk integral).
#pragma once

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/static_vector.hpp"

namespace uvp {

struct Path {
  // Waypoints (north_m, east_m), first = start, last = goal. Empty = no path.
  StaticVector<Vec2f, config::kMaxPathPoints> points_ne{};
  // Sum over the segments of RiskMap::segmentCost: integral of (1 + k * risk) ds [m].
  float cost = 0.0f;

  void clear() {
    points_ne.clear();
    cost = 0.0f;
  }
  bool empty() const { return points_ne.empty(); }
  // Geometric length [m]. O(points).
  float lengthM() const {
    float len = 0.0f;
    for (std::size_t i = 1; i < points_ne.size(); ++i) {
      len += (points_ne[i] - points_ne[i - 1]).norm();
    }
    return len;
  }
};

}  // namespace uvp
