// Explorer (MIS-xx in firmware/core/mission/sdd.md): the method's loop on a synthetic scene, a
// straight wall seen by an ideal sonar, stepped open-loop with a kinematic vehicle.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "firmware/core/mission/explorer.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/mission/block.hpp"

using namespace uvp;
using uvp::test::Block;

namespace {

Explorer g_explorer;  // static storage, as on the vehicle

MissionSpec wallSpec() {
  MissionSpec spec;
  spec.box_origin_ne = Vec2f(-20.0f, -20.0f);
  spec.box_size_ne = Vec2f(40.0f, 40.0f);
  spec.resolution_m = 0.5f;
  spec.depth_m = 1.5f;
  spec.camera.side = CameraSide::right;
  spec.seed = 7;
  return spec;
}

Beam idealBeam(const NavState& nav, float head_bearing_rad, const Block& block, TimeUs t) {
  Beam b;
  b.ping_time_us = t;
  b.pose = nav;
  b.head_bearing_rad = head_bearing_rad;
  b.intensity = 200;
  const float r = block.raycast(Vec2f(nav.north_m, nav.east_m),
                                headingVector(nav.yaw_rad + head_bearing_rad));
  b.detected = r > 0.5f && r < 19.0f;
  b.range_m = b.detected ? r : 0.0f;
  return b;
}

struct Kinematic {
  NavState nav;
  void apply(const ExplorerOutput& o, float dt) {
    const float max_turn = degToRad(20.0f) * dt;
    const float err = wrapPi(o.heading_rad - nav.yaw_rad);
    nav.yaw_rad = wrapPi(nav.yaw_rad + std::max(-max_turn, std::min(max_turn, err)));
    nav.north_m += o.surge_mps * std::cos(nav.yaw_rad) * dt;
    nav.east_m += o.surge_mps * std::sin(nav.yaw_rad) * dt;
  }
};

// The block scene's sonar: three beams per 100 ms tick, the head sweeping +-60 degrees in 1.8
// degree steps. `miss_every` > 0: every miss_every-th beam is a missed detection.
struct SweepingSonar {
  float head = -degToRad(60.0f);
  float head_dir = 1.0f;
  int count = 0;
  void feed(Explorer& explorer, const NavState& nav, const Block& block, TimeUs now, int miss_every = 0) {
    for (int b = 0; b < 3; ++b) {
      Beam beam = idealBeam(nav, head, block, now);
      if (miss_every > 0 && count % miss_every == 0) {
        beam.detected = false;
        beam.range_m = 0.0f;
      }
      ++count;
      explorer.addBeam(beam);
      head += head_dir * degToRad(1.8f);
      if (std::fabs(head) > degToRad(60.0f)) head_dir = -head_dir;
    }
  }
};

// The block scene every closed-loop test here uses: the explorer configured on wallSpec(), the
// vehicle 5 m south of a 2 m x 16 m block, the sweeping sonar. tick(k) runs one 100 ms step:
// sonar beams (one in `miss_every` missed, 0: none), the explorer with `iterations` planner
// iterations, then the vehicle follows the output.
struct BlockScene {
  Kinematic v;
  Block block{6.0f, 8.0f, -8.0f, 8.0f};
  SweepingSonar sonar;
  ExplorerOutput out;
  explicit BlockScene(const ExplorerTuning& tuning = ExplorerTuning{}) {
    g_explorer.setTuning(tuning);
    GridConfigError ge;
    REQUIRE(g_explorer.configure(wallSpec(), ge) == ExplorerError::ok);
    v.nav.north_m = -5.0f;
    v.nav.east_m = 0.0f;
    v.nav.depth_m = 1.5f;
  }
  static TimeUs timeOf(int k) { return static_cast<TimeUs>(k) * 100000; }
  void sense(int k, int miss_every = 0) {
    v.nav.time_us = timeOf(k);
    sonar.feed(g_explorer, v.nav, block, timeOf(k), miss_every);
  }
  void decide(int k, std::uint32_t iterations) { g_explorer.step(timeOf(k), v.nav, iterations, out); }
  void move() { v.apply(out, 0.1f); }
  void tick(int k, std::uint32_t iterations, int miss_every = 0) {
    sense(k, miss_every);
    decide(k, iterations);
    move();
  }
  Vec2f position() const { return Vec2f(v.nav.north_m, v.nav.east_m); }
};

}  // namespace

