#include "host/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

namespace uvp::sim {

namespace {
double wrap(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}
}  // namespace

Vehicle::Vehicle(const VehicleLimits& limits, const VehicleState& initial, V2 current_ne,
                 double drift_per_m, std::uint64_t seed)
    : lim_(limits), truth_(initial), current_ne_(current_ne), drift_per_m_(drift_per_m),
      rng_(seed, kStreamDrift) {}

double Vehicle::step(const VehicleCommand& cmd_in, double dt) {
  VehicleCommand cmd = cmd_in;
  if (!std::isfinite(cmd.surge_mps)) cmd.surge_mps = 0.0;
  if (!std::isfinite(cmd.heading_rad)) cmd.heading_rad = truth_.yaw_rad;
  if (!std::isfinite(cmd.depth_m)) cmd.depth_m = truth_.depth_m;
  const double u_cmd = std::clamp(cmd.surge_mps, 0.0, lim_.max_speed_mps);
  truth_.surge_mps += (u_cmd - truth_.surge_mps) * std::min(1.0, dt / kSurgeTau_s);

  const double speed_frac = std::clamp(truth_.surge_mps / lim_.max_speed_mps, 0.0, 1.0);
  const double rate_limit =
      lim_.max_yaw_rate_rad_s * (kInPlaceYawRateFraction + (1.0 - kInPlaceYawRateFraction) * speed_frac);
  const double rate_demand =
      std::clamp(kYawGain_1_s * wrap(cmd.heading_rad - truth_.yaw_rad), -rate_limit, rate_limit);
  truth_.yaw_rate_rad_s += (rate_demand - truth_.yaw_rate_rad_s) * std::min(1.0, dt / kYawRateTau_s);
  truth_.yaw_rate_rad_s = std::clamp(truth_.yaw_rate_rad_s, -rate_limit, rate_limit);
  truth_.yaw_rad = wrap(truth_.yaw_rad + truth_.yaw_rate_rad_s * dt);

  const double dz = std::clamp((cmd.depth_m - truth_.depth_m) * dt / kDepthTau_s,
                               -kMaxDepthRate_mps * dt, kMaxDepthRate_mps * dt);
  truth_.depth_m = std::max(0.0, truth_.depth_m + dz);

  const V2 v = truth_.surge_mps * dirOf(truth_.yaw_rad) + current_ne_;
  const V2 d = v * dt;
  truth_.position_ne += d;
  const double ds = d.norm();
  if (drift_per_m_ > 0.0 && ds > 0.0) {
    const double s = drift_per_m_ * std::sqrt(ds);
    nav_error_ne_ += V2(rng_.normal(0.0, s), rng_.normal(0.0, s));
  }
  return ds;
}

NavState Vehicle::reported(TimeUs now) const {
  NavState n;
  n.time_us = now;
  const V2 p = truth_.position_ne + nav_error_ne_;
  n.north_m = static_cast<float>(p.x());
  n.east_m = static_cast<float>(p.y());
  n.depth_m = static_cast<float>(truth_.depth_m);
  n.yaw_rad = static_cast<float>(truth_.yaw_rad);
  n.surge_mps = static_cast<float>(truth_.surge_mps);
  return n;
}

}  // namespace uvp::sim
