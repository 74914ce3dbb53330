// Face runs (MIS-18 in firmware/core/mission/sdd.md): planFaceRun on hand-labelled grids.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "firmware/core/mission/face_run.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/mission/block.hpp"

using namespace uvp;
using uvp::test::Block;

namespace {

Grid g_grid;      // static storage, as on the vehicle
RiskMap g_risk;

// A 60 m x 60 m box at 0.5 m, every cell empty but those inside the blocks (occupied).
void makeMap(std::initializer_list<Block> rects) {
  GridGeometry g;
  REQUIRE(GridGeometry::make(Vec2f(-30.0f, -30.0f), Vec2f(60.0f, 60.0f), 0.5f, g) == GridConfigError::ok);
  REQUIRE(g_grid.configure(g) == GridConfigError::ok);
  for (std::int32_t i = 0; i < g.cellCount(); ++i) {
    const CellCoord c = g.coordOf(i);
    const Vec2f p = g.centreOf(c);
    bool inside = false;
    for (const Block& r : rects) inside = inside || r.distance(p) == 0.0f;
    g_grid.setLabel(c, inside ? CellLabel::occupied : CellLabel::empty);
  }
  RiskParams rp;
  rp.vehicle_radius_m = 0.9f;
  REQUIRE(g_risk.setParams(rp) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
}

// A camera viewpoint (camera on the right) 2.5 m out from the wall point `wall_ne` along the
// outward normal at `normal_deg`, heading along the wall with the wall on its right.
Viewpoint cameraViewpoint(const Vec2f& wall_ne, float normal_deg) {
  Viewpoint v;
  v.kind = ViewpointKind::camera;
  v.normal_ne = headingVector(degToRad(normal_deg));
  v.position_ne = wall_ne + 2.5f * v.normal_ne;
  v.heading_rad = wrapPi(degToRad(normal_deg) + kPi / 2.0f);  // right camera axis = -normal
  v.target = g_grid.geometry().cellOf(wall_ne - 0.25f * v.normal_ne);
  return v;
}

float headingErrorDeg(float a_rad, float b_deg) { return std::fabs(radToDeg(wrapPi(a_rad - degToRad(b_deg)))); }

}  // namespace

TEST_CASE("MIS-18 a face run flies the whole face straight, square, with pivots out of camera range",
          "[face_run]") {
  // A 12 m x 4 m block; the viewpoint looks at the south face 2 m from its east end. The face
  // runs from east -6 to +6; flying it with the camera (right) on it means heading west.
  const Block block{0.0f, 4.0f, -6.0f, 6.0f};
  makeMap({block});
  const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, 4.0f), 180.0f);
  FaceRunParams params;
  FaceRun run;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, run) == FaceRunStatus::ok);
  INFO("start " << run.line_start_ne.transpose() << " end " << run.line_end_ne.transpose()
                << " entry " << run.entry_ne.transpose() << " exit " << run.exit_ne.transpose());
  CHECK(headingErrorDeg(run.heading_rad, -90.0f) < 1.0f);
  // Along the face, at the stand-off (the map knows the wall to half a cell).
  for (float f = 0.0f; f <= 1.0f; f += 0.1f) {
    const Vec2f p = run.line_start_ne + f * (run.line_end_ne - run.line_start_ne);
    CHECK(std::fabs(p.x() - (0.0f - 2.5f)) < 0.4f);
  }
  // Beyond both ends of the face by the lead (within a cell).
  CHECK(run.line_start_ne.y() >= 6.0f + params.lead_m - 0.5f);
  CHECK(run.line_end_ne.y() <= -6.0f - params.lead_m + 0.5f);
  CHECK(run.face_length_m == Approx(12.0f).margin(1.0f));
  // Both turns out of camera range of the block, and every leg a valid motion.
  REQUIRE(run.wide_entry);
  REQUIRE(run.wide_exit);
  CHECK(block.distance(run.entry_ne) >= 5.0f);
  CHECK(block.distance(run.exit_ne) >= 5.0f);
  CHECK(g_risk.motionValid(run.entry_ne, run.line_start_ne));
  CHECK(g_risk.motionValid(run.line_start_ne, run.line_end_ne));
  CHECK(g_risk.motionValid(run.line_end_ne, run.exit_ne));
  // The entry lies before the face and out from it, the exit after it: the legs to and from the
  // line point the camera past the face's ends.
  CHECK(run.entry_ne.y() > 6.0f);
  CHECK(run.exit_ne.y() < -6.0f);
  CHECK(run.entry_ne.x() < -2.5f);
  CHECK(run.exit_ne.x() < -2.5f);
  CHECK_FALSE(run.cut_start);
}