TEST_CASE("MIS-21 a range viewpoint is arrived at turning only until its target is within reach of the bow",
          "[mission]") {
  const float reach = degToRad(90.0f);
  auto deg = [](float rad) { return radToDeg(rad); };
  // Within reach: the arrival heading is kept, whichever side.
  CHECK(deg(headingWithinReach(0.0f, degToRad(80.0f), reach)) == Approx(0.0f).margin(1e-4));
  CHECK(deg(headingWithinReach(0.0f, degToRad(-90.0f), reach)) == Approx(0.0f).margin(1e-4));
  // Beyond it: turned by the excess only, toward the target.
  CHECK(deg(headingWithinReach(0.0f, degToRad(120.0f), reach)) == Approx(30.0f).margin(1e-3));
  CHECK(deg(headingWithinReach(0.0f, degToRad(-150.0f), reach)) == Approx(-60.0f).margin(1e-3));
  // Across the +-180 deg seam.
  CHECK(deg(headingWithinReach(degToRad(170.0f), degToRad(-100.0f), reach)) == Approx(170.0f).margin(1e-3));
  CHECK(deg(headingWithinReach(degToRad(170.0f), degToRad(-60.0f), reach)) == Approx(-150.0f).margin(1e-3));
  // Reach 0: face the target; reach pi (or more): never turn.
  CHECK(deg(headingWithinReach(0.0f, degToRad(120.0f), 0.0f)) == Approx(120.0f).margin(1e-3));
  CHECK(deg(headingWithinReach(0.0f, degToRad(-170.0f), kPi)) == Approx(0.0f).margin(1e-4));
  CHECK(deg(headingWithinReach(0.0f, degToRad(-170.0f), 10.0f)) == Approx(0.0f).margin(1e-4));
  // Non-finite input: the arrival heading, unchanged.
  CHECK(headingWithinReach(0.5f, NAN, reach) == 0.5f);
  CHECK(headingWithinReach(0.5f, 1.0f, NAN) == 0.5f);
  CHECK(std::isnan(headingWithinReach(NAN, 1.0f, reach)));
}

TEST_CASE("MIS-01 a bad mission spec is refused with a reason", "[mission]") {
  GridConfigError ge;
  MissionSpec spec = wallSpec();
  spec.depth_m = -1.0f;
  REQUIRE(g_explorer.configure(spec, ge) == ExplorerError::bad_depth);
  spec = wallSpec();
  spec.resolution_m = 0.0f;
  REQUIRE(g_explorer.configure(spec, ge) == ExplorerError::bad_box);
  REQUIRE(ge == GridConfigError::resolution_not_positive);
  spec = wallSpec();
  spec.box_size_ne = Vec2f(600.0f, 600.0f);
  REQUIRE(g_explorer.configure(spec, ge) == ExplorerError::bad_box);
  REQUIRE(ge == GridConfigError::exceeds_side_capacity);
  spec = wallSpec();
  spec.sonar.min_range_m = 30.0f;
  REQUIRE(g_explorer.configure(spec, ge) == ExplorerError::bad_sonar);
  spec = wallSpec();
  spec.vehicle.max_speed_mps = std::nanf("");
  REQUIRE(g_explorer.configure(spec, ge) == ExplorerError::bad_vehicle);
  REQUIRE(std::string(describe(ExplorerError::bad_sonar)).find("sonar") != std::string::npos);
  // The fresh-return guard's tuning (MIS-20), the run pivot turn (MIS-19), the range arrival's
  // reach (MIS-21), the risk map's (MIS-24), the viewed layer (VIEW-26) and the inspection pass
  // (MIS-25), the turns in place (MIS-28), the square corners (MIS-29), the fragment reach
  // (VIEW-27) and the face direction's error (MIS-30): each bad field is refused, by name.
  for (int bad = 0; bad < 28; ++bad) {
    ExplorerTuning t;
    CAPTURE(bad);
    if (bad == 0) t.fresh_return_range_m = std::nanf("");
    if (bad == 1) t.fresh_return_clearance_m = -0.1f;
    if (bad == 2) t.fresh_return_lookahead_m = INFINITY;
    if (bad == 3) t.fresh_return_age_us = 0;
    if (bad == 4) t.fresh_return_hold_limit_us = -1;
    if (bad == 5) t.fresh_return_unmapped_m = std::nanf("");
    if (bad == 6) t.run_pivot_turn_rad = std::nanf("");
    if (bad == 7) t.run_pivot_turn_rad = -0.1f;
    if (bad == 8) t.range_target_off_bow_rad = std::nanf("");
    if (bad == 9) t.range_target_off_bow_rad = -0.1f;
    if (bad == 10) t.risk.camera_weight = -1.0f;  // PLAN-24, MIS-24
    if (bad == 11) t.risk.camera_weight = std::nanf("");
    if (bad == 12) t.risk.influence_m = 0.0f;
    if (bad == 13) t.view.viewed_layer_m = -1.0f;  // VIEW-26
    if (bad == 14) t.view.viewed_layer_m = 50.0f;  // beyond the camera's range
    if (bad == 15) t.inspection_speed_mps = -0.1f;  // MIS-25
    if (bad == 16) t.inspection_speed_mps = std::nanf("");
    if (bad == 17) t.inspection_heading_rad = -0.1f;
    if (bad == 18) t.inspection_heading_rad = 4.0f;
    if (bad == 19) t.long_turn_max_rad = -0.1f;  // MIS-28
    if (bad == 20) t.long_turn_max_rad = 7.0f;   // more than a full turn
    if (bad == 21) t.long_turn_time_weight = -1.0f;
    if (bad == 22) t.long_turn_time_weight = INFINITY;
    if (bad == 23) t.face_run.square_corner_max_rad = 1.0f;  // MIS-29: beyond pi/4
    if (bad == 24) t.face_run.min_face_m = -1.0f;            // a face-run field of the tuning's
    if (bad == 25) t.view.fragment_reach_m = -1.0f;          // VIEW-27
    if (bad == 26) t.face_run.max_direction_sd_rad = -0.1f;  // MIS-30
    if (bad == 27) t.face_run.max_direction_sd_rad = std::nanf("");
    g_explorer.setTuning(t);
    CHECK(g_explorer.configure(wallSpec(), ge) == ExplorerError::bad_tuning);
  }
  g_explorer.setTuning(ExplorerTuning{});
  CHECK(std::string(describe(ExplorerError::bad_tuning)).find("fresh-return") != std::string::npos);
  CHECK(std::string(describe(ExplorerError::bad_tuning)).find("run pivot turn") != std::string::npos);
  CHECK(std::string(describe(ExplorerError::bad_tuning)).find("range arrival reach") != std::string::npos);
  CHECK(std::string(describe(ExplorerError::bad_tuning)).find("camera weight") != std::string::npos);
  CHECK(std::string(describe(ExplorerError::bad_tuning)).find("viewed layer") != std::string::npos);
  CHECK(std::string(describe(ExplorerError::bad_tuning)).find("inspection speed") != std::string::npos);
  CHECK(std::string(describe(ExplorerError::bad_tuning)).find("long-way turn") != std::string::npos);
  CHECK(g_explorer.configure(wallSpec(), ge) == ExplorerError::ok);
}

