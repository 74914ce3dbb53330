#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <string>

#include "firmware/core/view/next_best_view.hpp"
#include "firmware/core/view/viewpoints.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/view/synthetic_maps.hpp"

using namespace uvp;
using namespace uvp::test;

namespace {
Grid g_grid;
Grid g_other;
ObjectMap g_objects;
ViewpointGenerator g_gen;
ViewpointSet g_set;

constexpr float kTol = 1e-3f;

// Straight wall (a new structure, nothing viewed): rows 50..51 (north 25..26 m), cols 10..69
// (east 5..35 m) of an 80 x 80 box at 0.5 m; water south of it, occluded north of it, occplane
// where the occluded region touches the water beyond the wall's ends.
void paintStraightWall() {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 50, 0, 79, 79, CellLabel::occluded);
  paintRect(g_grid, 50, 10, 51, 69, CellLabel::occupied);
  markOccplane(g_grid);
}

GenerateStatus run(const ViewParams& p = ViewParams{}) {
  REQUIRE(g_gen.configure(p) == ViewParamsError::ok);
  const ObjectMapStatus os = g_objects.refresh(g_grid, p.min_structure_area_m2);
  REQUIRE((os == ObjectMapStatus::ok || os == ObjectMapStatus::capacity_reached));
  return g_gen.generate(g_grid, g_objects, g_set);
}

// The validity rules every kept viewpoint meets wherever it was placed (on its normal, flipped,
// turned): it stands on known water, its circle is clear of obstacles, it sees its target.
void checkStandsClearInSight(const Viewpoint& v, const ViewParams& p) {
  CHECK(g_grid.label(g_grid.geometry().cellOf(v.position_ne)) == CellLabel::empty);
  CHECK(circleClearOfObstacles(g_grid, v.position_ne, p.vehicle_radius_m));
  CHECK(lineOfSightClear(g_grid, v.position_ne, v.target));
}

// Independent checks of one viewpoint against the rules, by brute force over the grid.
void checkViewpointIndependently(const Viewpoint& vp, const ViewParams& p) {
  const GridGeometry& geo = g_grid.geometry();
  const Vec2f target_c = geo.centreOf(vp.target);
  const float standoff = vp.kind == ViewpointKind::range ? p.range_standoff_m : p.camera_standoff_m;
  INFO("viewpoint " << kindName(vp.kind) << " at " << vp.position_ne.x() << "," << vp.position_ne.y()
                    << " target " << vp.target.north << "," << vp.target.east);
  CHECK((vp.position_ne - target_c).norm() == Approx(standoff).margin(kTol));
  CHECK(vp.normal_ne.norm() == Approx(1.0f).margin(kTol));
  CHECK((target_c + standoff * vp.normal_ne - vp.position_ne).norm() < kTol);
  // The camera's optical axis points at the target.
  const float axis = vp.heading_rad + cameraAxisBearingRad(p.camera_side);
  CHECK(std::fabs(wrapPi(axis - headingOf(target_c - vp.position_ne))) < kTol);
  // Target kind.
  if (vp.kind == ViewpointKind::camera) {
    CHECK(g_grid.label(vp.target) == CellLabel::occupied);
  } else {
    CHECK(g_grid.label(vp.target) == CellLabel::occplane);
  }
  CHECK(isObstacle(g_grid.label(vp.anchor)));
  CHECK(g_objects.structureOf(vp.anchor) == vp.structure);
  // Inside the box with the whole circle, centre on known water.
  const Vec2f rel = vp.position_ne - geo.origin_ne;
  CHECK(rel.x() >= p.vehicle_radius_m);
  CHECK(rel.y() >= p.vehicle_radius_m);
  CHECK(rel.x() <= geo.sizeM().x() - p.vehicle_radius_m);
  CHECK(rel.y() <= geo.sizeM().y() - p.vehicle_radius_m);
  CHECK(g_grid.label(geo.cellOf(vp.position_ne)) == CellLabel::empty);
  // Clearance: every obstacle cell's square is at least the radius away from the centre.
  for (std::int32_t n = 0; n < geo.cells_north; ++n) {
    for (std::int32_t e = 0; e < geo.cells_east; ++e) {
      if (!isObstacle(g_grid.label(CellCoord{n, e}))) continue;
      const Vec2f c = geo.centreOf(CellCoord{n, e});
      const float dn = std::fmax(std::fabs(c.x() - vp.position_ne.x()) - 0.25f, 0.0f);
      const float de = std::fmax(std::fabs(c.y() - vp.position_ne.y()) - 0.25f, 0.0f);
      CHECK(dn * dn + de * de >= p.vehicle_radius_m * p.vehicle_radius_m);
    }
  }
  // Line of sight by dense sampling (1 cm) of the segment.
  const Vec2f d = target_c - vp.position_ne;
  const int samples = static_cast<int>(d.norm() / 0.01f);
  for (int k = 0; k < samples; ++k) {
    const CellCoord c = geo.cellOf(vp.position_ne + d * (static_cast<float>(k) / static_cast<float>(samples)));
    if (c == vp.target) break;
    CHECK_FALSE(isObstacle(g_grid.label(c)));
  }
}
}  // namespace