TEST_CASE("MIS-18 a viewpoint at a corner, normal between two faces, runs along one face, not the diagonal",
          "[face_run]") {
  // Near the south-east corner of a 12 m x 4 m block, the normal estimate points south-east.
  const Block block{0.0f, 4.0f, -6.0f, 6.0f};
  makeMap({block});
  const float normal_deg = GENERATE(140.0f, 150.0f, 160.0f);
  const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, 5.5f), normal_deg);
  FaceRun run;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, FaceRunParams{}, run) == FaceRunStatus::ok);
  INFO("normal " << normal_deg << " heading " << radToDeg(run.heading_rad));
  // The south face (12 m) is the longer of the two faces at that corner.
  CHECK(headingErrorDeg(run.heading_rad, -90.0f) < 2.0f);
  CHECK(run.face_length_m > 10.0f);
}

TEST_CASE("MIS-18 near another structure the line is cut and the turn is not called out of range",
          "[face_run]") {
  // A wall across the west end of the south face's stand-off line, 2 m beyond the face's end:
  // a reflex corner. The line must stop 1.5 m short of it, and there is no pivot at that end.
  const Block block{0.0f, 4.0f, -6.0f, 6.0f};
  const Block wall{-10.0f, 4.0f, -9.0f, -8.0f};
  makeMap({block, wall});
  const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, 2.0f), 180.0f);
  FaceRunParams params;
  FaceRun run;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, run) == FaceRunStatus::ok);
  INFO("end " << run.line_end_ne.transpose() << " exit " << run.exit_ne.transpose());
  CHECK(wall.distance(run.line_end_ne) >= params.line_clearance_m - 0.5f);
  CHECK(run.line_end_ne.y() > -8.0f);
  CHECK_FALSE(run.wide_exit);
  CHECK(run.exit_ne == run.line_end_ne);
  // The east end is free: its pivot stays, and the line is not cut there.
  CHECK(run.wide_entry);
  CHECK_FALSE(run.cut_start);
}

TEST_CASE("MIS-19 a line cut at its start says so, and has no pivot there", "[face_run]") {
  // The same reflex corner at the east end, where the run (heading west) begins.
  const Block block{0.0f, 4.0f, -6.0f, 6.0f};
  const Block wall{-10.0f, 4.0f, 8.0f, 9.0f};
  makeMap({block, wall});
  const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, -2.0f), 180.0f);
  FaceRunParams params;
  FaceRun run;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, run) == FaceRunStatus::ok);
  INFO("start " << run.line_start_ne.transpose() << " entry " << run.entry_ne.transpose());
  CHECK(run.cut_start);
  CHECK(run.line_start_ne.y() < 8.0f);
  CHECK(wall.distance(run.line_start_ne) >= params.line_clearance_m - 0.5f);
  CHECK_FALSE(run.wide_entry);
  CHECK(run.entry_ne == run.line_start_ne);
  CHECK(run.wide_exit);  // the west end is free
}

namespace {
ObjectMap g_objects;  // static storage (about 1 MB)

// planFaceRun for a camera viewpoint on the block's south face, then what cut its line's start,
// asked as the explorer asks it: one cell before the start, within the line clearance + a cell.
LineCut cutOfRun(const Viewpoint& vp, FaceRun& run) {
  const FaceRunParams params;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, run) == FaceRunStatus::ok);
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  const float res = g_grid.geometry().resolution_m;
  const Vec2f refused = run.line_start_ne - res * headingVector(run.heading_rad);
  return classifyLineCut(g_grid, g_objects, refused, g_objects.structureOf(vp.target),
                         params.line_clearance_m + res);
}
}  // namespace