TEST_CASE("MIS-24 the planner's camera term looks where the mission's camera looks", "[mission][MIS-24]") {
  GridConfigError ge;
  MissionSpec spec = wallSpec();
  g_explorer.setTuning(ExplorerTuning{});
  REQUIRE(ExplorerTuning{}.risk.camera_weight == 1.0f);  // on by default
  for (const CameraSide side : {CameraSide::right, CameraSide::left}) {
    spec.camera.side = side;
    spec.camera.max_range_m = side == CameraSide::right ? 5.0f : 4.0f;
    REQUIRE(g_explorer.configure(spec, ge) == ExplorerError::ok);
    const RiskParams& p = g_explorer.riskMap().params();
    CHECK(p.camera_weight == 1.0f);
    CHECK(p.camera_axis_rad == cameraAxisBearingRad(side));
    CHECK(p.camera_range_m == spec.camera.max_range_m);
  }
  // Weight 0 is the paper's path cost.
  ExplorerTuning t;
  t.risk.camera_weight = 0.0f;
  g_explorer.setTuning(t);
  REQUIRE(g_explorer.configure(wallSpec(), ge) == ExplorerError::ok);
  CHECK_FALSE(g_explorer.riskMap().cameraAware());
  g_explorer.setTuning(ExplorerTuning{});
  REQUIRE(g_explorer.configure(wallSpec(), ge) == ExplorerError::ok);
}

TEST_CASE("MIS-02 MIS-03 block scene: scan, choose a viewpoint, fly to it, bounded outputs, no heap",
          "[mission]") {
  BlockScene scene;
  const ExplorerOutput& out = scene.out;
  bool saw_target = false;
  bool moved = false;
  std::uint64_t allocations = 0;
  float min_wall_gap = 1e9f;
  for (int k = 0; k < 3000; ++k) {
    const test::AllocationGuard guard;
    scene.sense(k);  // ~30 beams/s
    scene.decide(k, 100);
    if (k > 50) allocations += guard.allocations();  // steady state
    REQUIRE(out.surge_mps >= 0.0f);
    REQUIRE(out.surge_mps <= 0.4f + 1e-6f);
    REQUIRE(std::fabs(out.sonar_sector_centre_rad) <= degToRad(60.0f) + 1e-4f);
    REQUIRE(out.depth_m == Approx(1.5f));
    if (out.has_target && out.phase == ExplorerPhase::inspecting) saw_target = true;
    if (out.surge_mps > 0.05f) moved = true;
    min_wall_gap = std::min(min_wall_gap, scene.block.distance(scene.position()));
    scene.move();
  }
  const ExplorerCounters& c = g_explorer.counters();
  INFO("chosen " << c.targets_chosen << " reached " << c.targets_reached << " unreachable "
                 << c.targets_unreachable << " flown " << c.paths_flown << " invalidated "
                 << c.paths_invalidated << " escapes " << c.start_escapes << " planner errors "
                 << c.planner_errors << " viewpoints " << g_explorer.viewpoints().size()
                 << " pos " << scene.v.nav.north_m << "," << scene.v.nav.east_m);
  REQUIRE(allocations == 0);
  REQUIRE(saw_target);
  REQUIRE(moved);
  REQUIRE(c.targets_chosen >= 3);
  REQUIRE(g_explorer.counters().camera_frames > 100);
  // The vehicle circle (0.8 m) never touched the wall.
  REQUIRE(min_wall_gap > 0.8f);
  // The camera marked part of the wall as viewed.
  int viewed = 0;
  const Grid& g = g_explorer.grid();
  for (std::int32_t i = 0; i < g.geometry().cellCount(); ++i) {
    if (g.cell(i).label == CellLabel::viewed) ++viewed;
  }
  REQUIRE(viewed > 10);
}

