#include "firmware/core/control/los_controller.hpp"

#include <cmath>

namespace uvp {

namespace {
constexpr float kMergeM = 1.0e-3f;  // waypoints closer than this are one
float clampF(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }
float absF(float v) { return v < 0.0f ? -v : v; }
}  // namespace

const char* describe(LosStatus s) {
  switch (s) {
    case LosStatus::idle: return "idle";
    case LosStatus::following: return "following";
    case LosStatus::final_turn: return "final_turn";
    case LosStatus::reached: return "reached";
    case LosStatus::failed: return "failed";
  }
  return "invalid status";
}

const char* describe(LosError e) {
  switch (e) {
    case LosError::ok: return "ok";
    case LosError::empty_path: return "path has no waypoint";
    case LosError::non_finite: return "path waypoint not finite";
    case LosError::bad_params: return "LOS parameters out of range";
  }
  return "invalid error code";
}

const char* describe(LosFailure f) {
  switch (f) {
    case LosFailure::none: return "none";
    case LosFailure::no_progress: return "no progress along the path within the timeout";
    case LosFailure::off_track: return "too far from the path";
    case LosFailure::turn_timeout: return "final turn not completed within the timeout";
  }
  return "invalid failure";
}

LosError LosController::setParams(const LosParams& p) {
  const float v[] = {p.lookahead_m,         p.max_speed_mps,        p.min_speed_mps,
                     p.turn_in_place_rad,   p.corner_full_slow_rad, p.corner_lookahead_m,
                     p.approach_m,          p.position_tolerance_m, p.heading_tolerance_rad,
                     p.integral_gain,       p.progress_timeout_s,   p.progress_min_m,
                     p.final_turn_timeout_s, p.max_cross_track_m};
  for (float x : v) {
    if (!std::isfinite(x) || x < 0.0f) return LosError::bad_params;
  }
  if (p.lookahead_m <= 0.0f || p.max_speed_mps <= 0.0f || p.min_speed_mps > p.max_speed_mps ||
      p.turn_in_place_rad <= 0.0f || p.corner_full_slow_rad <= 0.0f ||
      p.position_tolerance_m <= 0.0f || p.heading_tolerance_rad <= 0.0f ||
      p.progress_timeout_s <= 0.0f || p.final_turn_timeout_s <= 0.0f ||
      p.max_cross_track_m <= 0.0f) {
    return LosError::bad_params;
  }
  params_ = p;
  return LosError::ok;
}

void LosController::stop() {
  status_ = LosStatus::idle;
  failure_ = LosFailure::none;
}

LosError LosController::follow(const Path& path, float final_heading_rad, const PivotMask* pivots) {
  status_ = LosStatus::idle;
  failure_ = LosFailure::none;
  if (path.points_ne.empty()) return LosError::empty_path;
  for (const Vec2f& p : path.points_ne) {
    if (!isFinite(p)) return LosError::non_finite;
  }
  if (std::isinf(final_heading_rad)) return LosError::non_finite;
  points_.clear();
  arc_m_.clear();
  pivots_.reset();
  for (std::size_t k = 0; k < path.points_ne.size(); ++k) {  // bound: the path's capacity
    const Vec2f& p = path.points_ne[k];
    const bool pivot = pivots != nullptr && (*pivots)[k];
    if (!points_.empty() && (p - points_.back()).norm() < kMergeM) {
      if (pivot) pivots_[points_.size() - 1] = true;  // merged into the waypoint kept
      continue;
    }
    if (pivot) pivots_[points_.size()] = true;
    const float arc = points_.empty() ? 0.0f : arc_m_.back() + (p - points_.back()).norm();
    (void)points_.push_back(p);  // cannot fail: same capacity as the path
    (void)arc_m_.push_back(arc);
  }
  has_final_heading_ = std::isfinite(final_heading_rad);
  final_heading_rad_ = has_final_heading_ ? wrapPi(final_heading_rad) : 0.0f;
  needs_anchor_ = points_.size() == 1;
  segment_ = 0;
  last_along_m_ = 0.0f;
  best_along_m_ = 0.0f;
  stall_s_ = 0.0f;
  turn_s_ = 0.0f;
  integral_ = 0.0f;
  pivot_turning_ = false;
  following_turn_asked_ = false;
  following_turn_sign_ = 0;
  status_ = LosStatus::following;
  return LosError::ok;
}

LosController::Projection LosController::project(const Vec2f& p, std::size_t last_segment) const {
  Projection best;
  best.segment = segment_;
  float best_d2 = -1.0f;
  const std::size_t last_seg = last_segment < points_.size() - 2 ? last_segment : points_.size() - 2;
  // Forward window: the vehicle cannot move farther than this between two updates.
  const float window_end = last_along_m_ + 2.0f * params_.lookahead_m + 10.0f;
  for (std::size_t j = segment_; j <= last_seg; ++j) {
    if (j > segment_ && arc_m_[j] > window_end) break;
    const Vec2f a = points_[j];
    const Vec2f ab = points_[j + 1] - a;
    const float len = arc_m_[j + 1] - arc_m_[j];
    const float t = clampF((p - a).dot(ab) / (len * len), 0.0f, 1.0f);
    const Vec2f q = a + t * ab;
    const float d2 = (p - q).squaredNorm();
    if (best_d2 < 0.0f || d2 < best_d2) {
      best_d2 = d2;
      best.segment = j;
      best.along_m = arc_m_[j] + t * len;
      const Vec2f dir = ab / len;
      const Vec2f starboard(-dir.y(), dir.x());
      best.cross_m = (p - q).dot(starboard);
    }
  }
  return best;
}

Vec2f LosController::pointAt(float along_m) const {
  const std::size_t n = points_.size();
  if (along_m >= arc_m_[n - 1]) return points_[n - 1];
  for (std::size_t j = segment_; j + 1 < n; ++j) {
    if (along_m <= arc_m_[j + 1]) {
      const float len = arc_m_[j + 1] - arc_m_[j];
      const float t = clampF((along_m - arc_m_[j]) / len, 0.0f, 1.0f);
      return points_[j] + t * (points_[j + 1] - points_[j]);
    }
  }
  return points_[n - 1];
}

float LosController::maxCornerAhead(float from_m, float to_m) const {
  float worst = 0.0f;
  for (std::size_t i = segment_ + 1; i + 1 < points_.size(); ++i) {
    if (arc_m_[i] > to_m) break;
    if (arc_m_[i] < from_m) continue;
    const float h_in = headingOf(points_[i] - points_[i - 1]);
    const float h_out = headingOf(points_[i + 1] - points_[i]);
    const float turn = absF(wrapPi(h_out - h_in));
    if (turn > worst) worst = turn;
  }
  return worst;
}

std::size_t LosController::nextPivot() const {
  for (std::size_t i = segment_ + 1; i + 1 < points_.size(); ++i) {  // bound: the path's points
    if (pivots_[i]) return i;
  }
  return 0;
}

bool LosController::turnInPlace(float heading_rad, const Pose2& pose, float dt_s, LosOutput& out) {
  out.heading_rad = heading_rad;
  out.surge_mps = 0.0f;
  const bool starting = turn_s_ <= 0.0f;
  turn_s_ += dt_s;
  const float error_rad = wrapPi(heading_rad - pose.yaw_rad);  // + = clockwise the shorter way
  if (absF(error_rad) <= params_.heading_tolerance_rad) return true;
  if (starting) turn_sign_ = longerWayAdvised(pose.position_ne, pose.yaw_rad, heading_rad, error_rad);
  leadTheLongerWay(turn_sign_, error_rad, pose.yaw_rad, out);
  if (turn_s_ > params_.final_turn_timeout_s) {
    status_ = LosStatus::failed;
    failure_ = LosFailure::turn_timeout;
  }
  return false;
}

int LosController::longerWayAdvised(const Vec2f& position_ne, float yaw_rad, float heading_rad,
                                    float error_rad) {
  if (advisor_ == nullptr) return 0;
  const int longer = error_rad >= 0.0f ? -1 : 1;
  return advisor_->preferredTurnSign(position_ne, yaw_rad, heading_rad) == longer ? longer : 0;
}

void LosController::leadTheLongerWay(int sign, float error_rad, float yaw_rad, LosOutput& out) const {
  if (sign == 0) return;
  // The way still to go in the turn's direction; beyond half a turn the shorter way to the
  // heading is the other one, so the set-point leads the yaw instead.
  float to_go_rad = static_cast<float>(sign) * error_rad;
  if (to_go_rad < 0.0f) to_go_rad += kTwoPi;
  if (to_go_rad > kPi) out.heading_rad = yaw_rad + static_cast<float>(sign) * kTurnLeadRad;
}

LosOutput LosController::finish(LosOutput out) {
  out.status = status_;
  out.failure = failure_;
  out.heading_rad = wrapPi(out.heading_rad);
  last_heading_rad_ = out.heading_rad;
  return out;
}

LosOutput LosController::update(const Pose2& pose, float dt_s) {
  LosOutput out;
  out.heading_rad = last_heading_rad_;
  if (!isFinite(pose.position_ne) || !std::isfinite(pose.yaw_rad) || !std::isfinite(dt_s) ||
      dt_s <= 0.0f) {
    out.input_rejected = true;
    return finish(out);
  }
  if (status_ == LosStatus::idle || status_ == LosStatus::failed) {
    out.heading_rad = (status_ == LosStatus::idle) ? pose.yaw_rad : last_heading_rad_;
    return finish(out);
  }
  if (needs_anchor_) {
    // One-waypoint path: join it from where the vehicle is now.
    const Vec2f target = points_[0];
    points_.clear();
    arc_m_.clear();
    (void)points_.push_back(pose.position_ne);
    (void)arc_m_.push_back(0.0f);
    if ((target - pose.position_ne).norm() >= kMergeM) {
      (void)points_.push_back(target);
      (void)arc_m_.push_back((target - pose.position_ne).norm());
    }
    needs_anchor_ = false;
  }
  const Vec2f& p = pose.position_ne;
  const Vec2f end = points_.back();
  const float total_m = arc_m_.back();
  const float dist_end = (end - p).norm();

  // A pivot ahead bounds the projection: the vehicle is on the legs before it until it has
  // turned there, however close the next leg passes.
  const std::size_t pivot = points_.size() >= 2 ? nextPivot() : 0;
  if (points_.size() >= 2) {
    const std::size_t previous_segment = segment_;
    const Projection proj = project(p, pivot > 0 ? pivot - 1 : points_.size());
    segment_ = proj.segment;
    last_along_m_ = proj.along_m;
    if (segment_ != previous_segment) integral_ = 0.0f;  // new leg: a new steady state
    out.cross_track_m = proj.cross_m;
    out.along_track_m = proj.along_m;
    out.remaining_m = total_m - proj.along_m;
  } else {
    out.along_track_m = 0.0f;
    out.remaining_m = 0.0f;
  }
  const bool on_last = points_.size() < 2 || segment_ + 2 >= points_.size();

  if (status_ == LosStatus::final_turn && dist_end > 2.0f * params_.position_tolerance_m) {
    status_ = LosStatus::following;  // drifted away while turning: approach again
    stall_s_ = 0.0f;
  }
  if (status_ == LosStatus::following) {
    if (on_last && dist_end <= params_.position_tolerance_m) {
      status_ = has_final_heading_ ? LosStatus::final_turn : LosStatus::reached;
      turn_s_ = 0.0f;
    }
  }
  if (status_ == LosStatus::reached) {
    out.heading_rad = has_final_heading_ ? final_heading_rad_ : last_heading_rad_;
    return finish(out);
  }
  if (status_ == LosStatus::final_turn) {
    if (turnInPlace(final_heading_rad_, pose, dt_s, out)) status_ = LosStatus::reached;
    return finish(out);
  }

  // Following. Failure checks first.
  if (out.along_track_m > best_along_m_ + params_.progress_min_m) {
    best_along_m_ = out.along_track_m;
    stall_s_ = 0.0f;
  } else {
    stall_s_ += dt_s;
  }
  if (absF(out.cross_track_m) > params_.max_cross_track_m) {
    status_ = LosStatus::failed;
    failure_ = LosFailure::off_track;
    out.heading_rad = pose.yaw_rad;
    return finish(out);
  }
  if (stall_s_ > params_.progress_timeout_s) {
    status_ = LosStatus::failed;
    failure_ = LosFailure::no_progress;
    out.heading_rad = pose.yaw_rad;
    return finish(out);
  }

  // Pivot: stop on it, turn in place to the next leg, then go on along that leg.
  float dist_stop = dist_end;  // where the vehicle must stop next: the end or a pivot
  if (pivot > 0) {
    dist_stop = (points_[pivot] - p).norm();
    if (!pivot_turning_ && dist_stop <= params_.position_tolerance_m) {
      pivot_turning_ = true;
      turn_s_ = 0.0f;
    }
    if (pivot_turning_) {
      stall_s_ = 0.0f;  // turning is not a stall
      if (turnInPlace(headingOf(points_[pivot + 1] - points_[pivot]), pose, dt_s, out)) {
        pivot_turning_ = false;  // the next update projects onto the next leg
        segment_ = pivot;
        last_along_m_ = arc_m_[pivot];
        best_along_m_ = arc_m_[pivot];
        integral_ = 0.0f;
      }
      return finish(out);
    }
  }

  // LOS: towards the point one lookahead further along the path (not beyond a pivot).
  const float delta = params_.lookahead_m;
  float look_m = out.along_track_m + delta;
  if (pivot > 0 && look_m > arc_m_[pivot]) look_m = arc_m_[pivot];
  const Vec2f target = pointAt(look_m);
  const Vec2f chord = target - p;
  float psi = 0.0f;
  if (chord.norm() > 1.0e-3f) {
    psi = headingOf(chord);
  } else if (points_.size() >= 2) {
    psi = headingOf(points_[segment_ + 1] - points_[segment_]);
  } else {
    psi = pose.yaw_rad;
  }
  // Integral LOS (Borhaug et al. 2008): the integral grows slower when far off the path, which
  // avoids wind-up; its effect is capped at 45 degrees.
  const float sigma = params_.integral_gain;
  if (sigma > 0.0f) {
    const float e = out.cross_track_m;
    const float shifted = e + sigma * integral_;
    integral_ += dt_s * delta * e / (delta * delta + shifted * shifted);
    integral_ = clampF(integral_, -delta / sigma, delta / sigma);
    psi -= std::atan(sigma * integral_ / delta);
  }
  out.heading_rad = psi;

  // Surge: the tightest of the limits for heading error, corners ahead and the end.
  const float vmax = params_.max_speed_mps;
  const float vmin = params_.min_speed_mps;
  const float error_rad = wrapPi(psi - pose.yaw_rad);  // + = clockwise the shorter way
  const float err = absF(error_rad);
  float surge = 0.0f;
  if (err >= params_.turn_in_place_rad) {
    // Too far off to move: a turn in place towards the path, the way the advisor prefers.
    if (!following_turn_asked_) {
      following_turn_sign_ = longerWayAdvised(p, pose.yaw_rad, psi, error_rad);
      following_turn_asked_ = true;
    }
    leadTheLongerWay(following_turn_sign_, error_rad, pose.yaw_rad, out);
  } else {
    following_turn_asked_ = false;
    following_turn_sign_ = 0;
    surge = vmin + (vmax - vmin) * (1.0f - err / params_.turn_in_place_rad);
    const float corner = maxCornerAhead(out.along_track_m, out.along_track_m + params_.corner_lookahead_m);
    const float corner_cap =
        vmax - (vmax - vmin) * clampF(corner / params_.corner_full_slow_rad, 0.0f, 1.0f);
    if (corner_cap < surge) surge = corner_cap;
    const float end_cap =
        params_.approach_m > 0.0f
            ? vmin + (vmax - vmin) * clampF(dist_stop / params_.approach_m, 0.0f, 1.0f)
            : vmax;
    if (end_cap < surge) surge = end_cap;
  }
  out.surge_mps = clampF(surge, 0.0f, vmax);
  return finish(out);
}

}  // namespace uvp