TEST_CASE("MIS-19 a cut line is told by what cut it: its own structure, a neighbour or none",
          "[face_run]") {
  // The run along the south face of a 12 m x 4 m block heads west; its start is at the east end.
  const Block block{0.0f, 4.0f, -6.0f, 6.0f};
  const Viewpoint vp_at = cameraViewpoint(Vec2f(0.0f, -2.0f), 180.0f);
  FaceRun run;
  SECTION("a wall joined to the block's east end: a reflex corner of one structure") {
    makeMap({block, Block{-10.0f, 4.0f, 6.0f, 7.0f}});
    const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, -2.0f), 180.0f);
    CHECK(cutOfRun(vp, run) == LineCut::own_structure);
    CHECK(run.cut_start);
  }
  SECTION("a wall 2 m beyond the east end: another structure across a gap") {
    makeMap({block, Block{-10.0f, 4.0f, 8.0f, 9.0f}});
    const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, -2.0f), 180.0f);
    CHECK(cutOfRun(vp, run) == LineCut::neighbour);
    CHECK(run.cut_start);
    // Without a known structure of its own, a run cannot tell a corner from a neighbour.
    const float res = g_grid.geometry().resolution_m;
    const Vec2f refused = run.line_start_ne - res * headingVector(run.heading_rad);
    CHECK(classifyLineCut(g_grid, g_objects, refused, kNoStructure, 2.0f) == LineCut::neighbour);
  }
  SECTION("one outlier cell on the line: no structure") {
    makeMap({block});
    g_grid.setLabel(g_grid.geometry().cellOf(Vec2f(-2.5f, 9.0f)), CellLabel::occupied);
    REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
    const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, -2.0f), 180.0f);
    CHECK(cutOfRun(vp, run) == LineCut::no_structure);
    CHECK(run.cut_start);
  }
  SECTION("the box's east edge: no structure") {
    const Block near_edge{0.0f, 4.0f, 16.0f, 28.5f};  // the box ends at east 30
    makeMap({near_edge});
    const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, 22.0f), 180.0f);
    CHECK(cutOfRun(vp, run) == LineCut::no_structure);
    CHECK(run.cut_start);
  }
  SECTION("bad input: no structure, never a neighbour") {
    makeMap({block, Block{-10.0f, 4.0f, 8.0f, 9.0f}});
    REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
    const std::uint16_t own = g_objects.structureOf(vp_at.target);
    CHECK(classifyLineCut(g_grid, g_objects, Vec2f(NAN, 0.0f), own, 2.0f) == LineCut::no_structure);
    CHECK(classifyLineCut(g_grid, g_objects, Vec2f(-2.5f, 7.0f), own, 0.0f) == LineCut::no_structure);
    CHECK(classifyLineCut(g_grid, g_objects, Vec2f(-2.5f, 7.0f), own, NAN) == LineCut::no_structure);
    CHECK(classifyLineCut(g_grid, g_objects, Vec2f(500.0f, 500.0f), own, 2.0f) == LineCut::no_structure);
  }
}

TEST_CASE("MIS-18 in a 5 m gap between two blocks the turn moves out along the line, clear of both",
          "[face_run]") {
  // Two 12 m x 14.5 m blocks 5 m apart, as in blocks4. The run along block A's face in the gap
  // heads south; at the gap's mouth the bisector point lies 4.2 m from block B's corner, within
  // camera range, so the turn is made further on along the line instead, out of range of both.
  const Block a{0.0f, 12.0f, 0.0f, 14.5f};
  const Block b{0.0f, 12.0f, 19.5f, 34.0f};
  makeMap({a, b});
  const Viewpoint vp = cameraViewpoint(Vec2f(6.0f, 14.5f), 90.0f);
  FaceRunParams params;
  FaceRun run;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, run) == FaceRunStatus::ok);
  INFO("end " << run.line_end_ne.transpose() << " exit " << run.exit_ne.transpose());
  CHECK(headingErrorDeg(run.heading_rad, 180.0f) < 1.0f);
  REQUIRE(run.wide_exit);
  // On the line's extension beyond the face's south end, not on the bisector toward block B.
  CHECK(std::fabs(run.exit_ne.y() - run.line_end_ne.y()) < 0.1f);
  CHECK(run.exit_ne.x() < run.line_end_ne.x());
  // Clear of both blocks by the camera range, to within the map's cell.
  CHECK(a.distance(run.exit_ne) >= params.pivot_clearance_m - 0.5f);
  CHECK(b.distance(run.exit_ne) >= params.pivot_clearance_m - 0.5f);
  // No further out than the pivot distance.
  CHECK((run.exit_ne - run.line_end_ne).norm() <= params.pivot_distance_m + 1e-3f);
}

