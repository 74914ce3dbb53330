// Helpers shared by the map unit tests: beams aimed at given cells on a test grid.
#pragma once

#include <cmath>

#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/core/map/occupancy_mapper.hpp"

namespace uvp::test {

inline constexpr float kMissionDepth = 1.5f;

// A level beam from (north, east) along the absolute heading `heading_rad`.
inline Beam levelBeam(float north_m, float east_m, float heading_rad, bool detected,
                      float range_m) {
  Beam b;
  b.ping_time_us = 1000;
  b.pose.north_m = north_m;
  b.pose.east_m = east_m;
  b.pose.depth_m = kMissionDepth;
  b.pose.yaw_rad = 0.0f;
  b.head_bearing_rad = heading_rad;
  b.detected = detected;
  b.range_m = range_m;
  b.intensity = detected ? 200 : 0;
  return b;
}

inline MapperParams defaultMapperParams() {
  MapperParams p;
  p.mission_depth_m = kMissionDepth;
  return p;
}

// 0.5 m cells, origin (0, 0), size_m x size_m.
inline GridGeometry squareGeometry(float size_m, float resolution_m = 0.5f) {
  GridGeometry geo;
  (void)GridGeometry::make(Vec2f(0.0f, 0.0f), Vec2f(size_m, size_m), resolution_m, geo);
  return geo;
}

}  // namespace uvp::test