TEST_CASE("VIEW-V01 straight wall, nothing viewed: camera viewpoints stand out along the normal",
          "[view][viewpoints][VIEW-V01][VIEW-08][VIEW-09][VIEW-10][VIEW-11]") {
  paintStraightWall();
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  const GenerateStats& st = g_gen.stats();
  CHECK(st.camera_candidates == 60);  // every surface cell of the wall's face (row 50)
  CHECK(st.range_candidates == 2);    // the occplane cells beyond both ends of the wall
  std::size_t camera = 0;
  std::uint32_t camera_members = 0;
  float last_east = -1.0f;
  for (const Viewpoint& vp : g_set) {
    checkViewpointIndependently(vp, p);
    if (vp.kind != ViewpointKind::camera) continue;
    ++camera;
    camera_members += vp.merged_count;
    // Face at north 25.0 m (row 50 starts there), target centres at 25.25 m: 2.5 m out.
    CHECK(vp.target.north == 50);
    CHECK(vp.position_ne.x() == Approx(25.25f - 2.5f).margin(kTol));
    CHECK(vp.position_ne.y() == Approx(g_grid.geometry().centreOf(vp.target).y()).margin(kTol));
    // Right camera looking north: the vehicle heads west.
    CHECK(vp.heading_rad == Approx(-0.5f * kPi).margin(kTol));
    CHECK(vp.normal_ne.x() == Approx(-1.0f).margin(kTol));
    // Merged greedily in scan order: one kept viewpoint per 2 m of wall (4 cells within 1.5 m).
    if (last_east >= 0.0f) CHECK(vp.position_ne.y() - last_east == Approx(2.0f).margin(kTol));
    last_east = vp.position_ne.y();
  }
  CHECK(camera == 15);
  CHECK(camera_members == 60);  // every valid candidate is represented exactly once
  CHECK(st.merged == 60 - 15);
  // Range viewpoints: 3 m out in front of the occplane cells beside each end of the wall.
  int range = 0;
  for (const Viewpoint& vp : g_set) {
    if (vp.kind != ViewpointKind::range) continue;
    ++range;
    CHECK(vp.target.north == 50);
    CHECK((vp.target.east == 9 || vp.target.east == 70));
    CHECK(vp.position_ne.x() == Approx(25.25f - 3.0f).margin(kTol));
    CHECK(vp.heading_rad == Approx(-0.5f * kPi).margin(kTol));
    CHECK(vp.anchor.north == 50);
  }
  CHECK(range == 2);
  CHECK(g_gen.discarded().empty());

  SECTION("with the camera on the left the vehicle heads east") {
    ViewParams left;
    left.camera_side = CameraSide::left;
    REQUIRE(run(left) == GenerateStatus::ok);
    REQUIRE(g_set.size() == 17);
    for (const Viewpoint& vp : g_set) CHECK(vp.heading_rad == Approx(0.5f * kPi).margin(kTol));
  }
  SECTION("the next best view from the south is the camera viewpoint straight ahead") {
    NextBestView nbv;
    REQUIRE(nbv.configure(NbvParams{}) == NbvParamsError::ok);
    const Pose2 pose{Vec2f(10.0f, 20.0f), 0.0f};  // 12.75 m south of the row of viewpoints
    const NbvResult r = nbv.select(pose, g_set, g_objects);
    REQUIRE(r.status == NbvStatus::chosen);
    // Kept camera viewpoints stand at east 5.25 + 2k; the nearest to east 20 is 19.25 (k = 7).
    CHECK(r.viewpoint.kind == ViewpointKind::camera);
    CHECK(r.viewpoint.position_ne.y() == Approx(19.25f).margin(kTol));
    CHECK(r.viewpoint.target == CellCoord{50, 38});
  }
}

TEST_CASE("VIEW-V02 partly viewed wall: camera viewpoints only beside the viewed cells",
          "[view][viewpoints][VIEW-V02][VIEW-09]") {
  paintStraightWall();
  paintRect(g_grid, 50, 30, 51, 39, CellLabel::viewed);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  CHECK(g_gen.stats().camera_candidates == 2);
  int camera = 0;
  for (const Viewpoint& vp : g_set) {
    checkViewpointIndependently(vp, p);
    if (vp.kind != ViewpointKind::camera) continue;
    ++camera;
    CHECK((vp.target == CellCoord{50, 29} || vp.target == CellCoord{50, 40}));
  }
  CHECK(camera == 2);
  CHECK(g_gen.stats().range_candidates == 2);
}

TEST_CASE("VIEW-V11 stuck camera frontier: every unviewed surface cell becomes a candidate",
          "[view][viewpoints][VIEW-V11][VIEW-22]") {
  paintStraightWall();
  paintRect(g_grid, 50, 30, 51, 39, CellLabel::viewed);
  // Posts in front of both frontier cells hide them from any viewpoint along their normal.
  paintRect(g_grid, 48, 29, 48, 29, CellLabel::occupied);
  paintRect(g_grid, 48, 40, 48, 40, CellLabel::occupied);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  // The frontier cells gave no valid camera viewpoint, so the rest of the wall did.
  CHECK(g_gen.stats().camera_fallback_candidates > 10);
  CHECK(g_gen.stats().camera_fallback_kept > 0);
  int camera = 0;
  for (const Viewpoint& vp : g_set) {
    checkViewpointIndependently(vp, p);
    if (vp.kind != ViewpointKind::camera) continue;
    ++camera;
    CHECK(g_grid.label(vp.target) == CellLabel::occupied);
    // Never the hidden frontier cells of the wall (the posts may be targets themselves).
    CHECK_FALSE((vp.target.north >= 50 && vp.target.east >= 29 && vp.target.east <= 40));
  }
  CHECK(camera > 0);
}

