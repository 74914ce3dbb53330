// Mechanically scanned profiling sonar head (ground-truth simulation).
//
// The head steps one `step` per ping and sweeps back and forth between the commanded sector's
// left and right limits (bearings relative to the bow, clockwise +). When the head lies outside a
// newly commanded sector it steps toward it, pinging on the way, as a real head does. Until a
// command arrives it sweeps the default forward sector (+-sector/2 around the bow).
// Ping period: 2 * max_range / 1500 s + 10 ms settling (FORMAT.md "Sonar timing").
// Each ping casts a fan of kBeamRays rays over the beam width against the ground truth at the
// vehicle's true pose, takes the nearest echo and applies, in order: outlier (uniform random
// range in [min, max], with probability outlier_rate, also when nothing is there), missed
// detection (miss_rate), Gaussian range noise (range_sigma), and gating to [min, max] range.
// Not thread-safe.
#pragma once

#include <cstdint>

#include "firmware/core/common/geometry.hpp"
#include "host/sim/rng.hpp"
#include "host/sim/truth.hpp"
#include "host/sim/world.hpp"

namespace uvp::sim {

struct SonarPing {
  TimeUs time_us = 0;
  float head_bearing_rad = 0.0f;  // relative to the bow, clockwise +, the angle actually reached
  float range_m = 0.0f;           // meaningful when detected
  bool detected = false;
  std::uint8_t intensity = 0;
  // Ground truth for tests and diagnostics (never given to the autonomy).
  bool truth_hit = false;
  bool truth_outlier = false;
  float truth_range_m = 0.0f;
};

struct SonarSectorCommand {
  double left_rad = 0.0;   // relative to the bow, clockwise + (left is the smaller value)
  double right_rad = 0.0;
  double step_rad = 0.0;
};

inline constexpr int kBeamRays = 5;
inline constexpr double kSoundSpeed_mps = 1500.0;
inline constexpr double kHeadSettle_s = 0.010;

class SonarHead {
 public:
  SonarHead(const SonarModel& model, const NoiseModel& noise, std::uint64_t seed);

  // New sector; false (and ignored, counted) when not finite, left > right, or step <= 0.
  bool command(const SonarSectorCommand& cmd);
  double pingPeriod_s() const { return ping_period_s_; }
  TimeUs pingPeriodUs() const { return static_cast<TimeUs>(std::llround(ping_period_s_ * 1e6)); }
  double headBearing() const { return head_rad_; }
  bool commanded() const { return commanded_; }
  std::uint32_t rejectedCommands() const { return rejected_; }
  const SonarSectorCommand& sector() const { return sector_; }

  // Takes one ping at `now` from the true pose, then moves the head one step. O(rays * edges of
  // the structures whose box the beam can reach).
  SonarPing ping(TimeUs now, const Scene& scene, const V2& position_ne, double yaw_rad);

 private:
  void advanceHead();
  SonarModel model_;
  NoiseModel noise_;
  Rng rng_;
  SonarSectorCommand sector_;
  double head_rad_ = 0.0;
  int dir_ = +1;
  bool commanded_ = false;
  std::uint32_t rejected_ = 0;
  double ping_period_s_ = 0.0;
};

}  // namespace uvp::sim