TEST_CASE("MIS-04 nothing in the box: search it tile by tile until the sonar has seen it, then complete",
          "[mission]") {
  GridConfigError ge;
  REQUIRE(g_explorer.configure(wallSpec(), ge) == ExplorerError::ok);
  Kinematic v;
  v.nav.north_m = -10.0f;
  v.nav.depth_m = 1.5f;
  ExplorerOutput out;
  float head = 0.0f;
  bool complete = false;
  // A sonar that sees nothing within its 19 m: the box is [-20, 20]^2, so from the start (-10, 0)
  // the far side stays unseen until the vehicle goes there.
  const Block far_away{1000.0f, 1001.0f, 0.0f, 1.0f};
  float far_north = -1e9f;
  int k = 0;
  for (; k < 12000 && !complete; ++k) {
    const TimeUs now = k * 100000;
    v.nav.time_us = now;
    g_explorer.addBeam(idealBeam(v.nav, head, far_away, now));
    head = wrapPi(head + degToRad(1.8f));
    g_explorer.step(now, v.nav, 100, out);
    complete = out.phase == ExplorerPhase::complete;
    far_north = std::max(far_north, v.nav.north_m);
    v.apply(out, 0.1f);
  }
  INFO("steps " << k << ", northernmost " << far_north << " m");
  REQUIRE(complete);
  REQUIRE(out.structures_total == 0);
  // It went looking: north of where it started, far enough for the sonar to reach the far edge.
  CHECK(far_north > 0.0f);
  // And it ended only once the box was seen: at most 10 % of its cells still unseen.
  const Grid& g = g_explorer.grid();
  int unseen = 0;
  for (std::int32_t i = 0; i < g.geometry().cellCount(); ++i) {
    if (g.cell(i).label == CellLabel::unseen) ++unseen;
  }
  CHECK(static_cast<float>(unseen) < 0.1f * static_cast<float>(g.geometry().cellCount()));
}

TEST_CASE("MIS-08 a starved planner only plans slower: the viewpoint is not given up", "[mission]") {
  // One iteration per tick (a computer far too busy): min_plan_iterations (300) take 30 s of
  // mission time, longer than any sensible time budget. The give-up rule counts iterations, so
  // the first viewpoint is still reached by a planned path, not abandoned.
  BlockScene scene;
  REQUIRE(g_explorer.tuning().min_plan_iterations * 100000ull > 20000000ull);
  for (int k = 0; k < 2000 && g_explorer.counters().paths_flown == 0; ++k) scene.tick(k, 1);
  const ExplorerCounters& c = g_explorer.counters();
  INFO("chosen " << c.targets_chosen << " unreachable " << c.targets_unreachable);
  REQUIRE(c.paths_flown == 1);
  REQUIRE(c.targets_unreachable == 0);
}

TEST_CASE("MIS-10 MIS-11 MIS-17 camera viewpoints are approached along their heading; none lies in sealed water",
          "[mission]") {
  // The block scene with a sonar that misses one detection in four: missed beams pass through
  // the block and mark water behind its walls. Face runs off: MIS-10 is how a camera viewpoint
  // is flown to when it has no run (MIS-18).
  ExplorerTuning tuning;
  tuning.face_runs = false;
  BlockScene scene(tuning);
  const ExplorerOutput& out = scene.out;
  const float leg_m = g_explorer.tuning().camera_approach_leg_m;
  REQUIRE(leg_m > 0.0f);
  int legs_checked = 0, unreachable_kept = 0, unwatered_kept = 0, inside_offered = 0;
  std::uint64_t flown_before = 0;
  for (int k = 0; k < 3000; ++k) {
    scene.tick(k, 100, 4);  // a missed detection "sees" through the block
    // MIS-11: every viewpoint offered to the next-best-view choice is reachable on the map;
    // MIS-17: and through water the sonar has seen while a fresh one there is on offer.
    bool fresh_in_water = false;
    for (const Viewpoint& vp : g_explorer.viewpoints()) {
      if (g_explorer.riskMap().waterReachable(vp.position_ne) && !g_explorer.nextBestView().isTabu(vp)) {
        fresh_in_water = true;
      }
    }
    for (const Viewpoint& vp : g_explorer.viewpoints()) {
      if (!g_explorer.riskMap().reachable(vp.position_ne)) ++unreachable_kept;
      if (fresh_in_water && !g_explorer.riskMap().waterReachable(vp.position_ne)) ++unwatered_kept;
      if (scene.block.distance(vp.position_ne) == 0.0f) ++inside_offered;
    }
    // MIS-10: a new path to a camera viewpoint ends with the straight leg along its heading.
    const ExplorerCounters& c = g_explorer.counters();
    if (c.paths_flown != flown_before) {
      flown_before = c.paths_flown;
      const auto& pts = g_explorer.flownPath().points_ne;
      if (out.has_target && out.phase == ExplorerPhase::inspecting && pts.size() >= 2) {
        const Vec2f last = pts[pts.size() - 1] - pts[pts.size() - 2];
        if (std::fabs(last.norm() - leg_m) < 1e-3f &&
            (pts.back() - out.target_ne).norm() < 1e-4f) {
          CHECK(std::fabs(wrapPi(headingOf(last) - out.target_heading_rad)) < degToRad(0.5f));
          CHECK(g_explorer.riskMap().motionValid(pts[pts.size() - 2], pts.back()));
          ++legs_checked;
        }
      }
    }
  }
  const ExplorerCounters& c = g_explorer.counters();
  INFO("legs " << legs_checked << " flown " << c.paths_flown << " reached " << c.targets_reached
                << " inside offered " << inside_offered);
  CHECK(unreachable_kept == 0);
  CHECK(unwatered_kept == 0);
  // Viewpoint-ticks inside the block, for diagnosis only: on x86-64, 1462 with MIS-11 alone and
  // 40 with MIS-17; on aarch64 (another trajectory) 1100 with MIS-17. They lie where a wall is
  // not confirmed yet: the map's water reaches in there, and so does the flood.
  UNSCOPED_INFO("viewpoint-ticks inside the block: " << inside_offered);
  REQUIRE(g_explorer.riskMap().waterReachableKnown());
  CHECK(legs_checked >= 1);
  REQUIRE(g_explorer.riskMap().reachableKnown());
}