TEST_CASE("VIEW-V18 a layer of unviewed cells beside a viewed face gets no camera viewpoint; the face's continuation does",
          "[view][viewpoints][VIEW-V18][VIEW-26]") {
  // The straight wall's south face viewed over cols 10-40 (row 50); cols 41-69 not yet. In front
  // of the viewed part, one cell out (row 49, cols 15-35), a copy of the face the navigation's
  // drift painted: occupied cells next to viewed ones, so camera frontier cells by the paper's
  // rule, with a clear line of sight from the water.
  paintStraightWall();
  paintRect(g_grid, 50, 10, 50, 40, CellLabel::viewed);
  paintRect(g_grid, 49, 15, 49, 35, CellLabel::occupied);
  auto targets = [](bool& layer, bool& continuation) {
    layer = continuation = false;
    for (const Viewpoint& v : g_set) {
      if (v.kind != ViewpointKind::camera) continue;
      if (v.target.north == 49) layer = true;
      if (v.target.north == 50 && v.target.east >= 41) continuation = true;
    }
  };
  bool layer = false, continuation = false;
  ViewParams p;
  REQUIRE(p.viewed_layer_m == 0.0f);  // the paper's rule unless asked for
  REQUIRE(run(p) == GenerateStatus::ok);
  targets(layer, continuation);
  CHECK(layer);  // without the rule the copy is inspected
  CHECK(continuation);
  CHECK(g_gen.stats().camera_viewed_layer_skipped == 0);

  p.viewed_layer_m = 1.0f;
  REQUIRE(run(p) == GenerateStatus::ok);
  targets(layer, continuation);
  CHECK_FALSE(layer);  // a viewed cell lies 0.5 m behind each along its normal
  CHECK(continuation);  // along the face, not across it: still a target
  CHECK(g_gen.stats().camera_viewed_layer_skipped > 0);
  for (const Viewpoint& v : g_set) checkViewpointIndependently(v, p);

  // Refused: negative, non-finite, beyond the camera's range.
  for (const float bad : {-0.5f, std::nanf(""), 6.0f}) {
    p.viewed_layer_m = bad;
    CHECK(validate(p) == ViewParamsError::viewed_layer_out_of_range);
  }
  CHECK(std::string(describe(ViewParamsError::viewed_layer_out_of_range)).find("layer") != std::string::npos);
}

TEST_CASE("VIEW-V03 convex corner: both faces and the corner get valid viewpoints",
          "[view][viewpoints][VIEW-V03][VIEW-06][VIEW-08][VIEW-10]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 40, 40, 79, 79, CellLabel::occluded);  // the north-east quadrant is unseen
  paintRect(g_grid, 40, 40, 59, 59, CellLabel::occupied);  // a block seen from south and west
  markOccplane(g_grid);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  int south = 0;
  int west = 0;
  int corner = 0;
  int range = 0;
  for (const Viewpoint& vp : g_set) {
    checkViewpointIndependently(vp, p);
    if (vp.kind == ViewpointKind::range) {
      ++range;
      // Beyond the far ends of the two seen faces: (60, 40) and (40, 60).
      CHECK((vp.target == CellCoord{60, 40} || vp.target == CellCoord{40, 60}));
      continue;
    }
    const float a = radToDeg(headingOf(vp.normal_ne));
    if (std::fabs(a - 180.0f) < 1.0f || std::fabs(a + 180.0f) < 1.0f) ++south;  // normal -north
    else if (std::fabs(a + 90.0f) < 1.0f) ++west;                               // normal -east
    else if (a < -90.0f && a > -180.0f) ++corner;  // between the two: the corner region
    else FAIL("normal off the faces: " << a);
  }
  CHECK(south >= 4);
  CHECK(west >= 4);
  CHECK(corner >= 1);
  CHECK(range == 2);
  // The corner cell itself: its normal is the bisector.
  bool corner_cell_candidate_seen = false;
  for (const Viewpoint& vp : g_set) {
    if (vp.kind == ViewpointKind::camera && vp.target == CellCoord{40, 40}) {
      corner_cell_candidate_seen = true;
      CHECK(angleBetweenDeg(vp.normal_ne, Vec2f(-1.0f, -1.0f)) < 2.0f);
      // Right camera looking north-east (45 deg): heading -45 deg.
      CHECK(vp.heading_rad == Approx(degToRad(-45.0f)).margin(1e-2f));
    }
  }
  CHECK(corner_cell_candidate_seen);  // first in scan order of its group, so it is kept
}

// True when the point lies inside the camera footprint of the viewpoint (hfov, range, LOS).
bool cameraSees(const Viewpoint& vp, const Vec2f& p_ne, const ViewParams& p) {
  const Vec2f d = p_ne - vp.position_ne;
  const float axis = vp.heading_rad + cameraAxisBearingRad(p.camera_side);
  const float off = std::fabs(wrapPi(headingOf(d) - axis));
  return off <= degToRad(30.0f) && d.norm() >= p.camera_min_range_m && d.norm() <= p.camera_max_range_m;
}

TEST_CASE("VIEW-V04 concave corner (paper Fig. 3): valid viewpoints that look into the corner",
          "[view][viewpoints][VIEW-V04][VIEW-06][VIEW-09][VIEW-12]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::occluded);
  paintRect(g_grid, 0, 0, 59, 59, CellLabel::empty);        // water inside the L
  paintRect(g_grid, 60, 10, 61, 61, CellLabel::occupied);   // north wall, face at north 30 m
  paintRect(g_grid, 10, 60, 61, 61, CellLabel::occupied);   // east wall, face at east 30 m
  markOccplane(g_grid);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  int north_face = 0;
  int east_face = 0;
  for (const Viewpoint& vp : g_set) {
    checkViewpointIndependently(vp, p);
    if (vp.kind != ViewpointKind::camera) continue;
    if (vp.target.north == 60) ++north_face;
    if (vp.target.east == 60) ++east_face;
  }
  CHECK(north_face >= 10);
  CHECK(east_face >= 10);
  // The camera coverage then grows toward the corner: with both faces viewed up to one cell
  // from the inner corner, only the two corner cells are left as camera targets; their normals
  // lean into the open quadrant and their viewpoints see the corner itself (the vertex at
  // (30, 30) m), which a viewpoint with a face normal would leave outside its 60 deg footprint.
  paintRect(g_grid, 60, 10, 61, 58, CellLabel::viewed);
  paintRect(g_grid, 10, 60, 58, 61, CellLabel::viewed);
  REQUIRE(run(p) == GenerateStatus::ok);
  int camera = 0;
  for (const Viewpoint& vp : g_set) {
    checkViewpointIndependently(vp, p);
    if (vp.kind != ViewpointKind::camera) continue;
    ++camera;
    CHECK((vp.target == CellCoord{60, 59} || vp.target == CellCoord{59, 60}));
    const float lean = angleBetweenDeg(vp.normal_ne, Vec2f(-1.0f, -1.0f));
    CHECK(lean < 40.0f);  // leaning toward the bisector, not a face normal (45 deg off it)
    CHECK(cameraSees(vp, Vec2f(30.0f, 30.0f), p));
  }
  CHECK(camera >= 1);
}

