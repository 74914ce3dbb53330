#include "firmware/core/view/next_best_view.hpp"

#include <cmath>

namespace uvp {

namespace {
// Below this distance the direction to the viewpoint is noise: bearing penalty 0.
constexpr float kMinBearingDistanceM = 1e-3f;
}  // namespace

const char* describe(NbvParamsError e) {
  switch (e) {
    case NbvParamsError::ok: return "ok";
    case NbvParamsError::not_finite_or_negative:
      return "next-best-view parameters must be finite and >= 0 (match heading <= pi)";
  }
  return "invalid error code";
}

const char* describe(NbvStatus s) {
  switch (s) {
    case NbvStatus::chosen: return "chosen";
    case NbvStatus::complete: return "complete";
  }
  return "invalid status";
}

float viewpointCost(const Pose2& pose, const Viewpoint& vp, float angle_weight_m) {
  const Vec2f d = vp.position_ne - pose.position_ne;
  const float dist = d.norm();
  const float bearing = dist > kMinBearingDistanceM ? wrapPi(headingOf(d) - pose.yaw_rad) : 0.0f;
  const float heading = wrapPi(vp.heading_rad - pose.yaw_rad);
  return dist + angle_weight_m * (std::fabs(bearing) + std::fabs(heading)) / kPi;
}

NbvParamsError NextBestView::configure(const NbvParams& p) {
  auto ok = [](float v) { return std::isfinite(v) && v >= 0.0f; };
  if (!ok(p.angle_weight_m) || !ok(p.match_radius_m) || !ok(p.match_heading_rad) ||
      !ok(p.tabu_radius_m) || p.match_heading_rad > kPi) {
    return NbvParamsError::not_finite_or_negative;
  }
  params_ = p;
  return NbvParamsError::ok;
}

bool NextBestView::matches(const Viewpoint& a, const Viewpoint& b, float radius_m) const {
  return a.kind == b.kind && (a.position_ne - b.position_ne).squaredNorm() <= radius_m * radius_m &&
         std::fabs(wrapPi(a.heading_rad - b.heading_rad)) <= params_.match_heading_rad;
}

bool NextBestView::isTabu(const Viewpoint& v) const {
  for (std::size_t i = 0; i < visited_count_; ++i) {
    if (matches(visited_[i], v, params_.tabu_radius_m)) return true;
  }
  return false;
}

NbvResult NextBestView::select(const Pose2& pose, const ViewpointSet& set,
                               const ObjectMap& objects) {
  NbvResult r;
  const float D = params_.angle_weight_m;
  // Rule 1: keep the current choice while it still exists (nearest match).
  if (has_choice_) {
    std::size_t best = set.size();
    float best_d2 = 0.0f;
    for (std::size_t i = 0; i < set.size(); ++i) {
      if (!matches(current_, set[i], params_.match_radius_m)) continue;
      const float d2 = (set[i].position_ne - current_.position_ne).squaredNorm();
      if (best == set.size() || d2 < best_d2) {
        best = i;
        best_d2 = d2;
      }
    }
    if (best < set.size()) {
      current_ = set[best];
      r.status = NbvStatus::chosen;
      r.index = best;
      r.viewpoint = current_;
      r.cost = viewpointCost(pose, current_, D);
      r.kept = true;
      return r;
    }
    has_choice_ = false;  // invalidated or resolved
  }

  // Rule 2: the structure being worked on, found again through its anchor cell.
  std::uint16_t structure = has_anchor_ ? objects.structureOf(anchor_) : kNoStructure;
  bool structure_has_work = false;
  // Rule 3 bookkeeping: nearest viewpoint with work, over all structures.
  std::size_t nearest = set.size();
  float nearest_d2 = 0.0f;
  for (std::size_t i = 0; i < set.size(); ++i) {
    if (isTabu(set[i])) continue;
    if (structure != kNoStructure && set[i].structure == structure) structure_has_work = true;
    const float d2 = (set[i].position_ne - pose.position_ne).squaredNorm();
    if (nearest == set.size() || d2 < nearest_d2) {
      nearest = i;
      nearest_d2 = d2;
    }
  }
  if (nearest == set.size()) {
    r.status = NbvStatus::complete;
    return r;
  }
  if (!structure_has_work) {
    r.switched_structure = has_anchor_;
    structure = set[nearest].structure;
  }
  std::size_t best = set.size();
  float best_cost = 0.0f;
  for (std::size_t i = 0; i < set.size(); ++i) {
    if (set[i].structure != structure || isTabu(set[i])) continue;
    const float c = viewpointCost(pose, set[i], D);
    if (best == set.size() || c < best_cost) {
      best = i;
      best_cost = c;
    }
  }
  // best < set.size(): `structure` has at least the non-tabu viewpoint found above.
  if (best == set.size()) {
    r.status = NbvStatus::complete;
    return r;
  }
  current_ = set[best];
  has_choice_ = true;
  anchor_ = current_.anchor;
  has_anchor_ = true;
  r.status = NbvStatus::chosen;
  r.index = best;
  r.viewpoint = current_;
  r.cost = best_cost;
  return r;
}

void NextBestView::remember(const Viewpoint& v) {
  if (visited_count_ == config::kMaxVisitedViewpoints) ++visited_overflow_;
  visited_[visited_next_] = v;
  visited_next_ = (visited_next_ + 1) % config::kMaxVisitedViewpoints;
  if (visited_count_ < config::kMaxVisitedViewpoints) ++visited_count_;
  has_choice_ = false;  // keep the anchor: stay on this structure
}

void NextBestView::markReached(const Viewpoint& visited) {
  if (!has_choice_) return;
  remember(visited);
}

void NextBestView::markUnreachable() {
  if (!has_choice_) return;
  ++unreachable_count_;
  remember(current_);
}

void NextBestView::reset() {
  has_choice_ = false;
  has_anchor_ = false;
  visited_count_ = 0;
  visited_next_ = 0;
  visited_overflow_ = 0;
  unreachable_count_ = 0;
}

}  // namespace uvp