TEST_CASE("MIS-13 a viewpoint is marked reached only where the vehicle has been", "[mission]") {
  // The block scene with one missed detection in five: the map keeps changing, so a kept
  // target creeps from cycle to cycle. However it creeps, what the next-best view remembers as
  // reached (and so tabu) is where the vehicle went: within the arrival tolerance of it, for a
  // viewpoint flown to on its own, and within it of the track, for a face run (MIS-18), which
  // passes its viewpoint and ends beyond the face.
  const bool face_runs = GENERATE(false, true);
  ExplorerTuning tuning;
  tuning.face_runs = face_runs;
  BlockScene scene(tuning);
  std::vector<Vec2f> track;
  const float allowed_m = g_explorer.tuning().los.position_tolerance_m + 0.05f;
  std::size_t visited_before = 0;
  std::uint32_t given_up_before = 0;
  int reached_checked = 0;
  float worst_m = 0.0f;
  // Up to 800 s: room for the mission to end by itself in both modes (the flights and re-plans
  // differ with every change to the planner's tie-breaking; the count below must not).
  for (int k = 0; k < 8000 && scene.out.phase != ExplorerPhase::complete; ++k) {
    scene.sense(k, 5);
    scene.decide(k, 100);
    const NextBestView& nbv = g_explorer.nextBestView();
    if (nbv.visitedCount() != visited_before || nbv.unreachableCount() != given_up_before) {
      const bool given_up = nbv.unreachableCount() != given_up_before;
      visited_before = nbv.visitedCount();
      given_up_before = nbv.unreachableCount();
      REQUIRE(nbv.lastVisited() != nullptr);
      if (!given_up) {
        float d = (nbv.lastVisited()->position_ne - scene.position()).norm();
        if (face_runs) {
          for (const Vec2f& p : track) d = std::min(d, (nbv.lastVisited()->position_ne - p).norm());
        }
        worst_m = std::max(worst_m, d);
        ++reached_checked;
      }
    }
    scene.move();
    track.push_back(scene.position());
  }
  INFO((face_runs ? "face runs: " : "viewpoint by viewpoint: ")
       << "reached " << reached_checked << ", worst distance to the marked viewpoint " << worst_m
       << " m, given up " << given_up_before << ", complete "
       << (scene.out.phase == ExplorerPhase::complete) << ", chosen "
       << g_explorer.counters().targets_chosen);
  if (face_runs) CHECK(g_explorer.counters().face_runs >= 1);
  CHECK(reached_checked >= (face_runs ? 2 : 3));  // a run covers a whole face: fewer targets
  CHECK(worst_m <= allowed_m);
}

TEST_CASE("MIS-18 block scene: camera targets are flown as straight runs along the faces, turning out of camera range",
          "[mission]") {
  // The block scene, face runs on (the default). Every run the explorer flies lies along one of
  // the block's faces, square to it within 2 deg, 2.5 m out (the map knows the wall to half a
  // cell); its turns, when called out of range, are beyond the camera's 5 m from the block; and
  // the flown path ends with the run: line start, line end, exit.
  BlockScene scene;
  int runs_checked = 0;
  std::uint64_t flown_before = 0;
  for (int k = 0; k < 3000 && scene.out.phase != ExplorerPhase::complete; ++k) {
    scene.tick(k, 100);
    const FaceRun* run = g_explorer.activeFaceRun();
    const ExplorerCounters& c = g_explorer.counters();
    const bool new_path = c.paths_flown != flown_before;
    flown_before = c.paths_flown;
    if (run == nullptr || !new_path) continue;
    ++runs_checked;
    const float to_face_deg = radToDeg(wrapPi(run->heading_rad));
    const float off_square_deg = std::fabs(to_face_deg - 90.0f * std::round(to_face_deg / 90.0f));
    INFO("run " << runs_checked << " heading " << to_face_deg << " start " << run->line_start_ne.transpose()
                << " end " << run->line_end_ne.transpose());
    CHECK(off_square_deg < 2.0f);
    const Vec2f mid = 0.5f * (run->line_start_ne + run->line_end_ne);
    CHECK(scene.block.distance(mid) == Approx(2.5f).margin(0.5f));
    if (run->wide_entry) CHECK(scene.block.distance(run->entry_ne) >= 5.0f);
    if (run->wide_exit) CHECK(scene.block.distance(run->exit_ne) >= 5.0f);
    const auto& pts = g_explorer.flownPath().points_ne;
    REQUIRE(pts.size() >= 2);
    // Planned by RRT* or through known pivots (MIS-18): every leg a valid motion on the map.
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) CHECK(g_explorer.riskMap().motionValid(pts[i], pts[i + 1]));
    INFO("path of " << pts.size() << ": ... " << pts[pts.size() - 2].transpose() << " -> " << pts.back().transpose()
                    << "; entry " << run->entry_ne.transpose() << " exit " << run->exit_ne.transpose());
    CHECK((pts.back() - run->exit_ne).norm() < 1e-3f);
  }
  const ExplorerCounters& c = g_explorer.counters();
  INFO("runs " << c.face_runs << " refused " << c.face_runs_refused << " resumed " << c.face_run_resumes
               << " extended " << c.face_run_extensions << " pivot transits " << c.pivot_transits);
  CHECK(runs_checked >= 2);
  CHECK(c.face_runs >= 2);
}