TEST_CASE("VIEW-V05 a notch narrower than the standoff: candidates that would collide are discarded",
          "[view][viewpoints][VIEW-V05][VIEW-12][VIEW-13]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 50, 0, 79, 79, CellLabel::occluded);
  paintRect(g_grid, 50, 10, 51, 69, CellLabel::occupied);  // wall, face at north 25 m
  // A notch 2 m wide (east 19..21 m) and 4 m deep cut into the wall from the south: two side
  // walls 2 cells thick at cols 36..37 and 42..43, rows 42..49.
  paintRect(g_grid, 42, 36, 49, 37, CellLabel::occupied);
  paintRect(g_grid, 42, 42, 49, 43, CellLabel::occupied);
  markOccplane(g_grid);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  const GenerateStats& st = g_gen.stats();
  CHECK(st.discarded[static_cast<std::size_t>(DiscardReason::collision)] > 0);
  bool collision_group = false;
  for (const DiscardedViewpoint& d : g_gen.discarded()) {
    if (d.reason != DiscardReason::collision) continue;
    collision_group = true;
    DiscardReason why = DiscardReason::no_normal;
    CHECK_FALSE(g_gen.checkValidity(g_grid, d.viewpoint, why));
    CHECK(why == DiscardReason::collision);
  }
  CHECK(collision_group);
  for (const Viewpoint& vp : g_set) checkViewpointIndependently(vp, p);
  // Counted per reason, the discarded groups stand for every discarded candidate.
  std::uint32_t members = 0;
  for (const DiscardedViewpoint& d : g_gen.discarded()) members += d.viewpoint.merged_count;
  std::uint32_t counted = 0;
  for (const std::uint32_t c : st.discarded) counted += c;
  CHECK(members == counted);
}

TEST_CASE("VIEW-V06 fully viewed structure: no viewpoint left, the mission is complete",
          "[view][viewpoints][nbv][VIEW-V06][VIEW-17]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 30, 30, 45, 50, CellLabel::viewed);  // seen all round, camera saw it all
  REQUIRE(run() == GenerateStatus::ok);
  CHECK(g_set.empty());
  CHECK(g_gen.stats().camera_candidates == 0);
  CHECK(g_gen.stats().range_candidates == 0);
  NextBestView nbv;
  const NbvResult r = nbv.select(Pose2{Vec2f(5.0f, 5.0f), 0.0f}, g_set, g_objects);
  CHECK(r.status == NbvStatus::complete);
  // The same block with one occupied cell left on its face gets exactly that work.
  paint(g_grid, CellCoord{30, 40}, CellLabel::occupied);
  REQUIRE(run() == GenerateStatus::ok);
  REQUIRE(g_set.size() == 1);
  CHECK(g_set[0].target == CellCoord{30, 40});
  CHECK(nbv.select(Pose2{Vec2f(5.0f, 5.0f), 0.0f}, g_set, g_objects).status == NbvStatus::chosen);
}

TEST_CASE("VIEW-V07 a structure below the area threshold gets no viewpoint",
          "[view][viewpoints][VIEW-V07][VIEW-02]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 41, 36, 45, 46, CellLabel::occluded);  // unseen behind the bar
  paintRect(g_grid, 40, 40, 40, 42, CellLabel::occupied);  // 3 cells: 0.75 m^2 < 1 m^2
  paintRect(g_grid, 20, 10, 25, 15, CellLabel::occupied);  // 9 m^2: a real structure
  REQUIRE(run() == GenerateStatus::ok);
  CHECK(g_objects.find(g_objects.structureOf(CellCoord{40, 40}))->ignored);
  CHECK(g_gen.stats().skipped_no_structure == 3);  // each cell of the bar is a surface cell
  CHECK_FALSE(g_set.empty());
  for (const Viewpoint& vp : g_set) {
    CHECK(vp.structure == g_objects.structureOf(CellCoord{20, 10}));
    CHECK((vp.position_ne - Vec2f(20.25f, 20.75f)).norm() > 2.0f);  // none aimed at the bar
  }
  // With a lower threshold the bar becomes a structure with work.
  ViewParams low;
  low.min_structure_area_m2 = 0.5f;
  REQUIRE(run(low) == GenerateStatus::ok);
  bool bar = false;
  for (const Viewpoint& vp : g_set) bar = bar || vp.structure == g_objects.structureOf(CellCoord{40, 40});
  CHECK(bar);
}

