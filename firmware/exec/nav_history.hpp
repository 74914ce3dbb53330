// Bounded history of navigation states, to give each sonar ping the vehicle pose at ping time.
//
// A ring of the last kNavHistoryDepth states (by time of validity, oldest overwritten). poseAt(t)
// interpolates linearly between the two states around t (angles along the short arc), or, for
// a t slightly newer than the newest state, holds the newest (no extrapolation: a pose guessed
// forward is worse than one a few tens of ms old). Out-of-order states are refused and counted.
// No allocation; push O(1), poseAt O(depth). Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/core/common/geometry.hpp"

namespace uvp::exec {

// 16 states at 10 Hz: 1.6 s, more than any sonar latency (tens of ms).
inline constexpr std::size_t kNavHistoryDepth = 16;

enum class NavLookup : std::uint8_t {
  interpolated = 0,  // t inside the history
  held_newest,       // t after the newest state, within max_hold_us
  too_old,           // t before the oldest state
  too_new,           // t after the newest by more than max_hold_us
  empty,             // no state yet
};

class NavHistory {
 public:
  // Appends a state; refused (false, counted) if not newer than the newest or non-finite. O(1).
  bool push(const NavState& s);
  // Pose at time t_us (see above). `out` is written only for interpolated / held_newest. O(depth).
  NavLookup poseAt(TimeUs t_us, TimeUs max_hold_us, NavState& out) const;
  bool empty() const { return count_ == 0; }
  const NavState& newest() const { return items_[(head_ + count_ - 1) % kNavHistoryDepth]; }
  std::size_t size() const { return count_; }
  std::uint32_t refused() const { return refused_; }
  void clear() { head_ = count_ = 0; }

 private:
  const NavState& at(std::size_t i) const { return items_[(head_ + i) % kNavHistoryDepth]; }
  NavState items_[kNavHistoryDepth] = {};
  std::size_t head_ = 0;   // oldest
  std::size_t count_ = 0;
  std::uint32_t refused_ = 0;
};

}  // namespace uvp::exec