namespace {

// MIS-25's condition, told from outside the explorer: one of a face's first inspection_flights
// flights, the vehicle abreast of the face with its heading within the band of the run's.
bool onInspectionPass(const NavState& nav, const ExplorerTuning& tuning) {
  const FaceRun* run = g_explorer.activeFaceRun();
  if (run == nullptr || g_explorer.activeRunEarlierFlights() >= tuning.inspection_flights) return false;
  if (std::fabs(wrapPi(nav.yaw_rad - run->heading_rad)) > tuning.inspection_heading_rad) return false;
  const Vec2f along = headingVector(run->heading_rad);
  const float abreast_m = (Vec2f(nav.north_m, nav.east_m) - run->face_start_ne).dot(along);
  return abreast_m >= 0.0f && abreast_m <= (run->face_end_ne - run->face_start_ne).dot(along);
}

struct PassFlight {
  int pass_steps = 0;            // steps on the pass (onInspectionPass after the step)
  float fastest_on_pass_mps = 0.0f;
  float fastest_elsewhere_mps = 0.0f;
};

PassFlight flyBlockScene(const ExplorerTuning& tuning) {
  BlockScene scene(tuning);
  PassFlight f;
  for (int k = 0; k < 4000 && scene.out.phase != ExplorerPhase::complete; ++k) {
    scene.sense(k);
    scene.decide(k, 100);
    if (onInspectionPass(scene.v.nav, tuning)) {
      ++f.pass_steps;
      f.fastest_on_pass_mps = std::max(f.fastest_on_pass_mps, scene.out.surge_mps);
    } else {
      f.fastest_elsewhere_mps = std::max(f.fastest_elsewhere_mps, scene.out.surge_mps);
    }
    scene.move();
  }
  return f;
}

}  // namespace

TEST_CASE("MIS-25 a face is flown at the inspection speed while the camera is square on it, transits at full speed",
          "[mission][MIS-25]") {
  // The block scene at 0.2 m/s on the pass (transit limit 0.4 m/s).
  ExplorerTuning tuning;
  tuning.inspection_speed_mps = 0.2f;
  const PassFlight slow = flyBlockScene(tuning);
  const std::uint64_t counted = g_explorer.counters().inspection_pass_steps;
  INFO("pass steps " << slow.pass_steps << " counted " << counted << " fastest on pass " << slow.fastest_on_pass_mps
                     << " elsewhere " << slow.fastest_elsewhere_mps);
  CHECK(slow.pass_steps >= 50);  // the block's 16 m faces: tens of seconds each
  CHECK(slow.fastest_on_pass_mps <= tuning.inspection_speed_mps + 1e-6f);
  CHECK(slow.fastest_elsewhere_mps > tuning.inspection_speed_mps + 0.1f);  // no cap off the pass
  CHECK(counted >= static_cast<std::uint64_t>(slow.pass_steps));  // also steps ending a run
  CHECK(counted <= static_cast<std::uint64_t>(slow.pass_steps) + g_explorer.counters().face_runs);

  // At the vehicle's own speed limit the pass is flown as fast as anything else: off.
  ExplorerTuning off = tuning;
  off.inspection_speed_mps = wallSpec().vehicle.max_speed_mps;
  const PassFlight fast = flyBlockScene(off);
  INFO("off: pass steps " << fast.pass_steps << " fastest on pass " << fast.fastest_on_pass_mps);
  CHECK(g_explorer.counters().inspection_pass_steps == 0);
  CHECK(fast.pass_steps > 0);
  CHECK(fast.fastest_on_pass_mps > tuning.inspection_speed_mps + 0.1f);

  // Speed 0, and no flight of a face at the inspection speed: off as well.
  ExplorerTuning zero = tuning;
  zero.inspection_speed_mps = 0.0f;
  const PassFlight unset = flyBlockScene(zero);
  CHECK(g_explorer.counters().inspection_pass_steps == 0);
  CHECK(unset.fastest_on_pass_mps > tuning.inspection_speed_mps + 0.1f);
  ExplorerTuning none = tuning;
  none.inspection_flights = 0;
  const PassFlight unslowed = flyBlockScene(none);
  CHECK(g_explorer.counters().inspection_pass_steps == 0);
  CHECK(unslowed.pass_steps == 0);  // onInspectionPass counts only the first flights, none here
  CHECK(unslowed.fastest_elsewhere_mps > tuning.inspection_speed_mps + 0.1f);
}