TEST_CASE("VIEW-V19 a fragment within 1.5 m of a structure is a piece of its face; one farther off is not",
          "[view][viewpoints][VIEW-V19][VIEW-27]") {
  // A 4 m x 3 m block (rows 20..27, cols 10..15) as harsh noise maps it: grazing beams have
  // cleared its east face's middle and the inside behind it (rows 21..26, cols 13..15), all but
  // two cells of the face (rows 23..24, col 15), two empty cells from the rest: more than the
  // object map's one-cell gap, so apart from the block on the map (harsh single-block seed 166).
  // A second pair stands 7.5 m out in the water east of the block, no part of it.
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 20, 10, 27, 15, CellLabel::occupied);
  paintRect(g_grid, 21, 13, 26, 15, CellLabel::empty);
  paintRect(g_grid, 23, 15, 24, 15, CellLabel::occupied);
  paintRect(g_grid, 23, 30, 24, 30, CellLabel::occupied);
  ViewParams unmerged;  // every candidate kept, so that the fragment's own can be seen
  unmerged.merge_radius_m = 0.0f;
  // On by default (MIS-31); off, the fragment is skipped, as any untracked cell.
  REQUIRE(unmerged.fragment_reach_m == kFragmentReachM);
  unmerged.fragment_reach_m = 0.0f;
  REQUIRE(run(unmerged) == GenerateStatus::ok);
  for (const Viewpoint& vp : g_set) CHECK_FALSE((vp.target.east == 15 && vp.target.north >= 23 && vp.target.north <= 24));
  CHECK(g_gen.stats().camera_fragments == 0);
  unmerged.fragment_reach_m = kFragmentReachM;
  REQUIRE(run(unmerged) == GenerateStatus::ok);
  const std::uint16_t block = g_objects.structureOf(CellCoord{20, 10});
  REQUIRE(block != kNoStructure);
  CHECK(g_objects.structureOf(CellCoord{23, 15}) != block);  // apart on the map
  bool fragment_seen = false;
  for (const Viewpoint& vp : g_set) {
    CHECK(vp.structure == block);
    CHECK(vp.target.east != 30);  // none aimed at the pair in the water
    if (vp.kind == ViewpointKind::camera && vp.target.east == 15 && vp.target.north >= 23 &&
        vp.target.north <= 24) {
      fragment_seen = true;
      CHECK(vp.position_ne.y() > 8.0f);  // from outside the block (east of its face at 8 m)
    }
  }
  CHECK(fragment_seen);
  CHECK(g_gen.stats().camera_fragments >= 1);
  CHECK(g_gen.stats().skipped_no_structure >= 2);  // the pair in the water
  for (const Viewpoint& v : g_set) checkViewpointIndependently(v, unmerged);
  // Refused: negative, non-finite, beyond kMaxFragmentReachM.
  for (const float bad : {-0.5f, std::nanf(""), 6.0f}) {
    unmerged.fragment_reach_m = bad;
    CHECK(validate(unmerged) == ViewParamsError::fragment_reach_out_of_range);
  }
  CHECK(std::string(describe(ViewParamsError::fragment_reach_out_of_range)).find("fragment") != std::string::npos);
}

TEST_CASE("VIEW-V08 a target hidden behind an obstacle is discarded for line of sight",
          "[view][viewpoints][VIEW-V08][VIEW-12]") {
  paintStraightWall();
  // A one-cell post 1.25 m in front of the target (50, 40): outside the vehicle circle of the
  // viewpoint 2.5 m out, but on its line of sight.
  paint(g_grid, CellCoord{48, 40}, CellLabel::occupied);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  CHECK(g_gen.stats().discarded[static_cast<std::size_t>(DiscardReason::no_line_of_sight)] == 1);
  bool found = false;
  for (const DiscardedViewpoint& d : g_gen.discarded()) {
    if (d.reason != DiscardReason::no_line_of_sight) continue;
    found = true;
    CHECK(d.viewpoint.target == CellCoord{50, 40});
    CHECK_FALSE(lineOfSightClear(g_grid, d.viewpoint.position_ne, d.viewpoint.target));
  }
  CHECK(found);
  for (const Viewpoint& vp : g_set) checkViewpointIndependently(vp, p);
}

TEST_CASE("VIEW-V09 viewpoints whose vehicle circle leaves the box are discarded",
          "[view][viewpoints][VIEW-V09][VIEW-12]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 4, 20, 79, 21, CellLabel::occupied);  // a wall 2 m from the south edge...
  paintRect(g_grid, 0, 0, 3, 79, CellLabel::empty);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  // ...whose south end face (row 4) is 2 m from the edge: 2.5 m out is outside the box.
  CHECK(g_gen.stats().discarded[static_cast<std::size_t>(DiscardReason::outside_box)] > 0);
  for (const Viewpoint& vp : g_set) {
    checkViewpointIndependently(vp, p);
    CHECK(vp.target.north != 4);
  }
  for (const DiscardedViewpoint& d : g_gen.discarded()) {
    if (d.reason == DiscardReason::outside_box) CHECK(d.viewpoint.position_ne.x() < 0.8f);
  }
}

