// Test maps for the planner tests: labels are set on a uvp::Grid directly (no sonar).
#pragma once

#include <cmath>

#include "firmware/core/common/grid.hpp"

namespace uvp::test {

// Configures `grid` as a box with south-west corner `origin` and size `size` (north, east) [m].
inline bool makeBox(Grid& grid, const Vec2f& origin, const Vec2f& size, float res) {
  GridGeometry geo;
  if (GridGeometry::make(origin, size, res, geo) != GridConfigError::ok) return false;
  return grid.configure(geo) == GridConfigError::ok;
}

// Labels every cell whose centre lies in [lo, hi] (north, east) [m].
inline void fillRect(Grid& grid, const Vec2f& lo, const Vec2f& hi, CellLabel label) {
  const GridGeometry& g = grid.geometry();
  for (std::int32_t n = 0; n < g.cells_north; ++n) {
    for (std::int32_t e = 0; e < g.cells_east; ++e) {
      const Vec2f c = g.centreOf(CellCoord{n, e});
      if (c.x() >= lo.x() && c.x() <= hi.x() && c.y() >= lo.y() && c.y() <= hi.y()) {
        grid.setLabel(CellCoord{n, e}, label);
      }
    }
  }
}

// Brute-force distance from p to the closed square of cell c.
inline float distToCell(const GridGeometry& g, const CellCoord& c, const Vec2f& p) {
  const float res = g.resolution_m;
  const Vec2f lo = g.origin_ne + Vec2f(static_cast<float>(c.north) * res, static_cast<float>(c.east) * res);
  const Vec2f hi = lo + Vec2f(res, res);
  const float dx = p.x() < lo.x() ? lo.x() - p.x() : (p.x() > hi.x() ? p.x() - hi.x() : 0.0f);
  const float dy = p.y() < lo.y() ? lo.y() - p.y() : (p.y() > hi.y() ? p.y() - hi.y() : 0.0f);
  return std::sqrt(dx * dx + dy * dy);
}

// Brute-force distance from p to the nearest obstacle square (large if none).
inline float bruteClearance(const Grid& grid, const Vec2f& p) {
  const GridGeometry& g = grid.geometry();
  float best = 1.0e9f;
  for (std::int32_t n = 0; n < g.cells_north; ++n) {
    for (std::int32_t e = 0; e < g.cells_east; ++e) {
      if (!isObstacle(grid.label(CellCoord{n, e}))) continue;
      const float d = distToCell(g, CellCoord{n, e}, p);
      if (d < best) best = d;
    }
  }
  return best;
}

// Small deterministic generator for test inputs.
struct TestRng {
  std::uint32_t s = 12345u;
  std::uint32_t next() {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  }
  float uniform(float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(next() >> 8) * (1.0f / 16777216.0f);
  }
};

}  // namespace uvp::test
