// Surface normal of a map cell, as the paper estimates it: the direction from the target cell to
// the centre of gravity of the empty cells found by a depth-limited region growth around it.
//
// Region growth (no recursion, a fixed work list on the stack):
//   - seeds: the empty cells among the target's 8 neighbours;
//   - growth: from an empty cell to its empty 4-neighbours. 4-connectivity so that the growth
//     cannot slip diagonally through a thin 8-connected wall and pick up empty cells on the far
//     side, which would bend the normal;
//   - depth: a cell is accepted only if its centre lies within `depth_cells` cells (Euclidean) of
//     the target's centre. A disc rather than a step count, because a step-limited region is a
//     diamond whose half-centroids lean toward its corners. Measured on rasterised straight walls
//     at depth 4 (14 orientations, 4 offsets each): disc, worst mean error 2.7 deg and worst
//     single cell 5.6 deg (test VIEW-N01); step-limited diamond, 4.4 deg and 13.4 deg.
// Only empty cells are grown through; unseen, occluded and obstacle cells stop the growth, so
// the normal points toward water the sonar has seen, never into unknown space.
#pragma once

#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/grid.hpp"

namespace uvp {

inline constexpr std::int32_t kDefaultNormalDepthCells = 4;

enum class NormalStatus : std::uint8_t {
  ok = 0,
  out_of_bounds,       // the target cell is outside the grid
  bad_depth,           // depth_cells outside 1..config::kMaxNormalDepthCells
  no_empty_cells,      // no empty cell reachable: an interior cell, or nothing seen around it
  ambiguous,           // empty cells all around (e.g. a lone cell): their centroid is the cell itself
};
const char* describe(NormalStatus s);

struct NormalResult {
  NormalStatus status = NormalStatus::no_empty_cells;
  Vec2f normal_ne{0.0f, 0.0f};  // unit vector (north, east) when status == ok, else zero
  std::int32_t empty_cells = 0; // cells in the grown region
};

// Estimates the normal at `target`. O(depth_cells^2), at most (2*kMaxNormalDepthCells+1)^2 cells
// visited. Cannot crash; every failure is a status. Pure function: thread-safe on a grid that is
// not being written.
NormalResult estimateSurfaceNormal(const Grid& grid, const CellCoord& target,
                                   std::int32_t depth_cells = kDefaultNormalDepthCells);

}  // namespace uvp