TEST_CASE("VIEW-V10 line of sight and vehicle circle helpers", "[view][viewpoints][VIEW-V10][VIEW-12]") {
  REQUIRE(makeBox(g_grid, 10.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paint(g_grid, CellCoord{10, 10}, CellLabel::occupied);  // spans [5, 5.5] x [5, 5.5] m
  // Axis-aligned, diagonal and exact-corner rays.
  CHECK(lineOfSightClear(g_grid, Vec2f(5.25f, 1.0f), CellCoord{10, 10}));   // target itself
  CHECK_FALSE(lineOfSightClear(g_grid, Vec2f(5.25f, 1.0f), CellCoord{10, 15}));  // behind it
  CHECK(lineOfSightClear(g_grid, Vec2f(4.25f, 1.0f), CellCoord{8, 15}));
  CHECK_FALSE(lineOfSightClear(g_grid, Vec2f(4.0f, 4.0f), CellCoord{12, 12}));  // through it
  CHECK(lineOfSightClear(g_grid, Vec2f(1.0f, 9.0f), CellCoord{18, 12}));  // passes it at east 7.7
  CHECK_FALSE(lineOfSightClear(g_grid, Vec2f(-1.0f, 5.0f), CellCoord{5, 5}));  // outside the box
  CHECK_FALSE(lineOfSightClear(g_grid, Vec2f(std::nanf(""), 5.0f), CellCoord{5, 5}));
  CHECK_FALSE(lineOfSightClear(g_grid, Vec2f(5.0f, 5.0f), CellCoord{25, 5}));  // target outside
  // Circle: the cell's nearest point is 0.75 m from (5.25, 4.25).
  CHECK(circleClearOfObstacles(g_grid, Vec2f(5.25f, 4.25f), 0.74f));
  CHECK_FALSE(circleClearOfObstacles(g_grid, Vec2f(5.25f, 4.25f), 0.76f));
  // Diagonal: nearest corner (5, 5) at distance sqrt(0.5) = 0.707 from (4.5, 4.5).
  CHECK(circleClearOfObstacles(g_grid, Vec2f(4.5f, 4.5f), 0.70f));
  CHECK_FALSE(circleClearOfObstacles(g_grid, Vec2f(4.5f, 4.5f), 0.72f));
  CHECK(circleClearOfObstacles(g_grid, Vec2f(-3.0f, -3.0f), 0.8f));  // off the box: nothing
  CHECK(cameraHeadingToward(Vec2f(0, 0), Vec2f(1, 0), CameraSide::right) == Approx(-0.5f * kPi));
  CHECK(cameraHeadingToward(Vec2f(0, 0), Vec2f(1, 0), CameraSide::left) == Approx(0.5f * kPi));
  CHECK(cameraHeadingToward(Vec2f(0, 0), Vec2f(0, 1), CameraSide::right) == Approx(0.0f).margin(1e-6));
}

TEST_CASE("VIEW-V11 beyond kMaxViewpoints later candidates are dropped and counted",
          "[view][viewpoints][capacity][VIEW-V11][VIEW-03]") {
  REQUIRE(makeBox(g_grid, 200.0f, 0.5f));  // 400 x 400 cells
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 100, 10, 101, 389, CellLabel::occupied);  // two walls, 380 face cells each
  paintRect(g_grid, 300, 10, 301, 389, CellLabel::occupied);
  ViewParams p;
  p.merge_radius_m = 0.0f;  // no merging: one viewpoint per valid candidate
  REQUIRE(run(p) == GenerateStatus::capacity_reached);
  CHECK(g_set.size() == config::kMaxViewpoints);
  const GenerateStats& st = g_gen.stats();
  // Both faces (south and north) of both walls plus the end faces are candidates.
  std::uint32_t discarded = 0;
  for (const std::uint32_t c : st.discarded) discarded += c;
  CHECK(st.camera_candidates - discarded - st.merged == config::kMaxViewpoints + st.dropped_capacity);
  CHECK(st.dropped_capacity > 0);
  CHECK(std::string(describe(GenerateStatus::capacity_reached)).find("kMaxViewpoints") != std::string::npos);
}

TEST_CASE("VIEW-V12 refused inputs: parameters, unconfigured generator, stale or foreign map",
          "[view][viewpoints][VIEW-V12][VIEW-20]") {
  ViewParams bad;
  bad.camera_standoff_m = 6.0f;
  CHECK(validate(bad) == ViewParamsError::camera_standoff_out_of_range);
  bad = ViewParams{};
  bad.range_standoff_m = 0.0f;
  CHECK(validate(bad) == ViewParamsError::standoff_not_positive);
  bad = ViewParams{};
  bad.normal_depth_cells = config::kMaxNormalDepthCells + 1;
  CHECK(validate(bad) == ViewParamsError::normal_depth_out_of_range);
  bad = ViewParams{};
  bad.vehicle_radius_m = std::nanf("");
  CHECK(validate(bad) == ViewParamsError::vehicle_radius_not_positive);
  bad = ViewParams{};
  bad.merge_radius_m = -1.0f;
  CHECK(validate(bad) == ViewParamsError::merge_radius_negative);
  bad = ViewParams{};
  bad.merge_max_heading_rad = 4.0f;
  CHECK(validate(bad) == ViewParamsError::merge_heading_out_of_range);
  bad = ViewParams{};
  bad.min_structure_area_m2 = -0.1f;
  CHECK(validate(bad) == ViewParamsError::min_area_negative);
  CHECK(validate(ViewParams{}) == ViewParamsError::ok);

  static ViewpointGenerator fresh;
  paintStraightWall();
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  g_set.push_back(Viewpoint{});
  CHECK(fresh.generate(g_grid, g_objects, g_set) == GenerateStatus::not_configured);
  CHECK(g_set.empty());
  CHECK(fresh.configure(bad) == ViewParamsError::min_area_negative);
  CHECK(fresh.generate(g_grid, g_objects, g_set) == GenerateStatus::not_configured);
  REQUIRE(fresh.configure(ViewParams{}) == ViewParamsError::ok);
  CHECK(fresh.generate(g_grid, g_objects, g_set) == GenerateStatus::ok);
  // The map changed after the object refresh: the ids may be wrong, so nothing is generated.
  paint(g_grid, CellCoord{10, 10}, CellLabel::occupied);
  CHECK(fresh.generate(g_grid, g_objects, g_set) == GenerateStatus::map_stale);
  CHECK(g_set.empty());
  REQUIRE(makeBox(g_other, 30.0f, 0.5f));
  REQUIRE(g_objects.refresh(g_other) == ObjectMapStatus::ok);
  CHECK(fresh.generate(g_grid, g_objects, g_set) == GenerateStatus::map_mismatch);
  static Grid unconfigured;
  CHECK(fresh.generate(unconfigured, g_objects, g_set) == GenerateStatus::grid_not_configured);
}

TEST_CASE("VIEW-V13 steady-state refresh, generate, end-game frontier and select do not allocate",
          "[view][viewpoints][alloc][VIEW-V13][VIEW-19]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 40, 40, 79, 79, CellLabel::occluded);
  paintRect(g_grid, 40, 40, 59, 59, CellLabel::occupied);
  paintRect(g_grid, 40, 50, 41, 59, CellLabel::viewed);
  markOccplane(g_grid);
  REQUIRE(g_gen.configure(ViewParams{}) == ViewParamsError::ok);
  static NextBestView nbv;
  REQUIRE(nbv.configure(NbvParams{}) == NbvParamsError::ok);
  ObjectMapStatus os = ObjectMapStatus::grid_not_configured;
  GenerateStatus gs = GenerateStatus::not_configured;
  NbvResult r;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int cycle = 0; cycle < 3; ++cycle) {
      os = g_objects.refresh(g_grid);
      gs = g_gen.generate(g_grid, g_objects, g_set);
      (void)g_gen.appendWideRangeFrontier(g_grid, g_objects, g_set);
      r = nbv.select(Pose2{Vec2f(10.0f, 10.0f), 0.3f}, g_set, g_objects);
      if (cycle == 1) nbv.markReached(nbv.current());
    }
  });
  CHECK(os == ObjectMapStatus::ok);
  CHECK(gs == GenerateStatus::ok);
  CHECK(r.status == NbvStatus::chosen);
}

