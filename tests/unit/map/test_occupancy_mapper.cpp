// MAP-06..MAP-09, MAP-11, MAP-12: counters, labels, occlusion, neighbour re-labelling,
// saturation, full capacity, no allocation.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "firmware/core/map/occupancy_mapper.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/map/map_test_helpers.hpp"

using namespace uvp;
using uvp::test::defaultMapperParams;
using uvp::test::levelBeam;
using uvp::test::squareGeometry;

namespace {
Grid g_grid;  // static storage, as on the vehicle
OccupancyMapper g_mapper;

// 20 m x 20 m box at 0.5 m: 40 x 40 cells; the vehicle sits at the centre of cell (10, 10).
constexpr float kVn = 5.25f, kVe = 5.25f;
constexpr float kNorth = 0.0f;

OccupancyMapper& freshMapper(float size_m = 20.0f) {
  REQUIRE(g_grid.configure(squareGeometry(size_m)) == GridConfigError::ok);
  REQUIRE(g_mapper.configure(defaultMapperParams(), g_grid) == MapperConfigError::ok);
  return g_mapper;
}

void integrate(OccupancyMapper& m, const Beam& b) {
  const IntegrateResult r = m.integrateBeam(b);
  REQUIRE(r.status == IntegrateStatus::integrated);
}

// Beam north from column `east_cell` (centre), detecting at the centre of row `hit_row`.
Beam northHit(std::int32_t east_cell, std::int32_t hit_row) {
  const float e = 0.5f * static_cast<float>(east_cell) + 0.25f;
  return levelBeam(kVn, e, kNorth, true, 0.5f * static_cast<float>(hit_row) + 0.25f - kVn);
}
Beam northMiss(std::int32_t east_cell) {
  return levelBeam(kVn, 0.5f * static_cast<float>(east_cell) + 0.25f, kNorth, false, 0.0f);
}

CellLabel at(std::int32_t n, std::int32_t e) { return g_grid.label(CellCoord{n, e}); }

// Invariant: every label equals what the rules give now (so no neighbour update was missed).
std::int32_t inconsistentLabels(const OccupancyMapper& m) {
  std::int32_t bad = 0;
  const GridGeometry& geo = g_grid.geometry();
  for (std::int32_t i = 0; i < geo.cellCount(); ++i) {
    const CellCoord c = geo.coordOf(i);
    if (m.computeLabel(c) != g_grid.cell(c).label) ++bad;
  }
  return bad;
}
}  // namespace

TEST_CASE("MAP-06 a detection: empty before it, occupied at it", "[map][labels][MAP-06]") {
  OccupancyMapper& m = freshMapper();
  integrate(m, northHit(10, 16));
  for (std::int32_t n = 10; n < 16; ++n) {
    CHECK(at(n, 10) == CellLabel::empty);
    CHECK(g_grid.cell(CellCoord{n, 10}).empty_count == 1);
  }
  CHECK(at(16, 10) == CellLabel::occupied);
  CHECK(g_grid.cell(CellCoord{16, 10}).occupied_count == 1);
  CHECK(g_grid.cell(CellCoord{16, 10}).empty_count == 0);
  CHECK(at(9, 10) == CellLabel::unseen);   // behind the sonar
  CHECK(at(12, 11) == CellLabel::unseen);  // beside the beam
  CHECK(m.counters().occupied_updates == 1);
  CHECK(m.counters().empty_updates == 6);
}

TEST_CASE("MAP-06 a no-detection beam makes every cell to maximum range empty",
          "[map][labels][MAP-06]") {
  OccupancyMapper& m = freshMapper(40.0f);  // 80 x 80 cells: max range (20 m) ends inside
  integrate(m, northMiss(10));
  for (std::int32_t n = 10; n <= 50; ++n) CHECK(at(n, 10) == CellLabel::empty);  // 5.25 + 20 m
  CHECK(at(51, 10) == CellLabel::unseen);
  CHECK(m.counters().occupied_updates == 0);
}

