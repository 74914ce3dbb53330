#include "firmware/core/map/occupancy_mapper.hpp"

#include <cmath>

namespace uvp {

const char* describe(MapperConfigError e) {
  switch (e) {
    case MapperConfigError::ok: return "ok";
    case MapperConfigError::grid_not_configured: return "the grid has no cells (configure it first)";
    case MapperConfigError::tau_invalid: return "tau_threshold must be finite and in (0, 1)";
    case MapperConfigError::sonar_invalid:
      return "sonar ranges must be finite with 0 <= min < max, beam width finite and > 0";
    case MapperConfigError::filter_invalid:
      return "beam filter margins, depths or attitude limits are invalid";
  }
  return "invalid error code";
}

const char* describe(IntegrateStatus s) {
  switch (s) {
    case IntegrateStatus::integrated: return "integrated";
    case IntegrateStatus::rejected: return "rejected by the beam filter";
    case IntegrateStatus::not_configured: return "mapper not configured";
    case IntegrateStatus::trace_refused: return "projected beam refused by the traversal";
  }
  return "invalid status";
}

const char* describe(CameraStatus s) {
  switch (s) {
    case CameraStatus::ok: return "ok";
    case CameraStatus::not_configured: return "mapper not configured";
    case CameraStatus::pose_invalid: return "camera pose is not finite";
    case CameraStatus::camera_invalid:
      return "camera hfov must be in (0, 180] deg and ranges finite with 0 <= min < max";
  }
  return "invalid status";
}

// The per-cell visitors must be inlined into the walk loop (a call per cell would double its
// cost); GCC and Clang honour this attribute on lambdas.
#define UVP_MAP_ALWAYS_INLINE __attribute__((always_inline))

namespace {
inline void bump(std::uint64_t& c) {
  if (c != UINT64_MAX) ++c;
}
}  // namespace

MapperConfigError OccupancyMapper::configure(const MapperParams& params, Grid& grid) {
  if (!grid.configured()) return MapperConfigError::grid_not_configured;
  if (!std::isfinite(params.tau_threshold) || !(params.tau_threshold > 0.0f) ||
      !(params.tau_threshold < 1.0f)) {
    return MapperConfigError::tau_invalid;
  }
  if (!std::isfinite(params.sonar.beam_width_rad) || !(params.sonar.beam_width_rad > 0.0f)) {
    return MapperConfigError::sonar_invalid;
  }
  BeamFilter f;
  const BeamFilterConfigError fe = f.configure(params.sonar, params.filter, params.mission_depth_m);
  if (fe == BeamFilterConfigError::sonar_range_invalid) return MapperConfigError::sonar_invalid;
  if (fe != BeamFilterConfigError::ok) return MapperConfigError::filter_invalid;
  filter_ = f;
  params_ = params;
  tau_ppm_ = static_cast<std::uint64_t>(
      std::lround(static_cast<double>(params.tau_threshold) * static_cast<double>(kTauScale)));
  grid_ = &grid;
  counters_ = MapperCounters{};
  return MapperConfigError::ok;
}

CellLabel OccupancyMapper::computeLabel(const CellCoord& c) const {
  const Grid& g = *grid_;
  const Cell& k = g.cell(c);
  if (k.occupied_count != 0 || k.empty_count != 0) return countLabel(k);
  if ((k.flags & kCellOccluded) == 0) return CellLabel::unseen;
  const GridGeometry& geo = g.geometry();
  const CellCoord nb[4] = {{c.north + 1, c.east}, {c.north - 1, c.east},
                           {c.north, c.east + 1}, {c.north, c.east - 1}};
  for (const CellCoord& n : nb) {
    if (geo.inBounds(n) && g.cell(n).label == CellLabel::empty) return CellLabel::occplane;
  }
  return CellLabel::occluded;
}

void OccupancyMapper::relabelNeighbours(const CellCoord& c) {
  Grid& g = *grid_;
  const GridGeometry& geo = g.geometry();
  const CellCoord nb[4] = {{c.north + 1, c.east}, {c.north - 1, c.east},
                           {c.north, c.east + 1}, {c.north, c.east - 1}};
  for (const CellCoord& n : nb) {
    if (!geo.inBounds(n)) continue;
    // Only never-observed cells (unseen/occluded/occplane) depend on their neighbours, and
    // none of them can become empty: no cascade. An observed neighbour's label depends on its
    // own counters only; if they changed in this beam it is queued and relabelled itself.
    const Cell& k = g.cell(n);
    if (k.occupied_count != 0 || k.empty_count != 0) continue;
    bump(counters_.neighbour_relabels);
    const CellLabel l = computeLabel(n);
    if (l != k.label) {
      g.setLabel(n, l);
      bump(counters_.label_changes);
    }
  }
}

void OccupancyMapper::relabel(const CellCoord& c) {
  Grid& g = *grid_;
  const CellLabel old_label = g.cell(c).label;
  const CellLabel l = computeLabel(c);
  if (l == old_label) return;
  g.setLabel(c, l);
  bump(counters_.label_changes);
  if ((old_label == CellLabel::empty) != (l == CellLabel::empty)) relabelNeighbours(c);
}

bool OccupancyMapper::filterBeam(const Beam& beam, ProjectedBeam& pb, IntegrateResult& r) {
  r = IntegrateResult{};
  bump(counters_.beams_in);
  if (grid_ == nullptr) return false;
  r.verdict = filter_.apply(beam, pb);
  if (r.verdict != BeamVerdict::accepted) {
    r.status = IntegrateStatus::rejected;
    bump(counters_.beams_rejected);
    return false;
  }
  return true;
}

IntegrateResult OccupancyMapper::integrateBeam(const Beam& beam) {
  IntegrateResult r;
  ProjectedBeam pb;
  if (!filterBeam(beam, pb, r)) return r;
  return integrateProjected(pb);
}

std::size_t OccupancyMapper::integrateBeams(const Beam* beams, std::size_t count) {
  if (beams == nullptr || count == 0) return 0;
  // Beam i + 1 is filtered and projected (the beam alone, never the grid) before beam i is
  // traced, so the processor overlaps its trigonometry with beam i's walk. The grid sees the
  // beams in their order: the end state is integrateBeam's, beam by beam.
  ProjectedBeam pb[2];
  IntegrateResult unused;  // a rejected beam's answer: counted by filterBeam, not returned
  bool accepted[2] = {false, false};
  std::size_t integrated = 0;
  accepted[0] = filterBeam(beams[0], pb[0], unused);
  for (std::size_t i = 0; i < count; ++i) {  // bound: count
    const std::size_t cur = i & 1U, next = cur ^ 1U;
    if (i + 1 < count) accepted[next] = filterBeam(beams[i + 1], pb[next], unused);
    if (accepted[cur] && integrateProjected(pb[cur]).status == IntegrateStatus::integrated) {
      ++integrated;
    }
  }
  return integrated;
}

IntegrateResult OccupancyMapper::integrateProjected(const ProjectedBeam& pb) {
  IntegrateResult r;
  if (grid_ == nullptr) return r;
  Grid& g = *grid_;
  const GridGeometry& geo = g.geometry();

  // One walk from the sonar to maximum range, split at the detected cell: the cells before it
  // are free, it is the hit, the cells behind it are in its shadow.
  const TracePlan plan = planSegment(geo, pb.origin_ne, pb.reach_ne);
  if (plan.status == TraceStatus::non_finite || plan.status == TraceStatus::out_of_range) {
    r.status = IntegrateStatus::trace_refused;
    bump(counters_.beams_trace_refused);
    return r;
  }
  r.status = IntegrateStatus::integrated;
  bump(counters_.beams_integrated);
  if (plan.status != TraceStatus::ok) {
    bump(counters_.beams_outside_box);
    return r;
  }
  // A detection outside the box is not in the map: the part inside is all free.
  // The detection lies at parameter range / max_range of the traced segment.
  const std::int32_t hit_step =
      pb.detected ? stepsToParam(plan, geo, static_cast<double>(pb.hit_fraction)) : -1;
  const std::int32_t free_cells = hit_step >= 0 ? hit_step : plan.cells();
  std::uint32_t saturated = 0, marks = 0;
  // Cells whose label must be recomputed are queued and relabelled after the walk: no call in
  // the loop, so its state stays in registers. The end state is the same as relabelling in
  // place (a label depends on the cell's counters, or for an occluded cell on its neighbours'
  // labels, and every to/from-empty change re-labels the neighbours when it is applied).
  std::int32_t* const pending = pending_.data();
  std::int32_t n_pending = 0;  // <= cells on the walk <= pending_.size()
  // Free cells (the hot path): saturating increment; the label is recomputed in place, and the
  // full relabel (neighbours, revision) runs only when it changes.
  // Every beam stops at the first confirmed surface cell on its way (at least
  // kSurfaceMinHits detections and labelled occupied by tau): a missed echo or a
  // detection beyond a known surface is far likelier a sensor error than water seen through
  // it, and letting it through would clear the inside of the structure and pull the surface
  // normals (and so the viewpoints) into it. Unconfirmed cells (outliers in open water) are
  // still cleared by passing beams, as the paper's counting intends (sdd.md, MAP-14).
  bool stopped_at_surface = false;
  // Fast path for the common free cell, already empty: labels are consistent at the start of
  // every beam (MAP-08), so its counters give "empty"; one more pass only lowers tau, so it
  // stays empty and needs no relabel; and a confirmed surface is occupied by tau, so it is
  // none. One byte compare instead of the surface test and the tau products.
  Cell* const cells = &g.cell(0);
  auto indexOf = [cells](const Cell& k) { return static_cast<std::int32_t>(&k - cells); };
  auto free_cell = [&](Cell& k) UVP_MAP_ALWAYS_INLINE {
    if (__builtin_expect(k.label == CellLabel::empty, 1)) {
      if (k.empty_count != kCounterMax) {
        ++k.empty_count;
      } else {
        ++saturated;
      }
      return true;
    }
    if (k.occupied_count >= kSurfaceMinHits && occupiedByTau(k)) {
      stopped_at_surface = true;
      return false;
    }
    if (k.empty_count != kCounterMax) {
      ++k.empty_count;
    } else {
      ++saturated;
    }
    if (k.label != countLabel(k)) pending[n_pending++] = indexOf(k);
    return true;
  };
  auto hit_cell = [&](Cell& k) UVP_MAP_ALWAYS_INLINE {
    if (k.occupied_count < kCounterMax) {
      ++k.occupied_count;
    } else {
      ++saturated;
    }
    if (k.label != countLabel(k)) pending[n_pending++] = indexOf(k);
    return true;
  };
  // Shadow cells: only a never-observed, unmarked cell changes, and (labels being consistent)
  // exactly those are labelled unseen; in steady state the shadow is already marked, so the
  // label byte alone decides (the counters and flags are read only for unseen cells).
  auto shadow_cell = [&](Cell& k) UVP_MAP_ALWAYS_INLINE {
    if (k.label == CellLabel::unseen && k.occupied_count == 0 && k.empty_count == 0 &&
        (k.flags & kCellOccluded) == 0) {
      k.flags = static_cast<std::uint8_t>(k.flags | kCellOccluded);
      ++marks;
      pending[n_pending++] = indexOf(k);
    }
    return true;
  };
  const TraceInfo walk =
      walkSegmentSplitElements(plan, hit_step, cells, free_cell, hit_cell, shadow_cell);
  for (std::int32_t i = 0; i < n_pending; ++i) relabel(geo.coordOf(pending[i]));
  counters_.cells_traversed += static_cast<std::uint64_t>(walk.cells);
  if (stopped_at_surface) {
    bump(counters_.beams_stopped_at_surface);
    counters_.empty_updates += static_cast<std::uint64_t>(walk.cells > 0 ? walk.cells - 1 : 0);
  } else {
    counters_.empty_updates += static_cast<std::uint64_t>(free_cells);
  }
  if (hit_step >= 0 && !stopped_at_surface) bump(counters_.occupied_updates);
  counters_.saturated_updates += saturated;
  counters_.occluded_marks += marks;
  return r;
}

bool OccupancyMapper::lineOfSight(const Vec2f& from_ne, const Vec2f& to_ne,
                                  const CellCoord& target) const {
  const Grid& g = *grid_;
  const GridGeometry& geo = g.geometry();
  const std::int32_t target_idx = geo.indexOf(target);
  std::int32_t visited = 0;
  bool blocked = false;
  const TraceInfo info = traceSegment(geo, from_ne, to_ne, [&](std::int32_t idx) {
    // The camera's own cell is skipped: the vehicle is there, whatever the map says.
    if (visited++ > 0 && idx != target_idx && isObstacle(g.cell(idx).label)) {
      blocked = true;
      return false;
    }
    return true;
  });
  return info.status == TraceStatus::ok && !blocked;
}

CameraResult OccupancyMapper::markCameraFootprint(const Pose2& pose, const CameraParams& camera) {
  CameraResult r;
  if (grid_ == nullptr) return r;
  if (!isFinite(pose.position_ne) || !std::isfinite(pose.yaw_rad)) {
    r.status = CameraStatus::pose_invalid;
    return r;
  }
  if (!std::isfinite(camera.hfov_rad) || !(camera.hfov_rad > 0.0f) || camera.hfov_rad > kPi ||
      !std::isfinite(camera.min_range_m) || !std::isfinite(camera.max_range_m) ||
      camera.min_range_m < 0.0f || !(camera.max_range_m > camera.min_range_m)) {
    r.status = CameraStatus::camera_invalid;
    return r;
  }
  r.status = CameraStatus::ok;
  bump(counters_.camera_frames);
  Grid& g = *grid_;
  const GridGeometry& geo = g.geometry();
  const Vec2f& cam = pose.position_ne;
  const Vec2f axis = headingVector(pose.yaw_rad + cameraAxisBearingRad(camera.side));
  const float cos_half = std::cos(0.5f * camera.hfov_rad);
  const float reach = camera.max_range_m;
  const CellCoord lo = geo.cellOf(cam - Vec2f(reach, reach));
  const CellCoord hi = geo.cellOf(cam + Vec2f(reach, reach));
  const std::int32_t n0 = lo.north < 0 ? 0 : lo.north;
  const std::int32_t e0 = lo.east < 0 ? 0 : lo.east;
  const std::int32_t n1 = hi.north >= geo.cells_north ? geo.cells_north - 1 : hi.north;
  const std::int32_t e1 = hi.east >= geo.cells_east ? geo.cells_east - 1 : hi.east;
  const float q = 0.3f * geo.resolution_m;
  const Vec2f samples[5] = {Vec2f(0, 0), Vec2f(q, q), Vec2f(q, -q), Vec2f(-q, q), Vec2f(-q, -q)};
  // Bounded by the grid side on both axes (the window is clamped to the box).
  for (std::int32_t n = n0; n <= n1; ++n) {
    for (std::int32_t e = e0; e <= e1; ++e) {
      const CellCoord c{n, e};
      Cell& k = g.cell(c);
      if (!isObstacle(k.label)) continue;
      const Vec2f v = geo.centreOf(c) - cam;
      const float d = v.norm();
      if (d < camera.min_range_m || d > camera.max_range_m || d <= 0.0f) continue;
      if (v.dot(axis) < cos_half * d) continue;
      ++r.obstacles_in_footprint;
      bool seen = false;
      for (const Vec2f& s : samples) {
        if (lineOfSight(cam, geo.centreOf(c) + s, c)) {
          seen = true;
          break;
        }
      }
      if (!seen) {
        ++r.hidden;
        continue;
      }
      ++r.visible;
      if ((k.flags & kCellCameraSeen) == 0) {
        k.flags = static_cast<std::uint8_t>(k.flags | kCellCameraSeen);
        ++r.newly_viewed;
      }
      relabel(c);
    }
  }
  counters_.camera_cells_viewed += r.newly_viewed;
  counters_.camera_cells_hidden += r.hidden;
  return r;
}

}  // namespace uvp
