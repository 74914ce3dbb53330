// Next-best-view selection (Vidal et al. 2017, Eq. 3), object first, without flicker.
//
// Cost of viewpoint v seen from the vehicle pose p (Eq. 3):
//   cost(v) = |v.position - p.position| + D * (|bearing| + |heading|) / pi
//   bearing = direction from the vehicle to v in the vehicle's own frame (0 straight ahead),
//   heading = v.heading - p.yaw, both wrapped to [-pi, pi).
// The angles are divided by pi so each penalty lies in [0, 1] and D reads as "metres a full
// turn-around is worth": viewpoints ahead and already aligned are preferred, as the paper says.
//
// Policy, each select():
//   1. a viewpoint chosen earlier is kept while the new set holds a match (same kind, within
//      match_radius_m, heading within match_heading_rad): the match is returned and adopted
//      (it is the freshly validated instance); a choice that has no match was invalidated or
//      resolved and is dropped;
//   2. otherwise, the structure being worked on (the one holding the anchor cell of the last
//      choice, looked up again in the new object map) is finished first: the cheapest of its
//      viewpoints is chosen;
//   3. when it has none left, the nearest structure with work left (smallest Euclidean distance
//      from the vehicle to one of its viewpoints) is chosen, and its cheapest viewpoint;
//   4. "complete" when no viewpoint is left. Viewpoints within tabu_radius_m (same kind, heading
//      within match_heading_rad) of one already reached (markReached) do not count, so a
//      viewpoint the map cannot resolve is visited once, not forever.
//
// Complexity: O(viewpoints * (1 + visited)), at most 512 * 128 comparisons.
// Thread-safety: not thread-safe; one owner. Allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/view/object_map.hpp"
#include "firmware/core/view/viewpoints.hpp"

namespace uvp {

struct NbvParams {
  // D of Eq. 3: a viewpoint straight behind, needing a half turn, costs as much as one 2*D
  // metres further away. 5 m: at 0.4 m/s and 20 deg/s, a half turn (~9 s) is worth ~4 m of travel.
  float angle_weight_m = 5.0f;
  float match_radius_m = 1.5f;              // same as the generator's merge radius
  float match_heading_rad = degToRad(45.0f);
  float tabu_radius_m = 1.0f;               // a reached viewpoint blocks its neighbourhood
};

enum class NbvParamsError : std::uint8_t { ok = 0, not_finite_or_negative };
const char* describe(NbvParamsError e);

enum class NbvStatus : std::uint8_t {
  chosen = 0,  // `index` and `viewpoint` are the next best view
  complete,    // no viewpoint left: the inspection is finished
};
const char* describe(NbvStatus s);

struct NbvResult {
  NbvStatus status = NbvStatus::complete;
  std::size_t index = 0;     // into the set passed to select() (when chosen)
  Viewpoint viewpoint{};     // copy of set[index] (when chosen)
  float cost = 0.0f;         // Eq. 3 cost of the choice from the pose given
  bool kept = false;         // true when the previous choice was kept (rule 1)
  bool switched_structure = false;  // true when rule 3 moved on to another structure
};

// Eq. 3 cost. Pure, O(1). A vehicle standing on the viewpoint has bearing 0.
float viewpointCost(const Pose2& pose, const Viewpoint& vp, float angle_weight_m);

class NextBestView {
 public:
  NbvParamsError configure(const NbvParams& params);
  const NbvParams& params() const { return params_; }

  // Chooses the next best view from `set` (a generator output for the current map) and the
  // object map it was generated with. Cannot fail: an empty set answers complete.
  NbvResult select(const Pose2& pose, const ViewpointSet& set, const ObjectMap& objects);

  // The vehicle reached the current choice: remember `visited` -- the viewpoint it actually flew
  // to, which may differ from current() when the choice crept after it was planned -- as
  // visited and choose afresh next time (still on the same structure). No-op without a current
  // choice.
  void markReached(const Viewpoint& visited);
  // The current choice cannot be reached (the path planner found no path within its budget):
  // it is remembered like a reached one, so it is not chosen again, and counted. No-op without a
  // current choice.
  void markUnreachable();
  // Forgets the current choice, the structure being worked on and every visited viewpoint.
  void reset();

  // True when `v` lies within tabu_radius_m of a viewpoint already reached or given up.
  bool isTabu(const Viewpoint& v) const;
  bool hasChoice() const { return has_choice_; }
  const Viewpoint& current() const { return current_; }
  std::size_t visitedCount() const { return visited_count_; }
  // The viewpoint remembered last (reached or given up); nullptr before the first.
  const Viewpoint* lastVisited() const {
    if (visited_count_ == 0) return nullptr;
    return &visited_[(visited_next_ + config::kMaxVisitedViewpoints - 1) % config::kMaxVisitedViewpoints];
  }
  // Visited viewpoints forgotten because the ring was full.
  std::uint32_t visitedOverflow() const { return visited_overflow_; }
  std::uint32_t unreachableCount() const { return unreachable_count_; }

 private:
  bool matches(const Viewpoint& a, const Viewpoint& b, float radius_m) const;
  void remember(const Viewpoint& v);

  NbvParams params_{};
  bool has_choice_ = false;
  Viewpoint current_{};
  bool has_anchor_ = false;
  CellCoord anchor_{};
  Viewpoint visited_[config::kMaxVisitedViewpoints]{};
  std::size_t visited_count_ = 0;
  std::size_t visited_next_ = 0;  // ring write position
  std::uint32_t visited_overflow_ = 0;
  std::uint32_t unreachable_count_ = 0;
};

}  // namespace uvp
