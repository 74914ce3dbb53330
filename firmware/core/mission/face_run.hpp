// FaceRun: one straight pass along a structure's face at the camera stand-off, with the turns
// before and after it made where the camera cannot see the face.
//
// Why: every camera frame whose axis meets a structure counts in views_within_5deg, and a vehicle
// that turns within camera range of a wall sweeps it obliquely. The ground-truth driver that
// turns only beyond camera range reaches 0.90 and more on the sample worlds; flying viewpoint to
// viewpoint reaches about half of that (host/sim/doc/views-ceiling.md). A face run takes one
// camera viewpoint, finds the face it belongs to on the labelled grid (the straight wall through
// the viewpoint's target, walked both ways until it ends), fits the wall's line, and returns:
//
//   entry pivot ── line start ══════ face ══════ line end ── exit pivot
//
// - the stand-off line parallel to the fitted wall, `lead_m` beyond each end of the face, so the
//   vehicle is straight and square before the face begins and until it has passed;
// - a pivot at each end on the corner's exterior bisector (the corner assumed square),
//   `pivot_distance_m` from the face's end, where the vehicle turns with both faces of a square
//   corner out of camera range. A pivot is used only where the map allows it (valid, inside the
//   box, `pivot_clearance_m` from every obstacle). Where the bisector point does not (a
//   neighbouring structure across a gap), the first such point on the line's own extension, up
//   to the same distance, is the pivot; otherwise the run starts or ends on the line.
// The stand-off line is cut where it comes closer than `line_clearance_m` to any obstacle (a
// reflex corner, a neighbouring structure) and must be a valid motion as a whole. The faces
// meeting this one at square corners are fitted too and fix its direction with it (MIS-29,
// `square_corner_max_rad`, 10 deg; 0 turns it off). A face whose direction the fit does not
// fix to `max_direction_sd_rad` (5 deg) is no run yet (MIS-30).
//
// Pure function of the grid and the risk map; no allocation; every loop bounded by the walk
// length (max_face_m / resolution) times the band (2 band_m / resolution).
#pragma once

#include <cstdint>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/core/plan/risk_map.hpp"
#include "firmware/core/view/object_map.hpp"
#include "firmware/core/view/viewpoints.hpp"

