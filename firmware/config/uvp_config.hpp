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
// Largest region-growth radius of the surface normal estimate, in cells (bounds its work list).
inline constexpr std::int32_t kMaxNormalDepthCells = 8;
// Viewpoints remembered as reached, so that one the map cannot resolve is not chosen forever
// (ring: the oldest is forgotten when full, and counted).
inline constexpr std::size_t kMaxVisitedViewpoints = 128;

// --- Motion planning -------------------------------------------------------------------------
inline constexpr std::size_t kMaxTreeNodes = 8192;   // RRT* node pool
inline constexpr std::size_t kMaxPathPoints = 256;   // waypoints of one planned path

}  // namespace uvp::config

// --- CAN bus (hal/, protocols/) ---------------------------------------------------------------
namespace uvp::config {
// Acceptance filters one CAN endpoint accepts (SocketCAN allows many more; we need ~10).
inline constexpr std::size_t kCanMaxFilters = 32;
// Frames queued per in-process endpoint before a sender is refused (about 1 s of all traffic).
inline constexpr std::size_t kCanInProcessQueueDepth = 256;
// Endpoints one in-process hub connects (firmware, nav, head, autopilot, topside, spare).
inline constexpr std::size_t kCanInProcessMaxEndpoints = 8;
// Frames the SocketCAN backend keeps for a later retry when the kernel says EAGAIN/ENOBUFS.
inline constexpr std::size_t kCanTxRetryDepth = 32;
// Datagrams one receive() call reads at most (error frames are consumed on the way).
inline constexpr std::size_t kCanMaxReadsPerReceive = 8;
}  // namespace uvp::config