TEST_CASE("MAP-06 outlier rejection: one hit among twenty passes stays empty at tau 0.1",
          "[map][labels][MAP-06]") {
  OccupancyMapper& m = freshMapper();
  for (int i = 0; i < 20; ++i) integrate(m, northMiss(10));
  integrate(m, northHit(10, 16));
  CHECK(at(16, 10) == CellLabel::empty);  // tau = 1/21
  integrate(m, northHit(10, 16));
  CHECK(at(16, 10) == CellLabel::empty);  // tau = 2/22 = 0.0909
  integrate(m, northHit(10, 16));
  CHECK(at(16, 10) == CellLabel::occupied);  // tau = 3/23 = 0.13 > 0.1
  // A detection never leaves its shadow occluded where cells are already known.
  CHECK(at(17, 10) == CellLabel::empty);
}

TEST_CASE("MAP-14 beams stop at a confirmed surface; an open-water outlier is still cleared",
          "[map][labels][MAP-14]") {
  OccupancyMapper& m = freshMapper(40.0f);
  // A wall cell confirmed by three detections; the cells behind it are occluded.
  for (int i = 0; i < 3; ++i) integrate(m, northHit(10, 16));
  REQUIRE(at(16, 10) == CellLabel::occupied);
  REQUIRE(at(18, 10) == CellLabel::occluded);
  for (int i = 0; i < 10; ++i) integrate(m, northMiss(10));
  CHECK(at(16, 10) == CellLabel::occupied);  // not cleared by missed echoes
  CHECK(g_grid.cell(CellCoord{16, 10}).empty_count == 0);
  CHECK(at(18, 10) == CellLabel::occluded);  // the inside stays unknown
  CHECK(at(15, 10) == CellLabel::empty);
  CHECK(m.counters().beams_stopped_at_surface == 10);
  // A detection beyond the surface (an outlier range) is cut there too: nothing behind changes.
  integrate(m, northHit(10, 30));
  CHECK(at(30, 10) != CellLabel::occupied);
  CHECK(at(18, 10) == CellLabel::occluded);
  CHECK(m.counters().beams_stopped_at_surface == 11);
  // One outlier hit in open water: the next misses pass through it and clear it.
  integrate(m, northHit(20, 30));
  REQUIRE(at(30, 20) == CellLabel::occupied);
  for (int i = 0; i < 10; ++i) integrate(m, northMiss(20));
  CHECK(at(30, 20) == CellLabel::empty);
  CHECK(inconsistentLabels(m) == 0);
}

TEST_CASE("MAP-07 occlusion behind a detection, up to maximum range", "[map][labels][MAP-07]") {
  OccupancyMapper& m = freshMapper(40.0f);
  integrate(m, northHit(10, 16));
  for (std::int32_t n = 17; n <= 50; ++n) {
    CHECK(at(n, 10) == CellLabel::occluded);
    CHECK((g_grid.cell(CellCoord{n, 10}).flags & kCellOccluded) != 0);
  }
  CHECK(at(51, 10) == CellLabel::unseen);  // beyond maximum range
  CHECK(m.counters().occluded_marks == 34);
}

TEST_CASE("MAP-07 an occluded cell touching an empty cell is occplane", "[map][labels][MAP-07]") {
  OccupancyMapper& m = freshMapper();
  integrate(m, northMiss(11));      // column 11 empty
  integrate(m, northHit(10, 16));   // column 10 occluded behind row 16
  for (std::int32_t n = 17; n < 40; ++n) CHECK(at(n, 10) == CellLabel::occplane);
  CHECK(inconsistentLabels(m) == 0);
}

TEST_CASE("MAP-08 turning to or from empty re-labels the neighbours", "[map][labels][MAP-08]") {
  OccupancyMapper& m = freshMapper();
  integrate(m, northHit(10, 16));
  REQUIRE(at(20, 10) == CellLabel::occluded);
  // (20, 11) turns unseen -> empty: its occluded neighbour (20, 10) becomes occplane.
  const std::uint64_t before = m.counters().neighbour_relabels;
  integrate(m, northMiss(11));
  CHECK(at(20, 10) == CellLabel::occplane);
  CHECK(m.counters().neighbour_relabels > before);
  // (20, 11) turns empty -> occupied: (20, 10) has no empty neighbour left, back to occluded.
  integrate(m, northHit(11, 20));
  REQUIRE(at(20, 11) == CellLabel::occupied);
  CHECK(at(20, 10) == CellLabel::occluded);
  CHECK(at(19, 10) == CellLabel::occplane);  // still touches empty (19, 11)
  CHECK(inconsistentLabels(m) == 0);
}