TEST_CASE("MIS-15 a path planned while the vehicle moved is flown from where the vehicle is",
          "[mission]") {
  // A starved planner (2 iterations per tick: about 15 s per plan) and a vehicle pushed 3 m
  // east while the first plan is made, as a current or a navigation jump would. The plan
  // starts where the vehicle was; the path the vehicle flies must start where it is, and every
  // segment of it must be a valid motion on the map it is adopted on.
  BlockScene scene;
  bool pushed = false;
  int adopted = 0;
  std::uint64_t flown_before = 0;
  for (int k = 0; k < 3000 && adopted < 3; ++k) {
    scene.sense(k);
    const Vec2f here = scene.position();
    scene.decide(k, 2);
    const ExplorerCounters& c = g_explorer.counters();
    if (!pushed && c.targets_chosen >= 1 && c.paths_flown == 0) {
      scene.v.nav.east_m += 3.0f;  // while planning: the vehicle holds, so the push is all
      pushed = true;
    }
    if (c.paths_flown != flown_before) {
      flown_before = c.paths_flown;
      ++adopted;
      const auto& pts = g_explorer.flownPath().points_ne;
      REQUIRE(pts.size() >= 2);
      if (g_explorer.riskMap().stateValid(here)) {
        CHECK((pts[0] - here).norm() <= kJoinAtStartM);
        for (std::size_t i = 1; i < pts.size(); ++i) {
          CHECK(g_explorer.riskMap().motionValid(pts[i - 1], pts[i]));
        }
      }
    }
    scene.move();
  }
  const ExplorerCounters& c = g_explorer.counters();
  INFO("flown " << c.paths_flown << " joined " << c.paths_joined << " restarts "
                << c.stale_plan_restarts);
  REQUIRE(pushed);
  REQUIRE(adopted >= 1);
  CHECK(c.paths_joined + c.stale_plan_restarts >= 1);  // the push was noticed
}

TEST_CASE("MIS-07 PLAN-26 a vehicle stopped at the very edge of validity escapes and flies on",
          "[mission]") {
  // After the scan, the vehicle is put where the guards of a real one stopped it (navigation
  // positions come quantised off the bus): the last valid state on the way north to the block's
  // face, found by bisection, within a float step of the vehicle radius from the mapped face.
  // It is a valid state that no motion leaves. The explorer must plan from an escape point and
  // fly; planning from where it is grew no tree, target after target (blocks4 seed 38).
  BlockScene scene;
  int k = 0;
  for (; k < 3000 && g_explorer.counters().targets_chosen == 0; ++k) scene.tick(k, 200);
  REQUIRE(g_explorer.counters().targets_chosen >= 1);
  const RiskMap& risk = g_explorer.riskMap();
  float valid_north = -5.0f;   // the vehicle's start: valid
  float invalid_north = 7.0f;  // inside the block
  REQUIRE(risk.stateValid(Vec2f(valid_north, 0.0f)));
  REQUIRE_FALSE(risk.stateValid(Vec2f(invalid_north, 0.0f)));
  for (int i = 0; i < 60; ++i) {  // bound: float bisection settles well within 60 halvings
    const float mid = 0.5f * (valid_north + invalid_north);
    (risk.stateValid(Vec2f(mid, 0.0f)) ? valid_north : invalid_north) = mid;
  }
  const Vec2f edge(valid_north, 0.0f);
  REQUIRE(risk.stateValid(edge));
  REQUIRE_FALSE(risk.endpointValid(edge));
  scene.v.nav.north_m = edge.x();
  scene.v.nav.east_m = edge.y();
  const std::uint64_t flown_before = g_explorer.counters().paths_flown;
  bool flew = false;
  for (int end = k + 600; k < end && !flew; ++k) {  // 60 s: a handful of plans at 200 a tick
    scene.sense(k);
    scene.decide(k, 200);
    if (g_explorer.counters().paths_flown != flown_before) {
      flew = true;
      const auto& pts = g_explorer.flownPath().points_ne;
      REQUIRE(pts.size() >= 2);
      CHECK(risk.endpointValid(pts[0]));  // the escape point, a motion's start
      CHECK((pts[0] - edge).norm() <= 3.0f);
    }
    scene.move();
  }
  const ExplorerCounters& c = g_explorer.counters();
  INFO("unreachable " << c.targets_unreachable << " escapes " << c.start_escapes << " restarts "
                      << c.stale_plan_restarts);
  REQUIRE(flew);
  CHECK(c.start_escapes >= 1);
}

