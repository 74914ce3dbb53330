#include "firmware/core/plan/path_join.hpp"

#include <limits>

namespace uvp {

const char* describe(JoinResult r) {
  switch (r) {
    case JoinResult::at_start: return "the vehicle is at the path's start";
    case JoinResult::joined: return "joined the path from the vehicle by a valid motion";
    case JoinResult::no_valid_join: return "no waypoint of the path is reachable by a valid motion";
    case JoinResult::bad_input: return "empty path or non-finite position";
  }
  return "invalid join result";
}

JoinResult joinPathFrom(const RiskMap& map, const Vec2f& from_ne, const Path& path, Path& out) {
  const std::size_t n = path.points_ne.size();
  if (n == 0 || !isFinite(from_ne)) return JoinResult::bad_input;
  if ((path.points_ne[0] - from_ne).norm() <= kJoinAtStartM) {
    if (&out != &path) out = path;
    return JoinResult::at_start;
  }
  // Backwards: the tail cost from waypoint j to the end grows by one segment per step.
  std::size_t best_j = n;
  float best_total = std::numeric_limits<float>::infinity();
  float tail = 0.0f;
  const std::size_t capacity = path.points_ne.capacity();
  for (std::size_t j = n; j-- > 0;) {  // bound: n
    if (j + 1 < n) tail += map.edgeCost(path.points_ne[j], path.points_ne[j + 1]);
    // The joined path holds from + points j..n-1.
    if (n - j + 1 > capacity) continue;
    // cost >= length: a join that cannot win is not integrated.
    if (!((path.points_ne[j] - from_ne).norm() + tail < best_total)) continue;
    const float total = map.edgeCost(from_ne, path.points_ne[j]) + tail;
    if (!(total < best_total)) continue;
    if (!map.motionValid(from_ne, path.points_ne[j])) continue;
    best_total = total;
    best_j = j;
  }
  if (best_j >= n) return JoinResult::no_valid_join;
  // Built apart and then copied, because out may alias path.
  Path joined;
  (void)joined.points_ne.push_back(from_ne);  // n - best_j + 1 <= capacity: all fit
  for (std::size_t j = best_j; j < n; ++j) (void)joined.points_ne.push_back(path.points_ne[j]);
  joined.cost = best_total;
  out = joined;
  return JoinResult::joined;
}

}  // namespace uvp