TEST_CASE("MAP-06 MAP-07 MAP-10 every label transition", "[map][labels][MAP-06][MAP-07][MAP-10]") {
  OccupancyMapper& m = freshMapper();
  CameraParams cam;  // right side; facing west puts the optical axis north
  const Pose2 facing_west{Vec2f(kVn, kVe), -0.5f * kPi};
  const CellCoord target{16, 10};

  integrate(m, northHit(10, 16));
  CHECK(at(12, 10) == CellLabel::empty);     // unseen -> empty
  CHECK(at(16, 10) == CellLabel::occupied);  // unseen -> occupied
  CHECK(at(20, 10) == CellLabel::occluded);  // unseen -> occluded
  integrate(m, northMiss(11));
  CHECK(at(20, 10) == CellLabel::occplane);  // occluded -> occplane
  integrate(m, northHit(11, 20));
  CHECK(at(20, 10) == CellLabel::occluded);  // occplane -> occluded
  integrate(m, northHit(11, 20));
  integrate(m, northMiss(9));
  CHECK(at(20, 10) == CellLabel::occplane);  // occluded -> occplane again via (20, 9)
  // occupied -> empty: passes through the detected cell.
  for (int i = 0; i < 8; ++i) integrate(m, northMiss(10));
  CHECK(at(16, 10) == CellLabel::occupied);  // tau = 1/9
  CHECK(at(20, 10) == CellLabel::empty);     // occplane -> empty
  integrate(m, northMiss(10));
  CHECK(at(16, 10) == CellLabel::empty);  // occupied -> empty: tau = 1/10 is not > 0.1
  integrate(m, northHit(10, 16));
  CHECK(at(16, 10) == CellLabel::occupied);  // empty -> occupied (2 / 11; not yet a confirmed
                                             // surface, so passes still reach it: MAP-14)
  const CameraResult cr = m.markCameraFootprint(facing_west, cam);
  REQUIRE(cr.status == CameraStatus::ok);
  CHECK(at(16, 10) == CellLabel::viewed);  // occupied -> viewed
  // Passes by detections farther along the line (a confirmed cell stops misses: MAP-14).
  for (int i = 0; i < 8; ++i) integrate(m, northHit(10, 30));
  CHECK(at(16, 10) == CellLabel::viewed);  // 2 / 19
  integrate(m, northHit(10, 30));
  CHECK(at(16, 10) == CellLabel::empty);  // viewed -> empty (2 / 20 = tau threshold)
  integrate(m, northHit(10, 16));
  CHECK(at(16, 10) == CellLabel::viewed);  // empty -> viewed: the camera flag is kept
  CHECK((g_grid.cell(target).flags & kCellCameraSeen) != 0);
  CHECK(inconsistentLabels(m) == 0);
}

TEST_CASE("MAP-08 labels stay consistent under random beams", "[map][labels][MAP-08]") {
  OccupancyMapper& m = freshMapper();
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> pos(-2.0f, 22.0f), ang(-kPi, kPi), rng_m(0.8f, 19.0f);
  std::bernoulli_distribution det(0.7);
  for (int i = 0; i < 3000; ++i) {
    const IntegrateResult r =
        m.integrateBeam(levelBeam(pos(rng), pos(rng), ang(rng), det(rng), rng_m(rng)));
    REQUIRE(r.status == IntegrateStatus::integrated);
  }
  CHECK(inconsistentLabels(m) == 0);
  std::int32_t per_label[kCellLabelCount] = {};
  for (std::int32_t i = 0; i < g_grid.geometry().cellCount(); ++i) {
    ++per_label[static_cast<int>(g_grid.cell(i).label)];
  }
  CHECK(per_label[static_cast<int>(CellLabel::empty)] > 100);
  CHECK(per_label[static_cast<int>(CellLabel::occupied)] > 10);
}

