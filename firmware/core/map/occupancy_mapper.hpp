// OccupancyMapper: turns filtered sonar beams and camera frames into the labelled grid
// (Vidal et al. 2017, Sec. III-A; semantics in ../../../../shared/DESIGN.md "Paper semantics",
// choices in sdd.md).
//
// Per accepted beam, traced along its axis from the sonar to the detection (or to maximum range
// when nothing was detected):
//   cells before the detection  empty_count += 1 (saturating at 65535)
//   the detected cell           occupied_count += 1 (saturating)
//   cells behind it, to maximum range, with both counters zero: occluded mark
// and every touched cell whose label can change is recomputed (a pass through an empty cell
// cannot change it: that is the hot path, a counter increment; see sdd.md, MAP-15):
//   occ + empty > 0 : occupied if tau = occ / (occ + empty) > tau_threshold, else empty;
//                     an occupied cell with the camera flag is viewed
//   else occluded mark : occplane if a 4-neighbour is empty, else occluded
//   else unseen
// Every beam stops at the first confirmed surface cell on its way (>= 3 detections and occupied
// by tau): a miss or a detection beyond a known surface is a sensor error, not
// a look through the structure. Unconfirmed cells (open-water outliers) still clear.
// When a cell turns to or from empty, its four neighbours are recomputed (their occplane status
// depends on it). Labels change only through Grid::setLabel (bumps the revision).
//
// Camera: markCameraFootprint() sets the camera flag on every occupied cell in the footprint
// (centre within [min_range, max_range] of the camera and within hfov/2 of the optical axis at
// cameraAxisBearingRad(side) from the bow) that has an unobstructed line of sight: a straight
// segment from the camera to a point of the cell (its centre or one of four points at +-0.3
// cell from it) crossing no other occupied/viewed cell. Those cells become viewed.
//
// Memory: holds a reference to the caller's Grid; no allocation ever. Not thread-safe: one core
// thread calls everything. All loops are bounded by the grid side capacity.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/core/map/beam_filter.hpp"
#include "firmware/core/map/ray_trace.hpp"

namespace uvp {

struct MapperParams {
  SonarParams sonar{};
  float mission_depth_m = 1.5f;  // the plane the map represents (positive down)
  float tau_threshold = 0.1f;    // occupied if occ / (occ + empty) > this; in (0, 1)
  BeamFilterParams filter{};
};

enum class MapperConfigError : std::uint8_t {
  ok = 0,
  grid_not_configured,  // the grid has no cells
  tau_invalid,          // tau_threshold must be finite and in (0, 1)
  sonar_invalid,        // ranges (see BeamFilterConfigError) or beam width not finite/positive
  filter_invalid,       // margins, depths or attitude limits (see BeamFilterConfigError)
};
const char* describe(MapperConfigError e);

enum class IntegrateStatus : std::uint8_t {
  integrated = 0,      // the beam changed the map (or was traced wholly outside the box)
  rejected,            // the filter rejected it; see the verdict
  not_configured,      // configure() has not succeeded
  trace_refused,       // projection produced coordinates the traversal refuses
};
const char* describe(IntegrateStatus s);

struct IntegrateResult {
  IntegrateStatus status = IntegrateStatus::not_configured;
  BeamVerdict verdict = BeamVerdict::accepted;
};

enum class CameraStatus : std::uint8_t {
  ok = 0,
  not_configured,
  pose_invalid,    // non-finite pose
  camera_invalid,  // hfov not in (0, pi], ranges not finite with 0 <= min < max
};
const char* describe(CameraStatus s);

struct CameraResult {
  CameraStatus status = CameraStatus::not_configured;
  std::uint32_t obstacles_in_footprint = 0;  // occupied/viewed cells within range and fov
  std::uint32_t visible = 0;                 // of those, with line of sight
  std::uint32_t newly_viewed = 0;            // of those, flagged for the first time
  std::uint32_t hidden = 0;                  // in footprint but behind another obstacle cell
};

// Counters for everything (saturating 64-bit; they do not wrap in any mission).
struct MapperCounters {
  std::uint64_t beams_in = 0;           // integrateBeam calls
  std::uint64_t beams_integrated = 0;
  std::uint64_t beams_rejected = 0;     // per reason: BeamFilter::count()
  std::uint64_t beams_trace_refused = 0;
  std::uint64_t beams_outside_box = 0;  // accepted but wholly outside the box
  std::uint64_t cells_traversed = 0;    // cells visited by beam traversals
  std::uint64_t empty_updates = 0;
  std::uint64_t beams_stopped_at_surface = 0;  // beams cut at a confirmed surface cell
  std::uint64_t occupied_updates = 0;
  std::uint64_t occluded_marks = 0;     // cells newly marked occluded
  std::uint64_t saturated_updates = 0;  // increments lost to a saturated counter
  std::uint64_t label_changes = 0;
  std::uint64_t neighbour_relabels = 0; // neighbour recomputations after to/from-empty changes
  std::uint64_t camera_frames = 0;
  std::uint64_t camera_cells_viewed = 0;  // cells newly flagged by the camera
  std::uint64_t camera_cells_hidden = 0;  // footprint obstacle cells refused for line of sight
};

class OccupancyMapper {
 public:
  static constexpr std::uint16_t kCounterMax = UINT16_MAX;
  // A cell with at least this many detections that is occupied by tau is a confirmed surface:
  // beams stop there (see integrateBeam). Passes do not unconfirm it below the tau threshold:
  // the face cells of a wall are grazed by the beams that hit their neighbours.
  static constexpr std::uint16_t kSurfaceMinHits = 3;

