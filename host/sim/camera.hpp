// Ground-truth camera coverage: which outline samples each frame sees, and whether its optical
// axis looks square onto the structure (FORMAT.md metrics `coverage`, `views_within_5deg`).
//
// A sample is seen by a frame when: the vehicle is at mission depth (within kDepthTolerance_m),
// the sample lies between the camera's min and max range, within hfov/2 of the optical axis,
// faces the camera (outward normal toward it) and the line of sight crosses no structure.
// A frame is "on structure" when its optical axis, cast up to max range, hits a structure at or
// beyond min range; it is "square" when the angle between the reversed axis and the outline
// normal at the hit is <= 5 degrees. Frames count for views_within_5deg at any depth.
// Not thread-safe.
#pragma once

#include <vector>

#include "host/sim/truth.hpp"
#include "host/sim/world.hpp"

namespace uvp::sim {

inline constexpr double kDepthTolerance_m = 0.3;
inline constexpr double kSquareViewDeg = 5.0;

struct FrameResult {
  int samples_seen = 0;      // samples inside this frame's footprint
  int samples_new = 0;       // of those, seen for the first time
  bool on_structure = false;
  bool square = false;
  double axis_angle_deg = 0.0;  // angle to the normal, when on_structure
};

class CameraCoverage {
 public:
  CameraCoverage(const World& world, const Scene& scene);

  // One camera frame from the true pose. O(samples within max range * edges nearby).
  FrameResult frame(const V2& position_ne, double yaw_rad, double depth_m);

  const std::vector<OutlineSample>& samples() const { return samples_; }
  const std::vector<bool>& seen() const { return seen_; }
  double coverage() const;  // 1.0 when nothing is scored
  // Per structure: fraction of its samples seen; -1 for structures not scored (area < 1 m^2 or
  // no outline inside the area).
  std::vector<double> coverageByStructure() const;
  int framesOnStructure() const { return frames_on_; }
  int framesSquare() const { return frames_square_; }
  int frames() const { return frames_; }

 private:
  const Scene& scene_;
  CameraModel model_;
  double axis_offset_rad_;
  double mission_depth_m_;
  std::size_t structures_;
  std::vector<bool> scored_;
  std::vector<OutlineSample> samples_;
  std::vector<bool> seen_;
  int frames_ = 0, frames_on_ = 0, frames_square_ = 0;
};

}  // namespace uvp::sim