TEST_CASE("MAP-09 counters saturate instead of wrapping", "[map][labels][MAP-09]") {
  OccupancyMapper& m = freshMapper();
  Cell& pass = g_grid.cell(CellCoord{12, 10});
  Cell& hit = g_grid.cell(CellCoord{16, 10});
  pass.empty_count = OccupancyMapper::kCounterMax - 1;
  hit.occupied_count = OccupancyMapper::kCounterMax - 1;
  hit.empty_count = 1000;
  integrate(m, northHit(10, 16));
  integrate(m, northHit(10, 16));
  integrate(m, northHit(10, 16));
  CHECK(pass.empty_count == OccupancyMapper::kCounterMax);
  CHECK(hit.occupied_count == OccupancyMapper::kCounterMax);
  CHECK(hit.empty_count == 1000);
  CHECK(m.counters().saturated_updates == 4);  // 2 empty + 2 occupied increments lost
  CHECK(at(12, 10) == CellLabel::empty);
  CHECK(at(16, 10) == CellLabel::occupied);
  CHECK(m.counters().occupied_updates == 3);
}

TEST_CASE("MAP-11 bad parameters are refused with a reason", "[map][config][MAP-11]") {
  static Grid unconfigured;
  OccupancyMapper m;
  CHECK(m.configure(defaultMapperParams(), unconfigured) == MapperConfigError::grid_not_configured);
  REQUIRE(g_grid.configure(squareGeometry(20.0f)) == GridConfigError::ok);
  MapperParams p = defaultMapperParams();
  p.tau_threshold = 1.0f;
  CHECK(m.configure(p, g_grid) == MapperConfigError::tau_invalid);
  p.tau_threshold = std::nanf("");
  CHECK(m.configure(p, g_grid) == MapperConfigError::tau_invalid);
  p = defaultMapperParams();
  p.sonar.max_range_m = -1.0f;
  CHECK(m.configure(p, g_grid) == MapperConfigError::sonar_invalid);
  p = defaultMapperParams();
  p.sonar.beam_width_rad = 0.0f;
  CHECK(m.configure(p, g_grid) == MapperConfigError::sonar_invalid);
  p = defaultMapperParams();
  p.filter.max_roll_rad = -0.1f;
  CHECK(m.configure(p, g_grid) == MapperConfigError::filter_invalid);
  CHECK_FALSE(m.configured());
  CHECK(m.integrateBeam(northMiss(3)).status == IntegrateStatus::not_configured);
  CHECK(m.markCameraFootprint(Pose2{}, CameraParams{}).status == CameraStatus::not_configured);
  CHECK(std::string(describe(MapperConfigError::tau_invalid)).find("tau") != std::string::npos);
}

TEST_CASE("MAP-02 MAP-11 rejected and refused beams leave the map unchanged",
          "[map][config][MAP-02][MAP-11]") {
  OccupancyMapper& m = freshMapper();
  const std::uint32_t rev = g_grid.revision();
  Beam b = northHit(10, 16);
  b.pose.roll_rad = 0.5f;
  CHECK(m.integrateBeam(b).verdict == BeamVerdict::roll_exceeded);
  b = northHit(10, 16);
  b.pose.north_m = 1e12f;  // finite, but absurd: the traversal refuses it
  CHECK(m.integrateBeam(b).status == IntegrateStatus::trace_refused);
  b = levelBeam(-100.0f, -100.0f, 0.0f, true, 10.0f);  // wholly outside the box
  CHECK(m.integrateBeam(b).status == IntegrateStatus::integrated);
  CHECK(g_grid.revision() == rev);
  CHECK(m.counters().beams_rejected == 1);
  CHECK(m.counters().beams_trace_refused == 1);
  CHECK(m.counters().beams_outside_box == 1);
  CHECK(m.filter().count(BeamVerdict::roll_exceeded) == 1);
}

TEST_CASE("MAP-11 MAP-12 full capacity: a 400 x 400 grid, beams from corners and outside, "
          "no allocation",
          "[map][capacity][MAP-11][MAP-12]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(-100, -100), Vec2f(200, 200), 0.5f, geo) == GridConfigError::ok);
  REQUIRE(geo.cellCount() == config::kMaxGridCells);
  REQUIRE(g_grid.configure(geo) == GridConfigError::ok);
  OccupancyMapper& m = g_mapper;
  REQUIRE(m.configure(defaultMapperParams(), g_grid) == MapperConfigError::ok);
  // Vehicle positions: the four corners, edge midpoints, the centre, and just outside the box.
  const float p[] = {-100.0f, -99.9f, 0.0f, 99.9f, 100.0f, 105.0f};
  std::uint32_t beams = 0;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (float n : p) {
      for (float e : p) {
        for (int k = 0; k < 200; ++k) {
          const float heading = -kPi + kTwoPi * static_cast<float>(k) / 200.0f;
          const bool detect = (k % 3) != 0;
          const IntegrateResult r = m.integrateBeam(levelBeam(n, e, heading, detect, 12.0f));
          if (r.status != IntegrateStatus::integrated) FAIL("beam not integrated");
          ++beams;
        }
      }
    }
  });
  CHECK(beams == 7200);
  CHECK(m.counters().beams_outside_box > 0);
  CHECK(inconsistentLabels(m) == 0);
  // Corner cells were reached, and nothing beyond the box was touched (the grid has none).
  CHECK(g_grid.label(CellCoord{0, 0}) != CellLabel::unseen);
  CHECK(g_grid.label(CellCoord{399, 399}) != CellLabel::unseen);
  CHECK(g_grid.label(CellCoord{0, 399}) != CellLabel::unseen);
}

