// A rectangular block [n0, n1] x [e0, e1] (north, east) for the mission tests: distance to it
// and an ideal sonar ray against it (slab intersection).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "firmware/core/common/geometry.hpp"

namespace uvp::test {

struct Block {
  float n0, n1, e0, e1;
  // Distance from p to the block (0 inside).
  float distance(const Vec2f& p) const {
    const float dn = std::max({n0 - p.x(), 0.0f, p.x() - n1});
    const float de = std::max({e0 - p.y(), 0.0f, p.y() - e1});
    return std::hypot(dn, de);
  }
  // Range along dir from p to the block, or a negative value when missed.
  float raycast(const Vec2f& p, const Vec2f& dir) const {
    float t0 = 0.0f, t1 = 1e9f;
    const float lo[2] = {n0, e0}, hi[2] = {n1, e1};
    for (int a = 0; a < 2; ++a) {
      if (std::fabs(dir[a]) < 1e-9f) {
        if (p[a] < lo[a] || p[a] > hi[a]) return -1.0f;
        continue;
      }
      float ta = (lo[a] - p[a]) / dir[a], tb = (hi[a] - p[a]) / dir[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return -1.0f;
    }
    return t0;
  }
};

}  // namespace uvp::test
