#include "host/sim/camera.hpp"

#include <cmath>

namespace uvp::sim {

CameraCoverage::CameraCoverage(const World& world, const Scene& scene)
    : scene_(scene),
      model_(world.camera),
      axis_offset_rad_(world.camera_side == CameraSide::right ? 0.5 * M_PI : -0.5 * M_PI),
      mission_depth_m_(world.depth_m),
      structures_(world.structures.size()),
      scored_(world.scoredStructures()) {
  samples_ = sampleOutline(scene.polygons(), scored_, world.areaBox(), kOutlineSpacing_m);
  seen_.assign(samples_.size(), false);
}

FrameResult CameraCoverage::frame(const V2& cam, double yaw_rad, double depth_m) {
  FrameResult r;
  ++frames_;
  const double axis_b = yaw_rad + axis_offset_rad_;
  const V2 axis = dirOf(axis_b);
  const double cos_half = std::cos(0.5 * model_.hfov_deg * M_PI / 180.0);

  const RayHit hit = scene_.raycast(cam, axis_b, model_.max_range_m);
  if (hit.hit && hit.range_m >= model_.min_range_m) {
    r.on_structure = true;
    ++frames_on_;
    const double c = std::clamp(-axis.dot(hit.normal), -1.0, 1.0);
    r.axis_angle_deg = std::acos(c) * 180.0 / M_PI;
    if (r.axis_angle_deg <= kSquareViewDeg) {
      r.square = true;
      ++frames_square_;
    }
  }

  if (std::abs(depth_m - mission_depth_m_) > kDepthTolerance_m) return r;
  const double rmax2 = model_.max_range_m * model_.max_range_m;
  const double rmin2 = model_.min_range_m * model_.min_range_m;
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const OutlineSample& s = samples_[i];
    const V2 d = s.point - cam;
    const double r2 = d.squaredNorm();
    if (r2 > rmax2 || r2 < rmin2) continue;
    const double rng = std::sqrt(r2);
    if (axis.dot(d) < cos_half * rng) continue;     // outside the horizontal field of view
    if (s.normal.dot(d) >= 0.0) continue;           // seen from behind
    // Line of sight to a point 1 cm out from the surface (the sample itself lies on an edge).
    if (!scene_.lineOfSight(cam, s.point + 0.01 * s.normal)) continue;
    ++r.samples_seen;
    if (!seen_[i]) {
      seen_[i] = true;
      ++r.samples_new;
    }
  }
  return r;
}

double CameraCoverage::coverage() const {
  if (samples_.empty()) return 1.0;
  std::size_t n = 0;
  for (bool b : seen_) n += b ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(samples_.size());
}

std::vector<double> CameraCoverage::coverageByStructure() const {
  std::vector<double> total(structures_, 0.0), seen(structures_, 0.0), out(structures_, -1.0);
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const auto k = static_cast<std::size_t>(samples_[i].structure);
    total[k] += 1.0;
    if (seen_[i]) seen[k] += 1.0;
  }
  for (std::size_t k = 0; k < structures_; ++k) {
    if (k < scored_.size() && scored_[k] && total[k] > 0) out[k] = seen[k] / total[k];
  }
  return out;
}

}  // namespace uvp::sim
