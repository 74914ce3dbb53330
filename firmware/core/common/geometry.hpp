// Frames, poses and angles shared by every firmware unit.
//
// World frame: local NED, as the navigation system reports it. A 2D point is
// (north_m, east_m), stored in an Eigen::Vector2f as x = north, y = east. Yaw is measured
// clockwise from north, so the unit vector of heading `yaw_rad` is (cos yaw, sin yaw) in
// (north, east): ordinary planar trigonometry works unchanged in this frame.
// Depth is positive down. Time is microseconds on the firmware's monotonic clock.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace uvp {

using Vec2f = Eigen::Vector2f;  // (north_m, east_m) unless a name says otherwise
using TimeUs = std::int64_t;    // monotonic microseconds

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kTwoPi = 2.0f * kPi;
inline constexpr float kSqrt2 = 1.41421356f;

inline constexpr float degToRad(float deg) { return deg * (kPi / 180.0f); }
inline constexpr float radToDeg(float rad) { return rad * (180.0f / kPi); }

// Wraps an angle to [-pi, pi). Bounded: one fmod, no loop.
inline float wrapPi(float angle_rad) {
  float a = std::fmod(angle_rad + kPi, kTwoPi);
  if (a < 0.0f) a += kTwoPi;
  return a - kPi;
}

// Unit vector of a heading in the (north, east) frame.
inline Vec2f headingVector(float yaw_rad) { return Vec2f(std::cos(yaw_rad), std::sin(yaw_rad)); }

// Heading (clockwise from north) of a direction given in (north, east).
inline float headingOf(const Vec2f& dir_ne) { return std::atan2(dir_ne.y(), dir_ne.x()); }

// Planar pose of the vehicle.
struct Pose2 {
  Vec2f position_ne{0.0f, 0.0f};  // [m] (north, east)
  float yaw_rad = 0.0f;           // clockwise from north
};

// Full navigation state as the navigation system reports it.
struct NavState {
  TimeUs time_us = 0;     // time of validity on the firmware clock
  float north_m = 0.0f;
  float east_m = 0.0f;
  float depth_m = 0.0f;   // positive down
  float yaw_rad = 0.0f;   // clockwise from north
  float roll_rad = 0.0f;
  float pitch_rad = 0.0f;
  float surge_mps = 0.0f; // forward speed through water (0 when unknown)

  Pose2 pose2() const { return Pose2{Vec2f(north_m, east_m), yaw_rad}; }
};

inline bool isFinite(float v) { return std::isfinite(v); }
inline bool isFinite(const Vec2f& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

}  // namespace uvp