TEST_CASE("MIS-18 a 2 m face is no run at the default min_face_m (3 m); at 1.5 m it is, square",
          "[face_run]") {
  // A 2 m x 1.5 m post: its south face spans four cells, 1.5 m between their centres.
  const Block post{0.0f, 1.5f, -1.0f, 1.0f};
  makeMap({post});
  const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, 0.0f), 180.0f);
  FaceRunParams params;
  FaceRun run;
  CHECK(planFaceRun(g_grid, g_risk, vp, params, run) == FaceRunStatus::no_face);
  params.min_face_m = 1.5f;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, run) == FaceRunStatus::ok);
  CHECK(run.face_length_m == Approx(1.5f).margin(0.15f));
  CHECK(headingErrorDeg(run.heading_rad, -90.0f) < 1.0f);
  CHECK(std::fabs(run.line_start_ne.x() - (0.0f - 2.5f)) < 0.4f);
  // The line runs past both ends by the lead, as on a long face.
  CHECK(run.line_start_ne.y() >= 1.0f + params.lead_m - 0.5f);
  CHECK(run.line_end_ne.y() <= -1.0f - params.lead_m + 0.5f);
}

TEST_CASE("MIS-29 a ragged face takes its direction from the clean faces it meets at square corners",
          "[face_run][MIS-29]") {
  // The outline of a 6 m x 10 m block as a sonar maps it: one cell thick, inside unknown. The
  // north face is mapped only over its west 7 m, and raggedly: its east 3 m stand a cell proud
  // (outliers and a slow count, as on single-block seed 6, whose north face was flown 4.7 deg
  // off). The west face is clean.
  const Block west{0.0f, 6.0f, -5.0f, -4.5f};
  const Block south{0.0f, 0.5f, -5.0f, 5.0f};
  const Block north{5.5f, 6.0f, -5.0f, 2.0f};
  const Block proud{6.0f, 6.5f, -1.0f, 2.0f};
  makeMap({west, south, north, proud});
  const Viewpoint vp = cameraViewpoint(Vec2f(6.0f, -3.0f), 0.0f);  // heading east, camera south
  FaceRunParams params;
  REQUIRE(params.square_corner_max_rad == kSquareCornerMaxRad);  // on by default (MIS-31)
  params.square_corner_max_rad = 0.0f;                             // off: the face's own fit
  FaceRun alone;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, alone) == FaceRunStatus::ok);
  CAPTURE(radToDeg(alone.heading_rad));
  CHECK(headingErrorDeg(alone.heading_rad, 90.0f) > 3.0f);  // the face's own fit: off
  params.square_corner_max_rad = kSquareCornerMaxRad;
  FaceRun squared;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, squared) == FaceRunStatus::ok);
  CAPTURE(radToDeg(squared.heading_rad));
  CHECK(headingErrorDeg(squared.heading_rad, 90.0f) < 2.0f);  // well inside the 5 deg band
  // Still the same face, at the stand-off from its mapped surface.
  CHECK(squared.wall_samples == alone.wall_samples);
  CHECK(squared.line_start_ne.x() == Approx(6.0f + 2.5f).margin(0.5f));
  // A neighbour 15 deg off square is no square corner: the clean 4 m north face of a block whose
  // 8 m west side leans (a trapezoid) keeps its own direction; the side is not used.
  GridGeometry g = g_grid.geometry();
  for (std::int32_t i = 0; i < g.cellCount(); ++i) {
    const CellCoord c = g.coordOf(i);
    const Vec2f p = g.centreOf(c);
    const bool north_face = p.x() > 5.5f && p.x() < 6.0f && p.y() > -5.0f && p.y() < -1.0f;
    // The leaning west side: from the north-west corner south-east, 15 deg off square.
    const float lean_east = -5.0f + (6.0f - p.x()) * std::tan(degToRad(15.0f));
    const bool west_side = p.x() > -2.0f && p.x() < 6.0f && std::fabs(p.y() - lean_east) < 0.3f;
    g_grid.setLabel(c, north_face || west_side ? CellLabel::occupied : CellLabel::empty);
  }
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  FaceRun leaning;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, leaning) == FaceRunStatus::ok);
  CAPTURE(radToDeg(leaning.heading_rad));
  CHECK(headingErrorDeg(leaning.heading_rad, 90.0f) < 1.0f);  // 10.3 deg off with the side used
}