namespace uvp {

constexpr float kSquareCornerMaxRad = 0.17453293f;  // 10 deg (MIS-29)

struct FaceRunParams {
  float standoff_m = 2.5f;         // from the wall, as the camera viewpoints (ViewParams)
  float lead_m = 2.5f;             // line beyond each face end: LOS lookahead + half a metre
  float pivot_distance_m = 5.7f;   // pivot from the face end: camera range + 0.7 m of drift
  float pivot_clearance_m = 5.0f;  // a pivot this far from every obstacle (camera range)
  float line_clearance_m = 1.5f;   // the stand-off line is cut where it comes closer
  float max_gap_m = 1.0f;          // a face continues across unmapped stretches this long
  float band_m = 1.0f;             // the wall is looked for this far either side of its line
  float max_step_offset_m = 0.75f; // the wall may shift this much per step (else it ends)
  float max_face_m = 60.0f;        // walk bound in each direction
  float min_line_m = 1.0f;         // shorter usable lines are no run
  // Shorter faces are no run: over a few cells the wall's direction is not known to 5 deg (a
  // 2 m face seen at grazing angles gave a line 8 deg off).
  float min_face_m = 3.0f;
  // MIS-29: the faces meeting this one at its ends, where their fitted lines lie within this of
  // square to it, fix its direction with it (each fit weighted by how well it knows its slope).
  // On by default at kSquareCornerMaxRad (10 deg, the measured setting,
  // host/sim/doc/monte-carlo.md; MIS-31); 0 turns it off. Must lie in [0, pi/4].
  float square_corner_max_rad = kSquareCornerMaxRad;
  // MIS-30: a face whose fitted direction has a standard error above this is no run yet
  // (status direction_uncertain; the viewpoint is flown to on its own). The error is that of
  // the least-squares slope (with MIS-29, of the slopes combined): the samples' scatter about
  // the line over their spread along it. Early in a structure's mapping a few cells round a
  // corner fit a diagonal: single-block seed 10 (with MIS-25) flew a run 31 deg off its face,
  // 26 frames all oblique, on five samples whose slope was known to 12 deg; the runs along
  // mapped faces are known to 0.3-2 deg. 0 turns the check off. Must lie in [0, pi/4].
  float max_direction_sd_rad = 0.08726646f;  // 5 deg, the views' own tolerance
};

enum class FaceRunParamsError : std::uint8_t {
  ok = 0,
  not_finite,          // a parameter is NaN or infinite
  standoff_not_positive,
  lengths_not_positive,  // lead, pivot distance, gap, band, step offset, max face, min line, min face
  square_corner_out_of_range,  // square_corner_max_rad outside [0, pi/4]
  direction_sd_out_of_range,   // max_direction_sd_rad outside [0, pi/4]
  clearance_out_of_order,  // need 0 < line_clearance <= standoff, pivot_clearance >= 0
};
FaceRunParamsError validate(const FaceRunParams& p);
const char* describe(FaceRunParamsError e);

enum class FaceRunStatus : std::uint8_t {
  ok = 0,
  no_face,         // fewer than three wall samples, or a face shorter than min_face_m
  line_blocked,    // the stand-off line is not valid near the viewpoint, or too short
  direction_uncertain,  // the face's direction is not known to max_direction_sd_rad (MIS-30)
  bad_input,       // non-finite viewpoint, grid or risk map not ready
};
const char* describe(FaceRunStatus s);

struct FaceRun {
  Vec2f entry_ne{0.0f, 0.0f};       // arrive here (a pivot, or line_start_ne)
  Vec2f line_start_ne{0.0f, 0.0f};  // the straight pass along the face...
  Vec2f line_end_ne{0.0f, 0.0f};    // ...to here
  Vec2f exit_ne{0.0f, 0.0f};        // leave to here (a pivot, or line_end_ne)
  Vec2f face_start_ne{0.0f, 0.0f};  // the line's points abreast of the face's two ends: between
  Vec2f face_end_ne{0.0f, 0.0f};    // them the camera looks at the face (MIS-25's pass)
  bool wide_entry = false;          // entry_ne is a pivot out of camera range
  bool wide_exit = false;
  bool cut_start = false;           // the line begins short of its lead (cut near an obstacle)
  float heading_rad = 0.0f;         // along the line, camera toward the face
  float face_length_m = 0.0f;       // the wall between its two ends, on the fitted line
  std::int32_t wall_samples = 0;    // wall points the line was fitted to
};

// The run for camera viewpoint `vp` (its heading along the face, normal_ne outward from the
// wall, position at the stand-off). `risk` must be refreshed on `grid`.
FaceRunStatus planFaceRun(const Grid& grid, const RiskMap& risk, const Viewpoint& vp,
                          const FaceRunParams& params, FaceRun& run);

// MIS-23: whether run line b (b_start -> b_end, flown in that direction) flies the same face as
// the earlier line a: directions within kSameFaceAngleRad of each other, signed (the camera looks
// to one side, so the two walls of a 5 m gap, whose stand-off lines coincide, are flown in
// opposite directions), b's middle within kSameFaceOffsetM of a's line, and at least
// kSameFaceOverlap of b's length beside a (a face found longer since is a new face: its new part
// was never flown). False for a line shorter than a millimetre or non-finite ends. O(1).
constexpr float kSameFaceAngleRad = 0.34906585f;  // 20 deg
constexpr float kSameFaceOffsetM = 1.0f;
constexpr float kSameFaceOverlap = 0.8f;
bool sameFaceLine(const Vec2f& a_start, const Vec2f& a_end, const Vec2f& b_start,
                  const Vec2f& b_end);

// What cut a run's line at its start (MIS-19), told by the obstacle cell nearest to a point
// of the line that was refused (the explorer asks one cell before the line's start), among the
// cells of the structures `objects` tracks and does not ignore: a single outlier cell, or an
// untracked fragment, is no structure.
enum class LineCut : std::uint8_t {
  no_structure = 0,  // none within reach_m: the box's edge, or outlier cells, cut the line
  own_structure,     // the structure `own` (the run's own wall turning across it: reflex corner)
  neighbour,         // another structure (across a gap), or `own` is kNoStructure
};
const char* describe(LineCut c);
// `objects` must be refreshed on `grid`. O((2 reach_m / resolution + 1)^2) cells, clamped to the
// box; non-finite input or reach_m <= 0 gives no_structure.
LineCut classifyLineCut(const Grid& grid, const ObjectMap& objects, const Vec2f& refused_ne,
                        std::uint16_t own, float reach_m);

}  // namespace uvp