TEST_CASE("MIS-16 a vehicle still turning onto its path never runs its bow into a wall",
          "[mission]") {
  // The block scene, the vehicle pushed 1.2 m from the block's south face with its bow at it
  // whenever a new path has just been adopted: the path leads away, and until the vehicle has
  // turned the LOS surge would carry it along its bow, towards the wall. Whenever the vehicle
  // is told to move while more than aligned_heading_rad off the LOS heading, the straight run
  // along its bow for the time the turn takes must be a valid motion. At the transit speed
  // throughout (no inspection pass, MIS-25): the faster the surge, the further the bow carries,
  // and at the pass's 0.15 m/s the run along the bow stays valid without a hold.
  ExplorerTuning transit;
  transit.inspection_speed_mps = 0.0f;
  BlockScene scene(transit);
  const float aligned = g_explorer.tuning().aligned_heading_rad;
  const float yaw_rate = wallSpec().vehicle.max_yaw_rate_rad_s;
  std::uint64_t flown_before = 0;
  int pushes = 0, unguarded = 0;
  for (int k = 0; k < 4000 && pushes < 6; ++k) {
    scene.sense(k);
    const Pose2 pose{scene.position(), scene.v.nav.yaw_rad};  // what the explorer decides on
    scene.decide(k, 100);
    const float err = std::fabs(wrapPi(scene.out.heading_rad - pose.yaw_rad));
    if (scene.out.surge_mps > 0.0f && err > aligned) {
      const Vec2f ahead =
          pose.position_ne + (scene.out.surge_mps * err / yaw_rate) * headingVector(pose.yaw_rad);
      if (!g_explorer.riskMap().motionValid(pose.position_ne, ahead)) ++unguarded;
    }
    const ExplorerCounters& c = g_explorer.counters();
    if (c.paths_flown != flown_before) {
      flown_before = c.paths_flown;
      // South face at north 6: the centre 2.0 m out (1.2 m of water beyond the vehicle circle),
      // the bow 30 degrees off the face's normal, towards it.
      scene.v.nav.north_m = 4.0f;
      scene.v.nav.east_m = -4.0f + static_cast<float>(pushes);
      scene.v.nav.yaw_rad = degToRad(pushes % 2 == 0 ? 30.0f : -30.0f);
      ++pushes;
      continue;  // pushed: no move this tick
    }
    scene.move();
  }
  const ExplorerCounters& c = g_explorer.counters();
  INFO("pushes " << pushes << " holds " << c.turn_in_place_holds << " flown " << c.paths_flown
                  << " fresh-return holds " << c.fresh_return_holds << " runs " << c.face_runs
                  << " transits " << c.pivot_transits);
  REQUIRE(pushes >= 2);
  CHECK(unguarded == 0);
  CHECK(c.turn_in_place_holds >= 1);  // the guard was needed, not merely never asked
}

TEST_CASE("MIS-20 close returns where the map has water stop the vehicle; mapped walls and outliers do not",
          "[mission]") {
  // The block scene flown until the vehicle moves with open water on the map a metre ahead. Then
  // a wall appears there that the map does not show (as after a navigation jump): returns 1 m
  // ahead of the bow, from the vehicle's own pose.
  BlockScene scene;
  const ExplorerTuning& tuning = g_explorer.tuning();
  int k = 0;
  auto waterAhead = [&]() {
    const Vec2f ahead = scene.position() + 1.0f * headingVector(scene.v.nav.yaw_rad);
    return g_explorer.riskMap().clearanceM(ahead) > 2.0f * tuning.fresh_return_unmapped_m;
  };
  for (; k < 3000; ++k) {
    scene.tick(k, 100);
    if (k > 300 && scene.out.surge_mps > 0.0f && waterAhead()) break;
  }
  REQUIRE(k < 3000);
  CHECK(g_explorer.counters().fresh_return_holds == 0);  // the ideal sonar sees the map's walls
  const std::uint64_t returns_before = g_explorer.counters().fresh_returns;
  auto returnsAhead = [&](int n, int tick) {
    for (int i = 0; i < n; ++i) {
      Beam b;
      b.ping_time_us = BlockScene::timeOf(tick);
      b.pose = scene.v.nav;
      b.pose.time_us = b.ping_time_us;
      b.head_bearing_rad = degToRad(-3.0f + 3.0f * static_cast<float>(i % 3));
      b.detected = true;
      b.range_m = 1.0f;
      b.intensity = 200;
      g_explorer.addBeam(b);
    }
  };
  // One return is an outlier: the vehicle goes on.
  ++k;
  scene.sense(k);
  returnsAhead(1, k);
  scene.decide(k, 100);
  CHECK(scene.out.surge_mps > 0.0f);
  CHECK(g_explorer.counters().fresh_return_holds == 0);
  // Three are a wall: stop.
  scene.move();
  ++k;
  scene.sense(k);
  returnsAhead(3, k);
  scene.decide(k, 100);
  CHECK(scene.out.surge_mps == 0.0f);
  CHECK(g_explorer.counters().fresh_return_holds == 1);
  CHECK(g_explorer.counters().fresh_returns - returns_before >= 4);
  // Held while they are fresh (the vehicle does not move, so they stay in the way), and on again
  // once they are older than fresh_return_age_us.
  const int hold_ticks = static_cast<int>(tuning.fresh_return_age_us / 100000);
  const int jumped_at = k;
  int moved_at = -1;
  for (++k; k < jumped_at + 3 * hold_ticks && moved_at < 0; ++k) {
    scene.sense(k);
    scene.decide(k, 100);
    if (scene.out.surge_mps > 0.0f) moved_at = k;
    scene.move();
  }
  INFO("held " << (moved_at - jumped_at) << " ticks; holds " << g_explorer.counters().fresh_return_holds);
  CHECK(moved_at >= jumped_at + hold_ticks - 1);
  CHECK(g_explorer.counters().fresh_return_give_ups == 0);
  REQUIRE(moved_at > 0);
}
