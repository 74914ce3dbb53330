// Sensor and vehicle descriptions shared by the map, view planning, motion and the simulator.
// Defaults are those of ../shared/worlds/FORMAT.md (a Sparus II-like vehicle).
#pragma once

#include <cstdint>

#include "firmware/core/common/geometry.hpp"

namespace uvp {

// One ping of the mechanically scanned profiling sonar, as the core consumes it.
struct Beam {
  TimeUs ping_time_us = 0;      // when the ping was taken (firmware clock)
  NavState pose{};              // vehicle pose at the ping
  float head_bearing_rad = 0;   // head angle actually reached, relative to the bow, clockwise +
  float range_m = 0;            // detected range; meaningful only when `detected`
  bool detected = false;        // false: nothing returned within max range
  std::uint8_t intensity = 0;   // echo strength of the detection, 0..255
};

struct SonarParams {
  float min_range_m = 0.5f;
  float max_range_m = 20.0f;
  float step_rad = degToRad(1.8f);        // head step between pings
  float sector_rad = degToRad(120.0f);    // full width of the sweep
  float beam_width_rad = degToRad(2.0f);  // -3 dB beam width
};

enum class CameraSide : std::uint8_t { left = 0, right = 1 };

// Bearing of the camera's optical axis relative to the bow (clockwise +).
inline float cameraAxisBearingRad(CameraSide side) {
  return side == CameraSide::right ? 0.5f * kPi : -0.5f * kPi;
}

struct CameraParams {
  CameraSide side = CameraSide::right;
  float hfov_rad = degToRad(60.0f);
  float min_range_m = 0.5f;
  float max_range_m = 5.0f;
  TimeUs frame_period_us = 1000000;  // 1 Hz
};

struct VehicleParams {
  float radius_m = 0.8f;                          // bounding circle
  float max_speed_mps = 0.4f;                     // surge limit
  float max_yaw_rate_rad_s = degToRad(20.0f);
};

}  // namespace uvp
