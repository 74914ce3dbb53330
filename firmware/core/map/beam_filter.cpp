#include "firmware/core/map/beam_filter.hpp"

#include <cmath>

namespace uvp {

const char* describe(BeamVerdict v) {
  switch (v) {
    case BeamVerdict::accepted: return "accepted";
    case BeamVerdict::non_finite: return "rejected: non-finite pose, bearing or range";
    case BeamVerdict::near_min_range: return "rejected: detection within the minimum-range margin";
    case BeamVerdict::near_max_range: return "rejected: detection within the maximum-range margin";
    case BeamVerdict::too_shallow: return "rejected: ping shallower than the surface threshold";
    case BeamVerdict::off_depth: return "rejected: ping too far from the mission depth";
    case BeamVerdict::roll_exceeded: return "rejected: roll beyond limit";
    case BeamVerdict::pitch_exceeded: return "rejected: pitch beyond limit";
  }
  return "invalid verdict";
}

const char* describe(BeamFilterConfigError e) {
  switch (e) {
    case BeamFilterConfigError::ok: return "ok";
    case BeamFilterConfigError::sonar_range_invalid:
      return "sonar ranges must be finite with 0 <= min_range < max_range";
    case BeamFilterConfigError::margin_invalid:
      return "range margins must be finite, >= 0 and leave a non-empty range window";
    case BeamFilterConfigError::depth_invalid:
      return "surface threshold, mission depth and depth tolerance must be finite and >= 0";
    case BeamFilterConfigError::attitude_limit_invalid:
      return "roll and pitch limits must be finite and in (0, 90) degrees";
  }
  return "invalid error code";
}

BeamFilterConfigError BeamFilter::configure(const SonarParams& sonar,
                                            const BeamFilterParams& params,
                                            float mission_depth_m) {
  if (!std::isfinite(sonar.min_range_m) || !std::isfinite(sonar.max_range_m) ||
      sonar.min_range_m < 0.0f || sonar.max_range_m <= sonar.min_range_m) {
    return BeamFilterConfigError::sonar_range_invalid;
  }
  if (!std::isfinite(params.min_range_margin_m) || !std::isfinite(params.max_range_margin_m) ||
      params.min_range_margin_m < 0.0f || params.max_range_margin_m < 0.0f ||
      sonar.min_range_m + params.min_range_margin_m >=
          sonar.max_range_m - params.max_range_margin_m) {
    return BeamFilterConfigError::margin_invalid;
  }
  if (!std::isfinite(params.surface_depth_m) || !std::isfinite(mission_depth_m) ||
      !std::isfinite(params.depth_tolerance_m) || params.surface_depth_m < 0.0f ||
      mission_depth_m < 0.0f || params.depth_tolerance_m < 0.0f) {
    return BeamFilterConfigError::depth_invalid;
  }
  const float half_pi = 0.5f * kPi;
  if (!(params.max_roll_rad > 0.0f && params.max_roll_rad < half_pi) ||
      !(params.max_pitch_rad > 0.0f && params.max_pitch_rad < half_pi)) {
    return BeamFilterConfigError::attitude_limit_invalid;
  }
  sonar_ = sonar;
  params_ = params;
  mission_depth_m_ = mission_depth_m;
  return BeamFilterConfigError::ok;
}

std::uint32_t BeamFilter::rejectedCount() const {
  std::uint64_t sum = 0;
  for (std::size_t i = 1; i < kBeamVerdictCount; ++i) sum += counts_[i];
  return sum > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(sum);
}

}  // namespace uvp