TEST_CASE("MIS-30 a face whose direction the map does not fix yet is no run; a mapped face is",
          "[face_run][MIS-30]") {
  // Early in a block's mapping (single-block seed 10): of its north-east corner the sonar has
  // the last 3 m of the north face and 3 m of the east face. A viewpoint on the north face
  // 1.25 m from the corner, its normal 9.4 deg off north (as the map's normal was there), finds
  // the wall round the corner: the fit over its seven samples is 12.8 deg off the face, and the
  // run along it would be flown so (seed 10's, on five samples, 31 deg).
  const Block north{5.5f, 6.0f, 2.0f, 5.0f};
  const Block east{3.0f, 6.0f, 4.5f, 5.0f};
  makeMap({north, east});
  const Viewpoint vp = cameraViewpoint(Vec2f(6.0f, 3.75f), 9.4f);
  FaceRunParams params;
  const float default_sd_rad = params.max_direction_sd_rad;
  REQUIRE(default_sd_rad == Approx(degToRad(5.0f)));  // on by default
  params.max_direction_sd_rad = 0.0f;                 // off
  FaceRun off_face;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, off_face) == FaceRunStatus::ok);
  CAPTURE(radToDeg(off_face.heading_rad), off_face.wall_samples);
  CHECK(headingErrorDeg(off_face.heading_rad, 90.0f) > 5.0f);
  params.max_direction_sd_rad = default_sd_rad;
  FaceRun gated;
  CHECK(planFaceRun(g_grid, g_risk, vp, params, gated) == FaceRunStatus::direction_uncertain);
  // The same face mapped over its length is known well within 5 deg: a run, as without the gate.
  const Block whole_north{5.5f, 6.0f, -5.0f, 5.0f};
  makeMap({whole_north, east});
  FaceRun mapped;
  REQUIRE(planFaceRun(g_grid, g_risk, vp, params, mapped) == FaceRunStatus::ok);
  CHECK(headingErrorDeg(mapped.heading_rad, 90.0f) < 1.0f);
  CHECK(std::string(describe(FaceRunStatus::direction_uncertain)).find("direction") != std::string::npos);
}

TEST_CASE("MIS-18 bad inputs get a defined answer; planning a run allocates nothing", "[face_run]") {
  const Block block{0.0f, 4.0f, -6.0f, 6.0f};
  makeMap({block});
  FaceRun run;
  // No wall through the target: open water.
  Viewpoint open = cameraViewpoint(Vec2f(-15.0f, 0.0f), 180.0f);
  CHECK(planFaceRun(g_grid, g_risk, open, FaceRunParams{}, run) == FaceRunStatus::no_face);
  // Non-finite viewpoint.
  Viewpoint bad = cameraViewpoint(Vec2f(0.0f, 0.0f), 180.0f);
  bad.heading_rad = std::nanf("");
  CHECK(planFaceRun(g_grid, g_risk, bad, FaceRunParams{}, run) == FaceRunStatus::bad_input);
  // A stand-off line inside another structure.
  makeMap({block, Block{-4.0f, -1.0f, -10.0f, 10.0f}});
  const Viewpoint blocked = cameraViewpoint(Vec2f(0.0f, 0.0f), 180.0f);
  CHECK(planFaceRun(g_grid, g_risk, blocked, FaceRunParams{}, run) == FaceRunStatus::line_blocked);
  // Parameters: each refusal names the problem.
  FaceRunParams p;
  p.line_clearance_m = 3.0f;  // more than the stand-off
  CHECK(validate(p) == FaceRunParamsError::clearance_out_of_order);
  CHECK(planFaceRun(g_grid, g_risk, cameraViewpoint(Vec2f(0.0f, 0.0f), 180.0f), p, run) ==
        FaceRunStatus::bad_input);
  p = FaceRunParams{};
  p.band_m = std::nanf("");
  CHECK(validate(p) == FaceRunParamsError::not_finite);
  p = FaceRunParams{};
  p.lead_m = 0.0f;
  CHECK(validate(p) == FaceRunParamsError::lengths_not_positive);
  p = FaceRunParams{};
  p.square_corner_max_rad = -0.1f;  // MIS-29
  CHECK(validate(p) == FaceRunParamsError::square_corner_out_of_range);
  p.square_corner_max_rad = 1.0f;  // beyond pi/4: no corner is square to that
  CHECK(validate(p) == FaceRunParamsError::square_corner_out_of_range);
  p.square_corner_max_rad = std::nanf("");
  CHECK(validate(p) == FaceRunParamsError::not_finite);
  p = FaceRunParams{};
  p.max_direction_sd_rad = -0.01f;  // MIS-30
  CHECK(validate(p) == FaceRunParamsError::direction_sd_out_of_range);
  p.max_direction_sd_rad = 1.0f;
  CHECK(validate(p) == FaceRunParamsError::direction_sd_out_of_range);
  CHECK(std::string(describe(FaceRunParamsError::direction_sd_out_of_range)).find("direction") != std::string::npos);
  CHECK(std::string(describe(FaceRunParamsError::square_corner_out_of_range)).find("square corner") != std::string::npos);
  CHECK(std::string(describe(FaceRunParamsError::clearance_out_of_order)).find("clearance") != std::string::npos);
  CHECK(std::string(describe(FaceRunStatus::line_blocked)).find("blocked") != std::string::npos);

  makeMap({block});
  const Viewpoint vp = cameraViewpoint(Vec2f(0.0f, 0.0f), 180.0f);
  const test::AllocationGuard guard;
  const FaceRunStatus status = planFaceRun(g_grid, g_risk, vp, FaceRunParams{}, run);
  CHECK(guard.allocations() == 0);
  CHECK(status == FaceRunStatus::ok);
}