TEST_CASE("MAP-12 steady-state beam integration does not allocate", "[map][alloc][MAP-12]") {
  OccupancyMapper& m = freshMapper();
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> pos(1.0f, 19.0f), ang(-kPi, kPi), rm(0.8f, 19.0f);
  Beam beams[512];
  for (Beam& b : beams) b = levelBeam(pos(rng), pos(rng), ang(rng), (rng() & 3u) != 0, rm(rng));
  const Pose2 pose{Vec2f(10.0f, 10.0f), 0.3f};
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (const Beam& b : beams) (void)m.integrateBeam(b);
    (void)m.integrateBeams(beams, 512);  // the executive's batches
    for (int i = 0; i < 20; ++i) (void)m.markCameraFootprint(pose, CameraParams{});
  });
  CHECK(m.counters().beams_integrated == 1024);
  CHECK(m.counters().camera_frames == 20);
}

namespace {
// A plain model of one beam's effect (sdd.md MAP-06, MAP-07, MAP-09, MAP-14), cell by cell
// through traceSegment, with every label recomputed from scratch afterwards. The mapper's
// fast paths (empty cells, the shadow, the closed-form walk) must give the same grid.
struct ModelCell {
  std::uint32_t empty = 0, occ = 0;
  bool occluded = false;
};
bool occupiedByTau(const ModelCell& k, double tau) {
  // sdd.md "tau test in integers": occ * 10^6 > round(tau * 10^6) * (occ + empty).
  const std::uint64_t ppm = static_cast<std::uint64_t>(std::lround(tau * 1e6));
  return std::uint64_t{k.occ} * 1000000u > ppm * (k.occ + k.empty);
}
void modelBeam(std::vector<ModelCell>& cells, const GridGeometry& geo, const ProjectedBeam& pb,
               double tau) {
  const TracePlan plan = planSegment(geo, pb.origin_ne, pb.reach_ne);
  if (plan.status != TraceStatus::ok) return;
  const std::int32_t hit =
      pb.detected ? stepsToParam(plan, geo, static_cast<double>(pb.hit_fraction)) : -1;
  std::int32_t pos = 0;
  bool stopped = false;
  traceSegment(geo, pb.origin_ne, pb.reach_ne, [&](std::int32_t i) {
    ModelCell& k = cells[static_cast<std::size_t>(i)];
    const std::int32_t here = pos++;
    if (stopped) return true;
    if (hit < 0 || here < hit) {
      if (k.occ >= OccupancyMapper::kSurfaceMinHits && occupiedByTau(k, tau)) {  // MAP-14
        stopped = true;
      } else if (k.empty < OccupancyMapper::kCounterMax) {
        ++k.empty;
      }
    } else if (here == hit) {
      if (k.occ < OccupancyMapper::kCounterMax) ++k.occ;
    } else if (k.occ == 0 && k.empty == 0) {
      k.occluded = true;
    }
    return true;
  });
}
CellLabel modelLabel(const std::vector<ModelCell>& cells, const GridGeometry& geo, CellCoord c,
                     double tau) {
  const ModelCell& k = cells[static_cast<std::size_t>(geo.indexOf(c))];
  if (k.occ + k.empty > 0) return occupiedByTau(k, tau) ? CellLabel::occupied : CellLabel::empty;
  if (!k.occluded) return CellLabel::unseen;
  const CellCoord nb[4] = {{c.north + 1, c.east}, {c.north - 1, c.east},
                           {c.north, c.east + 1}, {c.north, c.east - 1}};
  for (const CellCoord& n : nb) {
    if (geo.inBounds(n) && modelLabel(cells, geo, n, tau) == CellLabel::empty) {
      return CellLabel::occplane;
    }
  }
  return CellLabel::occluded;
}
}  // namespace

