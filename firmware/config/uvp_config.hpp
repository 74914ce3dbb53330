// Every compile-time capacity of the firmware, in one place.
//
// All firmware state is sized from these constants and allocated statically before the first
// control tick. Worst-case memory is the sum reported by `uvp-bench --only cycle`
// (memory.static_bytes). Change a capacity here, nowhere else.
#pragma once

#include <cstddef>
#include <cstdint>

namespace uvp::config {

// --- Map -------------------------------------------------------------------------------------
// Largest bounding box the vehicle accepts, in cells (e.g. 400 x 400 cells = 200 m x 200 m at
// 0.5 m). A run-time box that does not fit is refused at configuration.
inline constexpr std::int32_t kMaxGridCells = 400 * 400;
// Longest side of the box in cells; bounds ray traversal and region growth loops.
inline constexpr std::int32_t kMaxGridSideCells = 1024;

// --- Sonar beams -----------------------------------------------------------------------------
// Beams buffered between the bus thread and the core (power of two). At ~27 beams/s this is
// more than 9 s of sonar data; when full the oldest beam is overwritten and counted.
inline constexpr std::size_t kBeamRingCapacity = 256;

// --- View planning ---------------------------------------------------------------------------
inline constexpr std::size_t kMaxViewpoints = 512;   // candidates kept after merging
inline constexpr std::size_t kMaxStructures = 64;    // connected objects tracked

// --- Motion planning -------------------------------------------------------------------------
inline constexpr std::size_t kMaxTreeNodes = 8192;   // RRT* node pool
inline constexpr std::size_t kMaxPathPoints = 256;   // waypoints of one planned path

}  // namespace uvp::config