TEST_CASE("VIEW-V14 a range viewpoint whose normal position is invalid is placed off the normal",
          "[view][viewpoints][VIEW-V14][VIEW-23]") {
  paintStraightWall();
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  REQUIRE(g_gen.stats().range_turned == 0);  // every range viewpoint stands on its normal
  Viewpoint first{};
  bool have = false;
  for (const Viewpoint& v : g_set) {
    if (v.kind == ViewpointKind::range && !have) {
      first = v;
      have = true;
    }
  }
  REQUIRE(have);
  // Unknown water where that viewpoint stood (and around it): its normal position is invalid.
  const CellCoord c = g_grid.geometry().cellOf(first.position_ne);
  paintRect(g_grid, c.north - 2, c.east - 2, c.north + 2, c.east + 2, CellLabel::unseen);
  REQUIRE(run(p) == GenerateStatus::ok);
  CHECK(g_gen.stats().range_turned >= 1);
  bool rescued = false;
  const Vec2f target_c = g_grid.geometry().centreOf(first.target);
  for (const Viewpoint& v : g_set) {
    if (v.kind != ViewpointKind::range || !(v.target == first.target)) continue;
    rescued = true;
    const Vec2f off = v.position_ne - target_c;
    INFO("rescued at " << v.position_ne.x() << "," << v.position_ne.y());
    CHECK(off.norm() == Approx(p.range_standoff_m).margin(kTol));
    // Turned by 30, 60 or 90 degrees from the normal, on known water, clear, in sight.
    const float turn_deg = radToDeg(std::acos(std::max(-1.0f, std::min(1.0f, off.normalized().dot(v.normal_ne)))));
    CHECK((std::fabs(turn_deg - 30.0f) < 0.1f || std::fabs(turn_deg - 60.0f) < 0.1f ||
           std::fabs(turn_deg - 90.0f) < 0.1f));
    checkStandsClearInSight(v, p);
  }
  CHECK(rescued);
}

TEST_CASE("VIEW-V15 a normal that points into the structure is flipped to the open side",
          "[view][viewpoints][VIEW-V15][VIEW-24]") {
  // A wall (rows 50-51) with a thin band of water behind it (rows 52-54, what missed echoes
  // leave inside a structure) and then the occluded inside; in front of it two rows never
  // observed (47-49: the vehicle has not been there), then open water. The region growth from
  // a wall cell finds water only behind it, so the normal points inwards, where a viewpoint
  // 2.5 m out lands in the occluded inside.
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 55, 0, 79, 79, CellLabel::occluded);
  paintRect(g_grid, 47, 0, 49, 79, CellLabel::unseen);
  paintRect(g_grid, 50, 10, 51, 69, CellLabel::occupied);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  CHECK(g_gen.stats().flipped > 0);
  int in_front = 0, behind = 0;
  for (const Viewpoint& v : g_set) {
    if (v.kind != ViewpointKind::camera) continue;
    const Vec2f target_c = g_grid.geometry().centreOf(v.target);
    INFO("camera viewpoint at " << v.position_ne.x() << "," << v.position_ne.y());
    if (v.position_ne.x() < 25.0f) {
      ++in_front;
      CHECK((v.position_ne - target_c).norm() == Approx(p.camera_standoff_m).margin(kTol));
      // Away from the wall's ends (east 5..35 m): square to it, straight south of the target.
      if (target_c.y() > 8.0f && target_c.y() < 32.0f) {
        CHECK(std::fabs(v.position_ne.y() - target_c.y()) < 0.3f);
        CHECK(v.normal_ne.x() < -0.9f);
      }
    } else {
      ++behind;
    }
  }
  CHECK(in_front > 0);
  CHECK(behind == 0);
}

namespace {
std::int32_t chebyshev(const CellCoord& a, const CellCoord& b) {
  return std::max(std::abs(a.north - b.north), std::abs(a.east - b.east));
}
bool obstacleWithin(const CellCoord& c, std::int32_t ring) {
  for (std::int32_t dn = -ring; dn <= ring; ++dn) {
    for (std::int32_t de = -ring; de <= ring; ++de) {
      if (isObstacle(g_grid.label(CellCoord{c.north + dn, c.east + de}))) return true;
    }
  }
  return false;
}
}  // namespace

