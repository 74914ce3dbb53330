// Joining a planned path from where the vehicle is now.
//
// A plan starts where the vehicle was when planning began (or at the escape point of MIS-07).
// The vehicle goes on flying the previous path while the new one is planned, so by the time the
// new path is adopted it may be metres away from the path's first point, and the straight line
// back to it has never been checked: in one simulated mission that line crossed a block's
// corner. joinPathFrom connects the vehicle to the path through a checked motion.
//
// No allocation, no recursion. O(points * length / resolution).
#pragma once

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/plan/path.hpp"
#include "firmware/core/plan/risk_map.hpp"

namespace uvp {

enum class JoinResult : std::uint8_t {
  at_start = 0,  // `from` is the path's first point (within kJoinAtStartM): path unchanged
  joined,        // out = from, then the path from its cheapest validly reachable waypoint on
  no_valid_join, // no waypoint can be reached from `from` by a valid motion: out untouched
  bad_input,     // empty path, non-finite `from`: out untouched
};
const char* describe(JoinResult r);

// `from` closer than this to the path's first point counts as on it [m].
inline constexpr float kJoinAtStartM = 0.05f;

// Chooses the waypoint j that minimises segmentCost(from, p_j) + the path's cost from j to its
// end, among those with motionValid(from, p_j) on `map` (ties: the later waypoint). `path` must
// be valid on `map` (the planner's best path on the same revision). out.cost is the new sum of
// segmentCost. out may alias path.
JoinResult joinPathFrom(const RiskMap& map, const Vec2f& from_ne, const Path& path, Path& out);

}  // namespace uvp