TEST_CASE("MAP-06 MAP-07 MAP-14 the mapper's fast paths equal a plain per-cell model",
          "[map][labels][MAP-06][MAP-07][MAP-08][MAP-14]") {
  for (const float tau : {0.1f, 0.6f}) {
    INFO("tau " << tau);
    MapperParams params = defaultMapperParams();
    params.tau_threshold = tau;
    REQUIRE(g_grid.configure(squareGeometry(20.0f)) == GridConfigError::ok);
    REQUIRE(g_mapper.configure(params, g_grid) == MapperConfigError::ok);
    const GridGeometry& geo = g_grid.geometry();
    std::vector<ModelCell> model(static_cast<std::size_t>(geo.cellCount()));
    BeamFilter filter;
    REQUIRE(filter.configure(params.sonar, params.filter, params.mission_depth_m) ==
            BeamFilterConfigError::ok);
    std::mt19937 rng(2024);
    std::uniform_real_distribution<float> pos(-2.0f, 22.0f), ang(-3.14f, 3.14f), range(1.0f, 19.0f);
    std::uniform_int_distribution<int> kind(0, 9);
    // A few fixed walls, so that cells get confirmed and beams stop at them.
    const Vec2f walls[3] = {Vec2f(6.0f, 14.0f), Vec2f(15.0f, 5.0f), Vec2f(12.0f, 12.0f)};
    std::int32_t mismatches = 0, integrated = 0;
    for (int i = 0; i < 3000; ++i) {
      const Vec2f p(pos(rng), pos(rng));
      float heading = ang(rng), r = range(rng);
      bool detected = kind(rng) < 6;
      if (kind(rng) < 5) {  // aim at a wall: repeated detections of the same cells
        const Vec2f d = walls[i % 3] - p;
        heading = std::atan2(d.y(), d.x());
        r = d.norm();
        detected = r > 0.6f && r < 19.0f && kind(rng) < 8;
      }
      const Beam b = levelBeam(p.x(), p.y(), heading, detected, r);
      ProjectedBeam pb;
      const bool accepted = filter.apply(b, pb) == BeamVerdict::accepted;
      if (g_mapper.integrateBeam(b).status == IntegrateStatus::integrated) ++integrated;
      if (accepted) modelBeam(model, geo, pb, static_cast<double>(tau));
    }
    for (std::int32_t idx = 0; idx < geo.cellCount(); ++idx) {
      const CellCoord c = geo.coordOf(idx);
      const Cell& k = g_grid.cell(c);
      const ModelCell& mk = model[static_cast<std::size_t>(idx)];
      if (k.empty_count != mk.empty || k.occupied_count != mk.occ ||
          ((k.flags & kCellOccluded) != 0) != mk.occluded ||
          k.label != modelLabel(model, geo, c, static_cast<double>(tau))) {
        if (mismatches < 3) {
          UNSCOPED_INFO("cell " << c.north << "," << c.east << ": mapper " << k.empty_count << "/"
                                << k.occupied_count << "/" << int(k.flags) << "/"
                                << labelName(k.label) << ", model " << mk.empty << "/" << mk.occ
                                << "/" << mk.occluded << "/"
                                << labelName(modelLabel(model, geo, c, static_cast<double>(tau))));
        }
        ++mismatches;
      }
    }
    CHECK(mismatches == 0);
    CHECK(integrated > 2500);
    CHECK(g_mapper.counters().beams_stopped_at_surface > 50);
  }
}