TEST_CASE("VIEW-V16 the end-game frontier takes occplane cells one empty cell away from a structure",
          "[view][viewpoints][VIEW-V16][VIEW-25]") {
  // The straight wall, with one column of water mapped past its east end (col 70: beams that
  // grazed the end face) and the occluded region beyond: the occplane cells at col 71 touch that
  // water but no obstacle, so generate() offers no range viewpoint next to the end face.
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 50, 0, 79, 79, CellLabel::occluded);
  paintRect(g_grid, 50, 10, 51, 69, CellLabel::occupied);
  paintRect(g_grid, 50, 70, 79, 70, CellLabel::empty);
  markOccplane(g_grid);
  REQUIRE(g_grid.label(CellCoord{50, 71}) == CellLabel::occplane);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  for (const Viewpoint& v : g_set) {
    if (v.kind == ViewpointKind::range) CHECK(obstacleWithin(v.target, 1));
    CHECK(v.target.east != 71);
  }
  CHECK(g_gen.stats().range_wide_candidates == 0);  // generate() alone never looks two cells out

  const std::size_t before = g_set.size();
  const std::uint32_t added = g_gen.appendWideRangeFrontier(g_grid, g_objects, g_set);
  CHECK(added == g_set.size() - before);
  CHECK(added > 0);
  CHECK(g_gen.stats().range_wide_kept == added);
  CHECK(g_gen.stats().range_wide_candidates >= added);
  bool end_face = false;
  for (std::size_t i = before; i < g_set.size(); ++i) {
    const Viewpoint& v = g_set[i];
    INFO("added " << v.target.north << "," << v.target.east);
    CHECK(v.kind == ViewpointKind::range);
    CHECK(g_grid.label(v.target) == CellLabel::occplane);
    CHECK(!obstacleWithin(v.target, 1));
    CHECK(isObstacle(g_grid.label(v.anchor)));
    CHECK(chebyshev(v.anchor, v.target) == 2);
    CHECK(v.structure == g_objects.structureOf(v.anchor));
    // Valid as every viewpoint (on its normal or turned, VIEW-23): checked here directly.
    const Vec2f target_c = g_grid.geometry().centreOf(v.target);
    CHECK((v.position_ne - target_c).norm() == Approx(p.range_standoff_m).margin(kTol));
    checkStandsClearInSight(v, p);
    if (v.target.east == 71 && v.target.north >= 50 && v.target.north <= 51) end_face = true;
  }
  CHECK(end_face);

  // Called again on the same map, its candidates merge into the viewpoints it added.
  const std::size_t n = g_set.size();
  CHECK(g_gen.appendWideRangeFrontier(g_grid, g_objects, g_set) == 0);
  CHECK(g_set.size() == n);
}

TEST_CASE("VIEW-V17 the end-game frontier takes the unseen cells where a wall runs on past the mapped water",
          "[view][viewpoints][VIEW-V17][VIEW-25]") {
  // A wall (rows 50-51) from the box's west edge to col 40, mapped from the south; east of col
  // 40 no beam has reached (unseen, rows 45 and up), and north of the wall is unseen too (behind
  // it). The wall may run on east: the unseen cell at its end that touches the water is the
  // frontier.
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 45, 41, 79, 79, CellLabel::unseen);
  paintRect(g_grid, 52, 0, 79, 40, CellLabel::unseen);
  paintRect(g_grid, 50, 0, 51, 40, CellLabel::occupied);
  const ViewParams p;
  REQUIRE(run(p) == GenerateStatus::ok);
  for (const Viewpoint& v : g_set) CHECK(g_grid.label(v.target) != CellLabel::unseen);
  CHECK(g_gen.stats().range_unseen_candidates == 0);  // generate() alone never takes unseen cells

  const std::size_t before = g_set.size();
  const std::uint32_t added = g_gen.appendWideRangeFrontier(g_grid, g_objects, g_set);
  CHECK(added == g_set.size() - before);
  CHECK(added > 0);
  CHECK(g_gen.stats().range_unseen_candidates >= 1);
  CHECK(g_gen.stats().range_wide_kept == added);
  bool wall_end = false;
  for (std::size_t i = before; i < g_set.size(); ++i) {
    const Viewpoint& v = g_set[i];
    INFO("added " << v.target.north << "," << v.target.east);
    CHECK(v.kind == ViewpointKind::range);
    CHECK(g_grid.label(v.target) == CellLabel::unseen);
    CHECK(chebyshev(v.anchor, v.target) == 1);
    CHECK(isObstacle(g_grid.label(v.anchor)));
    CHECK(v.structure == g_objects.structureOf(v.anchor));
    // Only the water side: the unseen cells behind the wall touch no empty cell.
    CHECK(v.target.north < 50);
    const Vec2f target_c = g_grid.geometry().centreOf(v.target);
    CHECK((v.position_ne - target_c).norm() == Approx(p.range_standoff_m).margin(kTol));
    checkStandsClearInSight(v, p);
    if (v.target.north == 49 && v.target.east == 41) wall_end = true;
  }
  CHECK(wall_end);

  // Once beams have mapped past the end (more wall to col 50, water beyond it, the shadow east
  // of it occluded), the unseen cells left are behind the wall: no candidate among them.
  paintRect(g_grid, 45, 41, 49, 79, CellLabel::empty);
  paintRect(g_grid, 50, 41, 51, 50, CellLabel::occupied);
  paintRect(g_grid, 50, 51, 51, 79, CellLabel::empty);
  paintRect(g_grid, 52, 51, 79, 79, CellLabel::occluded);
  markOccplane(g_grid);
  REQUIRE(g_grid.label(CellCoord{52, 45}) == CellLabel::unseen);
  REQUIRE(run(p) == GenerateStatus::ok);
  const std::size_t mapped = g_set.size();
  (void)g_gen.appendWideRangeFrontier(g_grid, g_objects, g_set);
  for (std::size_t i = mapped; i < g_set.size(); ++i) CHECK(g_grid.label(g_set[i].target) != CellLabel::unseen);
}
