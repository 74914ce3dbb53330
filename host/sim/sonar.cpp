#include "host/sim/sonar.hpp"

#include <algorithm>
#include <cmath>

namespace uvp::sim {

SonarHead::SonarHead(const SonarModel& model, const NoiseModel& noise, std::uint64_t seed)
    : model_(model), noise_(noise), rng_(seed, kStreamSonar) {
  const double half = 0.5 * model.sector_deg * M_PI / 180.0;
  sector_ = SonarSectorCommand{-half, half, model.step_deg * M_PI / 180.0};
  head_rad_ = sector_.left_rad;
  dir_ = +1;
  ping_period_s_ = 2.0 * model.max_range_m / kSoundSpeed_mps + kHeadSettle_s;
}

bool SonarHead::command(const SonarSectorCommand& cmd) {
  if (!std::isfinite(cmd.left_rad) || !std::isfinite(cmd.right_rad) || !std::isfinite(cmd.step_rad) ||
      cmd.left_rad > cmd.right_rad || cmd.step_rad <= 0.0 || cmd.left_rad < -2.0 * M_PI ||
      cmd.right_rad > 2.0 * M_PI) {
    ++rejected_;
    return false;
  }
  sector_ = cmd;
  commanded_ = true;
  return true;
}

void SonarHead::advanceHead() {
  const double step = sector_.step_rad;
  if (head_rad_ < sector_.left_rad - 1e-9) {  // outside: walk toward the sector
    head_rad_ = std::min(head_rad_ + step, sector_.left_rad);
    dir_ = +1;
    return;
  }
  if (head_rad_ > sector_.right_rad + 1e-9) {
    head_rad_ = std::max(head_rad_ - step, sector_.right_rad);
    dir_ = -1;
    return;
  }
  double next = head_rad_ + dir_ * step;
  if (next > sector_.right_rad + 1e-9) {
    dir_ = -1;
    next = std::max(sector_.left_rad, std::min(sector_.right_rad, head_rad_ - step));
    if (head_rad_ < sector_.right_rad - 1e-9) next = sector_.right_rad;  // reach the limit first
  } else if (next < sector_.left_rad - 1e-9) {
    dir_ = +1;
    next = std::min(sector_.right_rad, std::max(sector_.left_rad, head_rad_ + step));
    if (head_rad_ > sector_.left_rad + 1e-9) next = sector_.left_rad;
  }
  head_rad_ = next;
}

SonarPing SonarHead::ping(TimeUs now, const Scene& scene, const V2& position_ne, double yaw_rad) {
  SonarPing p;
  p.time_us = now;
  p.head_bearing_rad = static_cast<float>(head_rad_);
  const double bearing = yaw_rad + head_rad_;
  const RayHit hit = scene.raycastFan(position_ne, bearing, model_.beam_width_deg * M_PI / 180.0,
                                      kBeamRays, model_.max_range_m);
  p.truth_hit = hit.hit;
  p.truth_range_m = static_cast<float>(hit.range_m);

  const double u_outlier = rng_.uniform();
  if (u_outlier < noise_.outlier_rate) {
    p.truth_outlier = true;
    p.detected = true;
    p.range_m = static_cast<float>(rng_.uniform(model_.min_range_m, model_.max_range_m));
    p.intensity = static_cast<std::uint8_t>(20 + static_cast<int>(rng_.uniform() * 60.0));
  } else if (hit.hit) {
    const bool missed = rng_.uniform() < noise_.miss_rate;
    const double r = hit.range_m + (noise_.range_sigma_m > 0 ? rng_.normal(0.0, noise_.range_sigma_m) : 0.0);
    if (!missed && r >= model_.min_range_m && r <= model_.max_range_m) {
      p.detected = true;
      p.range_m = static_cast<float>(r);
      // Echo strength: strongest at normal incidence, weaker with range (a plausible shape only).
      const double cos_inc = std::abs(hit.normal.dot(dirOf(bearing)));
      const double s = 60.0 + 195.0 * cos_inc * (1.0 - 0.5 * hit.range_m / model_.max_range_m);
      p.intensity = static_cast<std::uint8_t>(std::clamp(s, 0.0, 255.0));
    }
  }
  advanceHead();
  return p;
}

}  // namespace uvp::sim
