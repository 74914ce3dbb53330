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

BeamVerdict BeamFilter::classify(const Beam& b) const {
  const NavState& p = b.pose;
  if (!std::isfinite(p.north_m) || !std::isfinite(p.east_m) || !std::isfinite(p.depth_m) ||
      !std::isfinite(p.yaw_rad) || !std::isfinite(p.roll_rad) || !std::isfinite(p.pitch_rad) ||
      !std::isfinite(b.head_bearing_rad) || (b.detected && !std::isfinite(b.range_m))) {
    return BeamVerdict::non_finite;
  }
  if (p.depth_m < params_.surface_depth_m) return BeamVerdict::too_shallow;
  if (std::fabs(p.depth_m - mission_depth_m_) > params_.depth_tolerance_m) {
    return BeamVerdict::off_depth;
  }
  if (std::fabs(p.roll_rad) > params_.max_roll_rad) return BeamVerdict::roll_exceeded;
  if (std::fabs(p.pitch_rad) > params_.max_pitch_rad) return BeamVerdict::pitch_exceeded;
  if (b.detected) {
    if (b.range_m < sonar_.min_range_m + params_.min_range_margin_m) {
      return BeamVerdict::near_min_range;
    }
    if (b.range_m > sonar_.max_range_m - params_.max_range_margin_m) {
      return BeamVerdict::near_max_range;
    }
  }
  return BeamVerdict::accepted;
}

namespace {
// sin and cos of an attitude angle with |x| < pi/2: classify() has refused larger roll and pitch,
// and configure() keeps both limits inside (0, 90) degrees. Taylor series to x^11 and x^12: at
// most 2.1e-7 from double precision at pi/2, below 1e-8 within the default 10 degree limits, and
// no libm call (two of a beam's four sine-cosine pairs; MAP-15).
inline void attitudeSinCos(float x, float& s, float& c) {
  const float z = x * x;
  s = x * (1.0f + z * (-1.0f / 6.0f + z * (1.0f / 120.0f + z * (-1.0f / 5040.0f +
                  z * (1.0f / 362880.0f + z * (-1.0f / 39916800.0f))))));
  c = 1.0f + z * (-0.5f + z * (1.0f / 24.0f + z * (-1.0f / 720.0f + z * (1.0f / 40320.0f +
                  z * (-1.0f / 3628800.0f + z * (1.0f / 479001600.0f))))));
}
}  // namespace

BeamVerdict BeamFilter::apply(const Beam& b, ProjectedBeam& out) {
  const BeamVerdict v = classify(b);
  std::uint32_t& c = counts_[static_cast<std::size_t>(v)];
  if (c != UINT32_MAX) ++c;
  if (v != BeamVerdict::accepted) return v;

  // Body beam direction d = (cos h, sin h, 0); NED = Rz(yaw) * Ry(pitch) * Rx(roll) * d.
  const float ch = std::cos(b.head_bearing_rad), sh = std::sin(b.head_bearing_rad);
  float cr = 1.0f, sr = 0.0f, cp = 1.0f, sp = 0.0f;
  attitudeSinCos(b.pose.roll_rad, sr, cr);
  attitudeSinCos(b.pose.pitch_rad, sp, cp);
  const float cy = std::cos(b.pose.yaw_rad), sy = std::sin(b.pose.yaw_rad);
  const float vx = ch, vy = sh * cr, vz = sh * sr;          // after roll
  const float wx = vx * cp + vz * sp, wy = vy;              // after pitch (x, y only)
  const Vec2f dir_ne(wx * cy - wy * sy, wx * sy + wy * cy);  // after yaw: horizontal part

  out.origin_ne = Vec2f(b.pose.north_m, b.pose.east_m);
  out.detected = b.detected;
  out.reach_ne = out.origin_ne + sonar_.max_range_m * dir_ne;
  out.hit_ne = b.detected ? Vec2f(out.origin_ne + b.range_m * dir_ne) : out.reach_ne;
  out.hit_fraction = b.detected ? b.range_m / sonar_.max_range_m : 1.0f;
  return v;
}

std::uint32_t BeamFilter::rejectedCount() const {
  std::uint64_t sum = 0;
  for (std::size_t i = 1; i < kBeamVerdictCount; ++i) sum += counts_[i];
  return sum > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(sum);
}

}  // namespace uvp
