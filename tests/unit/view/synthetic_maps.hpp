// Synthetic labelled maps for the view-planning tests, painted directly with Grid::setLabel
// (the map update from sonar beams is another unit and is not used here).
#pragma once

#include <cmath>

#include "firmware/core/common/grid.hpp"

namespace uvp::test {

// Evidence a painted cell carries, as if the sonar had seen it this often (the map unit's
// counters): viewpoint validity asks for well-observed water, normals weight water by it.
inline constexpr std::uint16_t kPaintedObservations = 10;

// Sets a label together with counters and flags consistent with it.
inline void paint(Grid& grid, const CellCoord& c, CellLabel label) {
  Cell& k = grid.cell(c);
  k.empty_count = label == CellLabel::empty ? kPaintedObservations : 0;
  k.occupied_count = isObstacle(label) ? kPaintedObservations : 0;
  k.flags = 0;
  if (label == CellLabel::viewed) k.flags |= kCellCameraSeen;
  if (label == CellLabel::occluded || label == CellLabel::occplane) k.flags |= kCellOccluded;
  grid.setLabel(c, label);
}

// Configures `grid` as a square box of side_m metres with its south-west corner at origin.
inline bool makeBox(Grid& grid, float side_m, float resolution_m, Vec2f origin = Vec2f(0, 0)) {
  GridGeometry geo;
  if (GridGeometry::make(origin, Vec2f(side_m, side_m), resolution_m, geo) != GridConfigError::ok) {
    return false;
  }
  return grid.configure(geo) == GridConfigError::ok;
}

inline void fill(Grid& grid, CellLabel label) {
  const GridGeometry& g = grid.geometry();
  for (std::int32_t n = 0; n < g.cells_north; ++n) {
    for (std::int32_t e = 0; e < g.cells_east; ++e) paint(grid, CellCoord{n, e}, label);
  }
}

// Inclusive cell rectangle.
inline void paintRect(Grid& grid, std::int32_t n0, std::int32_t e0, std::int32_t n1,
                      std::int32_t e1, CellLabel label) {
  for (std::int32_t n = n0; n <= n1; ++n) {
    for (std::int32_t e = e0; e <= e1; ++e) {
      const CellCoord c{n, e};
      if (grid.geometry().inBounds(c)) paint(grid, c, label);
    }
  }
}

// A straight wall through point p0_ne with outward unit normal n_ne: cells whose centre lies in
// front (n . (c - p0) >= 0) are empty, those within thickness_m behind are occupied, the rest
// occluded. Returns nothing; the wall is the half-plane boundary.
inline void paintHalfPlaneWall(Grid& grid, const Vec2f& p0_ne, const Vec2f& n_ne,
                               float thickness_m) {
  const GridGeometry& g = grid.geometry();
  for (std::int32_t n = 0; n < g.cells_north; ++n) {
    for (std::int32_t e = 0; e < g.cells_east; ++e) {
      const CellCoord c{n, e};
      const float s = n_ne.dot(g.centreOf(c) - p0_ne);
      CellLabel l = CellLabel::empty;
      if (s < 0.0f) l = s >= -thickness_m ? CellLabel::occupied : CellLabel::occluded;
      paint(grid, c, l);
    }
  }
}

// Turns every occluded cell with an empty 4- or 8-neighbour into occplane, as the map unit does.
inline void markOccplane(Grid& grid) {
  const GridGeometry& g = grid.geometry();
  for (std::int32_t n = 0; n < g.cells_north; ++n) {
    for (std::int32_t e = 0; e < g.cells_east; ++e) {
      const CellCoord c{n, e};
      if (grid.label(c) != CellLabel::occluded) continue;
      bool touches = false;
      for (int dn = -1; dn <= 1; ++dn) {
        for (int de = -1; de <= 1; ++de) {
          if (grid.label(CellCoord{n + dn, e + de}) == CellLabel::empty) touches = true;
        }
      }
      if (touches) paint(grid, c, CellLabel::occplane);
    }
  }
}

inline float angleBetweenDeg(const Vec2f& a, const Vec2f& b) {
  const float c = a.normalized().dot(b.normalized());
  return radToDeg(std::acos(std::fmax(-1.0f, std::fmin(1.0f, c))));
}

}  // namespace uvp::test
