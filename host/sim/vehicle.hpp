// Sparus II-like AUV dynamics and the navigation system it carries (ground truth vs. reported).
//
// Surge: first order toward the commanded speed (time constant kSurgeTau_s), clamped to
// [0, max_speed]. Yaw: the autopilot turns toward the commanded heading with a proportional
// rate demand, a first-order rate response and the yaw-rate limit; at zero speed the limit is
// halved (a torpedo AUV turns slowly in place on its thrusters). Depth: first order toward the
// commanded depth, rate-limited. An optional constant current (north/east m/s) is added to the
// motion over ground. Integration: explicit Euler at the caller's dt (10 ms by default).
// The reported position = truth + a random-walk offset whose per-axis variance grows by
// drift_per_m^2 per metre travelled; depth and yaw are reported without error.
// Not thread-safe.
#pragma once

#include "firmware/core/common/geometry.hpp"
#include "host/sim/rng.hpp"
#include "host/sim/truth.hpp"

namespace uvp::sim {

struct VehicleState {
  V2 position_ne{0, 0};  // ground truth
  double depth_m = 0.0;
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double surge_mps = 0.0;
};

struct VehicleCommand {
  double surge_mps = 0.0;
  double heading_rad = 0.0;
  double depth_m = 0.0;
};

struct VehicleLimits {
  double max_speed_mps = 0.4;
  double max_yaw_rate_rad_s = 20.0 * M_PI / 180.0;
};

inline constexpr double kSurgeTau_s = 2.0;
inline constexpr double kYawGain_1_s = 1.0;
inline constexpr double kYawRateTau_s = 0.5;
inline constexpr double kDepthTau_s = 3.0;
inline constexpr double kMaxDepthRate_mps = 0.3;
inline constexpr double kInPlaceYawRateFraction = 0.5;

class Vehicle {
 public:
  Vehicle(const VehicleLimits& limits, const VehicleState& initial, V2 current_ne,
          double drift_per_m, std::uint64_t seed);

  // Advances the truth and the navigation error by dt. Returns the distance travelled over
  // ground during the step. O(1).
  double step(const VehicleCommand& cmd, double dt_s);

  const VehicleState& truth() const { return truth_; }
  VehicleState& mutableTruth() { return truth_; }  // for contact resolution
  // Reported (drifting) navigation state at time `now`.
  NavState reported(TimeUs now) const;
  V2 navError() const { return nav_error_ne_; }

 private:
  VehicleLimits lim_;
  VehicleState truth_;
  V2 current_ne_;
  double drift_per_m_;
  V2 nav_error_ne_{0, 0};
  Rng rng_;
};

}  // namespace uvp::sim
