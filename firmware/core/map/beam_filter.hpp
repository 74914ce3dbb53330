// Beam filter and projection: decides which sonar beams may enter the map and where they fall on
// the mission depth plane.
//
// A beam is rejected (and counted by reason) when any value is non-finite, when it was taken
// shallower than the surface threshold or too far from the mission depth, when roll or pitch are
// beyond their limits, or when its detected range lies within a margin of the sonar's minimum or
// maximum range (returns there are dominated by ringing and by the range gate: the paper drops
// them). A beam without a detection is accepted: it says "free up to maximum range".
//
// Projection: the head scans in the vehicle's body x-y plane. The beam direction
// (cos bearing, sin bearing, 0) is rotated by roll, pitch and yaw into NED and its horizontal
// part is kept, so a point at slant range r lands at r * |horizontal part| from the vehicle on
// the mission plane (the vertical offset is dropped: the map is one plane). The sonar is taken
// at the vehicle origin (its lever arm on a Sparus II is ~0.5 m forward; add it to the nav pose
// upstream if it matters).
//
// Not thread-safe (one core thread). No allocation. Every function is O(1).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/sensors.hpp"

namespace uvp {

struct BeamFilterParams {
  float min_range_margin_m = 0.25f;  // reject detections closer than min_range + this
  float max_range_margin_m = 0.5f;   // reject detections farther than max_range - this
  float surface_depth_m = 0.5f;      // reject pings taken shallower than this (surface echoes)
  float depth_tolerance_m = 1.0f;    // reject pings farther than this from the mission depth
  float max_roll_rad = degToRad(10.0f);
  float max_pitch_rad = degToRad(10.0f);
};

// Verdict on one beam. Values are stable (they index the counters).
enum class BeamVerdict : std::uint8_t {
  accepted = 0,
  non_finite,       // a pose, bearing or (detected) range value is NaN or infinite
  near_min_range,   // detection within min_range_margin_m of the minimum range (or below it)
  near_max_range,   // detection within max_range_margin_m of the maximum range (or beyond it)
  too_shallow,      // depth < surface_depth_m
  off_depth,        // |depth - mission depth| > depth_tolerance_m
  roll_exceeded,    // |roll| > max_roll_rad
  pitch_exceeded,   // |pitch| > max_pitch_rad
};
inline constexpr std::size_t kBeamVerdictCount = 8;
const char* describe(BeamVerdict v);

enum class BeamFilterConfigError : std::uint8_t {
  ok = 0,
  sonar_range_invalid,  // min_range >= 0, max_range > min_range, both finite
  margin_invalid,       // margins finite, >= 0, and leave a non-empty range window
  depth_invalid,        // surface threshold, mission depth and tolerance finite, >= 0 / > 0
  attitude_limit_invalid,  // roll/pitch limits finite, in (0, pi/2)
};
const char* describe(BeamFilterConfigError e);

// An accepted beam on the mission plane, (north, east) metres.
struct ProjectedBeam {
  Vec2f origin_ne{0.0f, 0.0f};  // sonar position
  Vec2f hit_ne{0.0f, 0.0f};     // detected point (valid when detected)
  Vec2f reach_ne{0.0f, 0.0f};   // the point at maximum range along the beam
  float hit_fraction = 1.0f;    // range / max_range: where the hit lies on origin -> reach
  bool detected = false;
};

class BeamFilter {
 public:
  // Checks and adopts the parameters. On error the filter keeps its previous parameters.
  BeamFilterConfigError configure(const SonarParams& sonar, const BeamFilterParams& params,
                                  float mission_depth_m);

  // Classifies one beam, counts the verdict, and for an accepted beam fills `out`.
  // `out` is untouched on rejection. O(1): a handful of trigonometric functions.
  BeamVerdict apply(const Beam& beam, ProjectedBeam& out);

  // Classification only (no counting, no projection).
  BeamVerdict classify(const Beam& beam) const;

  std::uint32_t count(BeamVerdict v) const { return counts_[static_cast<std::size_t>(v)]; }
  std::uint32_t rejectedCount() const;
  void resetCounters() { counts_.fill(0); }

  const BeamFilterParams& params() const { return params_; }
  const SonarParams& sonar() const { return sonar_; }

 private:
  SonarParams sonar_{};
  BeamFilterParams params_{};
  float mission_depth_m_ = 1.5f;
  std::array<std::uint32_t, kBeamVerdictCount> counts_{};  // saturating
};

// Inline: called once per beam on the map's hot path (MAP-15).
inline BeamVerdict BeamFilter::classify(const Beam& b) const {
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

namespace detail {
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
}  // namespace detail

inline BeamVerdict BeamFilter::apply(const Beam& b, ProjectedBeam& out) {
  const BeamVerdict v = classify(b);
  std::uint32_t& c = counts_[static_cast<std::size_t>(v)];
  if (c != UINT32_MAX) ++c;
  if (v != BeamVerdict::accepted) return v;

  // Body beam direction d = (cos h, sin h, 0); NED = Rz(yaw) * Ry(pitch) * Rx(roll) * d.
  const float ch = std::cos(b.head_bearing_rad), sh = std::sin(b.head_bearing_rad);
  float cr = 1.0f, sr = 0.0f, cp = 1.0f, sp = 0.0f;
  detail::attitudeSinCos(b.pose.roll_rad, sr, cr);
  detail::attitudeSinCos(b.pose.pitch_rad, sp, cp);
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

}  // namespace uvp