  // Checks `params` and binds `grid` (which must already be configured; its cells are left as
  // they are). On error the mapper keeps its previous state. O(1).
  MapperConfigError configure(const MapperParams& params, Grid& grid);
  bool configured() const { return grid_ != nullptr; }

  // Filters, projects and traces one beam, updating counters and labels.
  // O(cells on the beam) ~ 2 * max_range / resolution, plus O(1) per label change.
  IntegrateResult integrateBeam(const Beam& beam);
  // The second half of integrateBeam: traces and counts a beam that a BeamFilter configured
  // like filter() has accepted and projected (for callers that filter elsewhere, e.g. a
  // replay, and for the like-for-like comparison with OctoMap in uvp-bench). Not counted in
  // beams_in or the filter's counts. Same complexity as integrateBeam.
  IntegrateResult integrateProjected(const ProjectedBeam& pb);
  // integrateBeam on beams[0..count) in order: the same end state and counters, faster (the
  // filter and projection of the next beam overlap the walk of the current one). Returns how
  // many were integrated. O(count * cells on a beam).
  std::size_t integrateBeams(const Beam* beams, std::size_t count);

  // Marks the obstacle cells the camera sees from `pose`. O(F * L) with F the footprint cells
  // ((2 max_range / res + 2)^2 bounding square) and L the line-of-sight length in cells.
  CameraResult markCameraFootprint(const Pose2& pose, const CameraParams& camera);

  // The label the rules above give cell `c` now (pure; used internally and by tests).
  CellLabel computeLabel(const CellCoord& c) const;

  const MapperCounters& counters() const { return counters_; }
  const BeamFilter& filter() const { return filter_; }
  const MapperParams& params() const { return params_; }

 private:
  // integrateBeam's first half: counts the beam, filters and projects it; false when it is not
  // to be traced (r then holds the answer).
  bool filterBeam(const Beam& beam, ProjectedBeam& pb, IntegrateResult& r);
  void relabel(const CellCoord& c);             // recompute c; neighbours if to/from empty
  void relabelNeighbours(const CellCoord& c);
  bool occupiedByTau(const Cell& k) const {
    // tau > thr  <=>  occ * 1e6 > thr_ppm * (occ + empty), in exact integers: a decimal
    // threshold (0.1) behaves as written at the boundary (1 hit in 10 is not > 0.1).
    const std::uint64_t occ = k.occupied_count;
    return occ * kTauScale > tau_ppm_ * (occ + k.empty_count);
  }
  // Label of an observed cell (occ + empty > 0), from its counters and camera flag alone.
  CellLabel countLabel(const Cell& k) const {
    if (k.occupied_count == 0 || !occupiedByTau(k)) return CellLabel::empty;
    return (k.flags & kCellCameraSeen) != 0 ? CellLabel::viewed : CellLabel::occupied;
  }
  bool lineOfSight(const Vec2f& from_ne, const Vec2f& to_ne, const CellCoord& target) const;

  Grid* grid_ = nullptr;
  MapperParams params_{};
  BeamFilter filter_{};
  static constexpr std::uint64_t kTauScale = 1000000;
  std::uint64_t tau_ppm_ = 100000;  // tau_threshold in parts per million
  MapperCounters counters_{};
  // Cells of the current beam waiting for a relabel (a walk visits < 2 * side cells).
  std::array<std::int32_t, 2 * static_cast<std::size_t>(config::kMaxGridSideCells)> pending_{};
};

}  // namespace uvp