namespace {
// Cells whose counters, flags or label differ between two grids of the same geometry.
std::int32_t cellsDiffering(const Grid& x, const Grid& y) {
  std::int32_t differ = 0;
  for (std::int32_t i = 0; i < x.geometry().cellCount(); ++i) {
    const Cell& a = x.cell(i);
    const Cell& b = y.cell(i);
    if (a.empty_count != b.empty_count || a.occupied_count != b.occupied_count ||
        a.flags != b.flags || a.label != b.label) {
      ++differ;
    }
  }
  return differ;
}

// A second grid and mapper configured like freshMapper()'s, to compare two ways in.
struct SecondMapper {
  Grid grid;
  OccupancyMapper mapper;
};
SecondMapper& freshSecondMapper() {
  static SecondMapper s;
  REQUIRE(s.grid.configure(squareGeometry(20.0f)) == GridConfigError::ok);
  REQUIRE(s.mapper.configure(defaultMapperParams(), s.grid) == MapperConfigError::ok);
  return s;
}
}  // namespace

TEST_CASE("MAP-06 integrateProjected is integrateBeam without the filter",
          "[map][labels][MAP-06]") {
  OccupancyMapper& m = freshMapper();
  SecondMapper& second = freshSecondMapper();
  const Grid& other = second.grid;
  OccupancyMapper& other_mapper = second.mapper;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> pos(1.0f, 19.0f), ang(-3.14f, 3.14f), range(0.2f, 21.0f);
  std::int32_t rejected = 0;
  for (int i = 0; i < 2000; ++i) {
    const Beam b = levelBeam(pos(rng), pos(rng), ang(rng), i % 3 != 0, range(rng));
    (void)m.integrateBeam(b);
    ProjectedBeam pb;
    if (other_mapper.filter().classify(b) != BeamVerdict::accepted) {
      ++rejected;
      continue;
    }
    BeamFilter f = other_mapper.filter();
    REQUIRE(f.apply(b, pb) == BeamVerdict::accepted);
    REQUIRE(other_mapper.integrateProjected(pb).status == IntegrateStatus::integrated);
  }
  CHECK(cellsDiffering(g_grid, other) == 0);
  CHECK(rejected > 50);  // ranges near the limits: the filter did work on integrateBeam's side
  CHECK(m.counters().cells_traversed == other_mapper.counters().cells_traversed);
}

TEST_CASE("MAP-06 integrateBeams is integrateBeam beam by beam", "[map][labels][MAP-06]") {
  OccupancyMapper& m = freshMapper();
  SecondMapper& second = freshSecondMapper();
  const Grid& other = second.grid;
  OccupancyMapper& other_mapper = second.mapper;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> pos(1.0f, 19.0f), ang(-3.14f, 3.14f), range(0.2f, 21.0f);
  // Batches of every size from 1 to 40, rejected beams among them (ranges near the limits).
  static Beam batch[40];
  std::size_t integrated_batched = 0;
  std::int32_t integrated_single = 0;
  for (int round = 0; round < 120; ++round) {
    const std::size_t n = 1 + static_cast<std::size_t>(round % 40);
    for (std::size_t i = 0; i < n; ++i) {
      batch[i] = levelBeam(pos(rng), pos(rng), ang(rng), (round + i) % 3 != 0, range(rng));
      if (m.integrateBeam(batch[i]).status == IntegrateStatus::integrated) ++integrated_single;
    }
    integrated_batched += other_mapper.integrateBeams(batch, n);
  }
  CHECK(cellsDiffering(g_grid, other) == 0);
  CHECK(integrated_batched == static_cast<std::size_t>(integrated_single));
  const MapperCounters& a = m.counters();
  const MapperCounters& b = other_mapper.counters();
  CHECK(a.beams_in == b.beams_in);
  CHECK(a.beams_integrated == b.beams_integrated);
  CHECK(a.beams_rejected == b.beams_rejected);
  CHECK(a.beams_rejected > 50);
  CHECK(a.cells_traversed == b.cells_traversed);
  CHECK(a.empty_updates == b.empty_updates);
  CHECK(a.occupied_updates == b.occupied_updates);
  CHECK(a.occluded_marks == b.occluded_marks);
  CHECK(a.label_changes == b.label_changes);
  CHECK(a.beams_stopped_at_surface == b.beams_stopped_at_surface);
  for (std::size_t v = 0; v < kBeamVerdictCount; ++v) {
    CHECK(m.filter().count(static_cast<BeamVerdict>(v)) ==
          other_mapper.filter().count(static_cast<BeamVerdict>(v)));
  }
  CHECK(other_mapper.integrateBeams(nullptr, 3) == 0);
  CHECK(other_mapper.integrateBeams(batch, 0) == 0);
  CHECK(other_mapper.counters().beams_in == b.beams_in);
}