TEST_CASE("MIS-23 sameFaceLine tells a second flight of a face from another face", "[face_run]") {
  // The earlier run: 20 m east along north = 2.5 (the camera on the left looks north at a wall).
  const Vec2f a0(2.5f, 0.0f), a1(2.5f, 20.0f);
  SECTION("the same line, or one shifted a little across and along it, is the same face") {
    CHECK(sameFaceLine(a0, a1, a0, a1));
    CHECK(sameFaceLine(a0, a1, Vec2f(3.3f, 1.0f), Vec2f(3.3f, 19.0f)));  // 0.8 m across
    CHECK(sameFaceLine(a0, a1, Vec2f(2.5f, 3.0f), Vec2f(2.5f, 23.0f)));  // 85 % beside a
    // 15 deg off the earlier line's direction, its middle on it.
    const float off = degToRad(15.0f);
    const Vec2f mid(2.5f, 10.0f), half = 9.0f * Vec2f(std::sin(off), std::cos(off));
    CHECK(sameFaceLine(a0, a1, mid - half, mid + half));
  }
  SECTION("flown the other way: the wall across a gap, whose stand-off line coincides") {
    CHECK_FALSE(sameFaceLine(a0, a1, a1, a0));
  }
  SECTION("too far across, too oblique, or mostly beyond the earlier line's ends") {
    CHECK_FALSE(sameFaceLine(a0, a1, Vec2f(3.6f, 0.0f), Vec2f(3.6f, 20.0f)));  // 1.1 m across
    const float off = degToRad(25.0f);
    const Vec2f mid(2.5f, 10.0f), half = 9.0f * Vec2f(std::sin(off), std::cos(off));
    CHECK_FALSE(sameFaceLine(a0, a1, mid - half, mid + half));
    // The face found longer since: 40 m, of which 20 m beside the earlier line.
    CHECK_FALSE(sameFaceLine(a0, a1, Vec2f(2.5f, 0.0f), Vec2f(2.5f, 40.0f)));
    CHECK_FALSE(sameFaceLine(a0, a1, Vec2f(2.5f, 25.0f), Vec2f(2.5f, 45.0f)));  // no overlap
  }
  SECTION("degenerate or non-finite lines are no face") {
    CHECK_FALSE(sameFaceLine(a0, a0, a0, a1));
    CHECK_FALSE(sameFaceLine(a0, a1, a1, a1));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    CHECK_FALSE(sameFaceLine(a0, a1, Vec2f(nan, 0.0f), a1));
    CHECK_FALSE(sameFaceLine(Vec2f(2.5f, nan), a1, a0, a1));
  }
}
