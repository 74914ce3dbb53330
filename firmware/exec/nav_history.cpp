#include "firmware/exec/nav_history.hpp"

namespace uvp::exec {

namespace {
bool finiteState(const NavState& s) {
  return isFinite(s.north_m) && isFinite(s.east_m) && isFinite(s.depth_m) && isFinite(s.yaw_rad) &&
         isFinite(s.roll_rad) && isFinite(s.pitch_rad) && isFinite(s.surge_mps);
}
float lerp(float a, float b, float f) { return a + (b - a) * f; }
float lerpAngle(float a, float b, float f) { return wrapPi(a + wrapPi(b - a) * f); }
}  // namespace

bool NavHistory::push(const NavState& s) {
  if (!finiteState(s) || (count_ > 0 && s.time_us <= newest().time_us)) {
    ++refused_;
    return false;
  }
  if (count_ < kNavHistoryDepth) {
    items_[(head_ + count_) % kNavHistoryDepth] = s;
    ++count_;
  } else {
    items_[head_] = s;  // overwrite the oldest
    head_ = (head_ + 1) % kNavHistoryDepth;
  }
  return true;
}

NavLookup NavHistory::poseAt(TimeUs t_us, TimeUs max_hold_us, NavState& out) const {
  if (count_ == 0) return NavLookup::empty;
  const NavState& last = newest();
  if (t_us >= last.time_us) {
    if (t_us - last.time_us > max_hold_us) return NavLookup::too_new;
    out = last;
    out.time_us = t_us;
    return NavLookup::held_newest;
  }
  if (t_us < at(0).time_us) return NavLookup::too_old;
  // Newest first: pings are usually recent. Bound: count_ - 1 <= depth.
  for (std::size_t k = count_ - 1; k > 0; --k) {
    const NavState& b = at(k);
    const NavState& a = at(k - 1);
    if (t_us >= a.time_us && t_us <= b.time_us) {
      const float f = static_cast<float>(t_us - a.time_us) / static_cast<float>(b.time_us - a.time_us);
      out.time_us = t_us;
      out.north_m = lerp(a.north_m, b.north_m, f);
      out.east_m = lerp(a.east_m, b.east_m, f);
      out.depth_m = lerp(a.depth_m, b.depth_m, f);
      out.surge_mps = lerp(a.surge_mps, b.surge_mps, f);
      out.yaw_rad = lerpAngle(a.yaw_rad, b.yaw_rad, f);
      out.roll_rad = lerpAngle(a.roll_rad, b.roll_rad, f);
      out.pitch_rad = lerpAngle(a.pitch_rad, b.pitch_rad, f);
      return NavLookup::interpolated;
    }
  }
  return NavLookup::too_old;  // not reached: t is within [oldest, newest)
}

}  // namespace uvp::exec
