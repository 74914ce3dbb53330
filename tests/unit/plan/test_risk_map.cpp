#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "firmware/core/plan/risk_map.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/plan/plan_test_maps.hpp"

using uvp::CellCoord;
using uvp::CellLabel;
using uvp::Grid;
using uvp::RiskMap;
using uvp::RiskMapError;
using uvp::RiskParams;
using uvp::Vec2f;
using uvp::test::bruteClearance;
using uvp::test::fillRect;
using uvp::test::makeBox;
using uvp::test::TestRng;

namespace {
Grid g_grid;    // static storage, as on the vehicle
RiskMap g_risk;

void randomObstacles(Grid& grid, TestRng& rng, int count) {
  const auto& g = grid.geometry();
  for (int i = 0; i < count; ++i) {
    const CellCoord c{static_cast<std::int32_t>(rng.next() % static_cast<std::uint32_t>(g.cells_north)),
                      static_cast<std::int32_t>(rng.next() % static_cast<std::uint32_t>(g.cells_east))};
    grid.setLabel(c, (rng.next() & 1u) ? CellLabel::occupied : CellLabel::viewed);
  }
}

// A 40 m x 40 m box at 0.5 m with 30 random obstacle cells from `seed`, refreshed with `p`;
// rng goes on from there for the test's own draws.
void randomWorld40(TestRng& rng, std::uint32_t seed, const RiskParams& p) {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(40, 40), 0.5f));
  rng.s = seed;
  randomObstacles(g_grid, rng, 30);
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
}
}  // namespace

TEST_CASE("PLAN-01 distance transform is exact at cell centres", "[plan][risk][PLAN-01]") {
  REQUIRE(makeBox(g_grid, Vec2f(-10, 5), Vec2f(23, 31), 0.5f));
  TestRng rng;
  randomObstacles(g_grid, rng, 25);
  // Unseen, occluded, occplane and empty cells are not obstacles.
  g_grid.setLabel(CellCoord{3, 3}, CellLabel::occluded);
  g_grid.setLabel(CellCoord{4, 4}, CellLabel::occplane);
  g_grid.setLabel(CellCoord{5, 5}, CellLabel::empty);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  const auto& g = g_grid.geometry();
  for (std::int32_t n = 0; n < g.cells_north; ++n) {
    for (std::int32_t e = 0; e < g.cells_east; ++e) {
      const Vec2f c = g.centreOf(CellCoord{n, e});
      // Brute force centre-to-centre distance.
      float best = 1e9f;
      for (std::int32_t i = 0; i < g.cells_north; ++i) {
        for (std::int32_t j = 0; j < g.cells_east; ++j) {
          if (!uvp::isObstacle(g_grid.label(CellCoord{i, j}))) continue;
          const float d = (g.centreOf(CellCoord{i, j}) - c).norm();
          if (d < best) best = d;
        }
      }
      const float expect = best - 0.25f > 0.0f ? best - 0.25f : 0.0f;
      REQUIRE(g_risk.clearanceM(c) == Approx(expect).margin(1e-4));
    }
  }
}

TEST_CASE("PLAN-01 clearance is within one cell of the true distance anywhere", "[plan][risk][PLAN-01]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(20, 20), 0.5f));
  TestRng rng;
  rng.s = 777u;
  randomObstacles(g_grid, rng, 15);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  float worst = 0.0f;
  for (int i = 0; i < 3000; ++i) {
    const Vec2f p(rng.uniform(0.0f, 19.99f), rng.uniform(0.0f, 19.99f));
    const float err = std::fabs(g_risk.clearanceM(p) - bruteClearance(g_grid, p));
    if (err > worst) worst = err;
  }
  CAPTURE(worst);
  REQUIRE(worst <= 0.5f);
}

TEST_CASE("PLAN-01 an empty box is far from everything; unknown cells are free", "[plan][risk][PLAN-01][PLAN-02]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(10, 10), 0.5f));
  fillRect(g_grid, Vec2f(2, 2), Vec2f(8, 8), CellLabel::occluded);
  fillRect(g_grid, Vec2f(4, 4), Vec2f(5, 5), CellLabel::occplane);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  REQUIRE(g_risk.clearanceM(Vec2f(5, 5)) > 1000.0f);
  REQUIRE(g_risk.risk(Vec2f(5, 5)) == 0.0f);
  REQUIRE(g_risk.stateValid(Vec2f(5, 5)));
  REQUIRE(g_risk.motionValid(Vec2f(0.5f, 0.5f), Vec2f(9.5f, 9.5f)));
  REQUIRE(g_risk.segmentCost(Vec2f(1, 1), Vec2f(4, 5)) == Approx(5.0f).epsilon(1e-5));
}

TEST_CASE("PLAN-02 risk is 1 at contact, falls with distance and is 0 beyond the influence", "[plan][risk][PLAN-02]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(20, 20), 0.5f));
  fillRect(g_grid, Vec2f(0, 9.6f), Vec2f(20, 10.4f), CellLabel::occupied);  // east [9.5, 10.5]
  RiskParams p;
  p.risk_gain = 5.0f;
  p.influence_m = 3.0f;
  p.vehicle_radius_m = 0.8f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  // Wall occupies east [9.5, 10.5]; hull gap = (east - 10.5) - 0.8.
  REQUIRE(g_risk.risk(Vec2f(10, 10.75f)) == 1.0f);
  float previous = 2.0f;
  for (float east = 11.5f; east < 18.0f; east += 0.25f) {
    const float r = g_risk.risk(Vec2f(10, east));
    REQUIRE(r <= previous);
    REQUIRE(r >= 0.0f);
    previous = r;
  }
  REQUIRE(g_risk.risk(Vec2f(10, 11.8f)) > 0.3f);
  REQUIRE(g_risk.risk(Vec2f(10, 10.5f + 0.8f + 3.0f + 0.3f)) == 0.0f);
  REQUIRE(g_risk.risk(Vec2f(10, 19.0f)) == 0.0f);
  REQUIRE(g_risk.risk(Vec2f(-5, 5)) == 1.0f);  // outside the box
}

TEST_CASE("PLAN-03 stateValid matches the closed-square / closed-disc definition", "[plan][risk][PLAN-03]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(15, 15), 0.5f));
  TestRng rng;
  rng.s = 99u;
  randomObstacles(g_grid, rng, 20);
  RiskParams p;
  p.vehicle_radius_m = 0.8f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  int valid = 0;
  int invalid = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec2f q(rng.uniform(0.0f, 14.999f), rng.uniform(0.0f, 14.999f));
    const float d = bruteClearance(g_grid, q);
    if (std::fabs(d - 0.8f) < 1e-4f) continue;  // float boundary
    const bool expect = d > 0.8f;
    REQUIRE(g_risk.stateValid(q) == expect);
    (expect ? valid : invalid)++;
  }
  REQUIRE(valid > 1000);
  REQUIRE(invalid > 1000);
  REQUIRE_FALSE(g_risk.stateValid(Vec2f(-0.1f, 3)));  // outside the box
  REQUIRE_FALSE(g_risk.stateValid(Vec2f(std::nanf(""), 3)));
}

TEST_CASE("PLAN-04 motions cannot slip through a diagonal gap", "[plan][risk][PLAN-04]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(10, 10), 0.5f));
  // Two cells sharing only the corner (5, 5).
  g_grid.setLabel(CellCoord{9, 9}, CellLabel::occupied);    // [4.5,5] x [4.5,5]
  g_grid.setLabel(CellCoord{10, 10}, CellLabel::occupied);  // [5,5.5] x [5,5.5]
  for (float radius : {0.0f, 0.05f, 0.3f}) {
    RiskParams p;
    p.vehicle_radius_m = radius;
    REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
    REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
    // From the free quadrant north-west of the corner to the one south-east of it.
    REQUIRE(g_risk.stateValid(Vec2f(5.7f, 4.3f)));
    REQUIRE(g_risk.stateValid(Vec2f(4.3f, 5.7f)));
    REQUIRE_FALSE(g_risk.motionValid(Vec2f(5.7f, 4.3f), Vec2f(4.3f, 5.7f)));
    REQUIRE_FALSE(g_risk.motionValid(Vec2f(4.3f, 5.7f), Vec2f(5.7f, 4.3f)));
  }
  // A point vehicle may pass well away from the corner.
  REQUIRE(g_risk.motionValid(Vec2f(7.0f, 2.0f), Vec2f(2.0f, 2.0f)));
}

TEST_CASE("PLAN-04 every point of an accepted motion is a valid state (dense recheck)", "[plan][risk][PLAN-04]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(25, 25), 0.5f));
  TestRng rng;
  rng.s = 4242u;
  randomObstacles(g_grid, rng, 40);
  RiskParams p;
  p.vehicle_radius_m = 0.8f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  int accepted = 0;
  int rejected = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec2f a(rng.uniform(0.0f, 24.99f), rng.uniform(0.0f, 24.99f));
    const Vec2f b = a + Vec2f(rng.uniform(-6, 6), rng.uniform(-6, 6));
    if (!g_risk.geometry().contains(b) || !g_risk.stateValid(a)) continue;
    const bool ok = g_risk.motionValid(a, b);
    // Dense brute force on 2 cm steps.
    const int steps = static_cast<int>((b - a).norm() / 0.02f) + 1;
    bool dense_ok = true;
    for (int s = 0; s <= steps && dense_ok; ++s) {
      const Vec2f q = a + (b - a) * (static_cast<float>(s) / static_cast<float>(steps));
      dense_ok = bruteClearance(g_grid, q) > 0.8f;
    }
    if (ok) {
      REQUIRE(dense_ok);
      ++accepted;
    } else {
      ++rejected;
    }
  }
  REQUIRE(accepted > 200);
  REQUIRE(rejected > 200);
}

TEST_CASE("PLAN-05 segment cost is the risk integral", "[plan][risk][PLAN-05]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(20, 20), 0.5f));
  fillRect(g_grid, Vec2f(8, 8), Vec2f(12, 12), CellLabel::occupied);
  RiskParams p;
  p.risk_gain = 8.0f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  const Vec2f a(6.0f, 2.0f);  // passes 2 m south of the block
  const Vec2f b(6.5f, 18.0f);
  const int n = 20000;
  double integral = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec2f q = a + (b - a) * ((static_cast<float>(i) + 0.5f) / static_cast<float>(n));
    integral += 1.0 + 8.0 * static_cast<double>(g_risk.risk(q));
  }
  integral *= static_cast<double>((b - a).norm()) / n;
  const float cost = g_risk.segmentCost(a, b);
  REQUIRE(cost > (b - a).norm() * 1.05f);  // passes near the block: costs more than its length
  REQUIRE(static_cast<double>(cost) == Approx(integral).epsilon(0.01));
  REQUIRE(g_risk.segmentCost(b, a) == Approx(cost).epsilon(1e-5));
  // Far from the block the cost is the length.
  REQUIRE(g_risk.segmentCost(Vec2f(1, 1), Vec2f(1, 19)) == Approx(18.0f).epsilon(1e-5));
  REQUIRE(std::isinf(g_risk.segmentCost(Vec2f(std::nanf(""), 1), Vec2f(1, 19))));
}

TEST_CASE("PLAN-06 refreshIfChanged follows the grid revision", "[plan][risk][PLAN-06]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(10, 10), 0.5f));
  bool refreshed = false;
  REQUIRE(g_risk.refreshIfChanged(g_grid, refreshed) == RiskMapError::ok);
  REQUIRE(refreshed);
  const std::uint32_t rev = g_risk.revision();
  REQUIRE(g_risk.refreshIfChanged(g_grid, refreshed) == RiskMapError::ok);
  REQUIRE_FALSE(refreshed);
  REQUIRE(g_risk.revision() == rev);
  REQUIRE(g_risk.stateValid(Vec2f(5, 5)));
  g_grid.setLabel(CellCoord{10, 10}, CellLabel::occupied);
  REQUIRE(g_risk.refreshIfChanged(g_grid, refreshed) == RiskMapError::ok);
  REQUIRE(refreshed);
  REQUIRE(g_risk.revision() != rev);
  REQUIRE_FALSE(g_risk.stateValid(Vec2f(5.25f, 5.25f)));
}

TEST_CASE("PLAN-07 bad parameters and an unconfigured grid are refused", "[plan][risk][PLAN-07]") {
  static Grid unconfigured;
  static RiskMap fresh;
  REQUIRE(fresh.refresh(unconfigured) == RiskMapError::grid_not_configured);
  REQUIRE_FALSE(fresh.ready());
  REQUIRE_FALSE(fresh.stateValid(Vec2f(0, 0)));
  RiskParams p;
  p.influence_m = 0.0f;
  REQUIRE(fresh.setParams(p) == RiskMapError::bad_params);
  p = RiskParams{};
  p.risk_gain = std::nanf("");
  REQUIRE(fresh.setParams(p) == RiskMapError::bad_params);
  // The gain is bounded: beyond it the cost integrals lose their precision (fuzz_planner found a
  // gain of 1.3e36 whose integral differed by 1.4 % between a segment's two directions).
  p.risk_gain = std::nextafter(RiskParams::kMaxRiskGain, 2.0f * RiskParams::kMaxRiskGain);
  REQUIRE(fresh.setParams(p) == RiskMapError::bad_params);
  p.risk_gain = 1.3e36f;
  REQUIRE(fresh.setParams(p) == RiskMapError::bad_params);
  p.risk_gain = RiskParams::kMaxRiskGain;
  REQUIRE(fresh.setParams(p) == RiskMapError::ok);
  p.risk_gain = 0.0f;
  REQUIRE(fresh.setParams(p) == RiskMapError::ok);
  REQUIRE(std::string(uvp::describe(RiskMapError::bad_params)).find("gain") != std::string::npos);
}

TEST_CASE("PLAN-24 the camera term is the length flown with the camera on structure, in one direction",
          "[plan][risk][PLAN-24]") {
  // 40 m x 40 m box, a wall 1 m thick along east (north 20.0 - 21.0 m) from east 10 m to 30 m.
  // The camera looks right (+90 deg from the heading) to 5 m.
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(40, 40), 0.5f));
  fillRect(g_grid, Vec2f(20.0f, 10.0f), Vec2f(21.0f, 30.0f), CellLabel::occupied);
  RiskParams p;
  REQUIRE(p.camera_weight == 0.0f);  // the paper's cost unless asked for
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  const Vec2f west_end(17.0f, 2.0f);  // 3 m south of the wall's face, beyond its ends
  const Vec2f east_end(17.0f, 38.0f);
  CHECK_FALSE(g_risk.cameraAware());
  CHECK(g_risk.cameraExposureCost(east_end, west_end) == 0.0f);
  CHECK(g_risk.edgeCost(east_end, west_end) == g_risk.segmentCost(east_end, west_end));  // bit for bit

  p.camera_weight = 1.0f;
  p.camera_axis_rad = uvp::degToRad(90.0f);
  p.camera_range_m = 5.0f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  CHECK(g_risk.cameraAware());
  // Flying west, the camera looks north onto the wall for its 20 m (to within a cell at each end).
  const float west = g_risk.cameraExposureCost(east_end, west_end);
  CHECK(west == Approx(20.0f).margin(1.0f));
  // Flying east, it looks south into open water: nothing.
  CHECK(g_risk.cameraExposureCost(west_end, east_end) == 0.0f);
  // The edge cost is the risk integral plus the term, so it is directed.
  CHECK(g_risk.edgeCost(east_end, west_end) ==
        Approx(g_risk.segmentCost(east_end, west_end) + west).epsilon(1e-6));
  CHECK(g_risk.edgeCost(west_end, east_end) == g_risk.segmentCost(west_end, east_end));
  // A part of the track: only the length beside the wall counts (east 20 -> 26 m: 6 m).
  CHECK(g_risk.cameraExposureCost(Vec2f(17.0f, 26.0f), Vec2f(17.0f, 20.0f)) == Approx(6.0f).margin(0.5f));
  // Beyond camera range (6 m from the face) nothing, in either direction.
  CHECK(g_risk.cameraExposureCost(Vec2f(14.0f, 38.0f), Vec2f(14.0f, 2.0f)) == 0.0f);
  CHECK(g_risk.cameraExposureCost(Vec2f(14.0f, 2.0f), Vec2f(14.0f, 38.0f)) == 0.0f);
  // Within range on the other side of the wall (north of it, flying east: camera south).
  CHECK(g_risk.cameraExposureCost(Vec2f(24.0f, 2.0f), Vec2f(24.0f, 38.0f)) == Approx(20.0f).margin(1.0f));
  // Flying straight at the wall (north), the camera looks east along it: nothing within range
  // until the track is beside the wall's west end.
  CHECK(g_risk.cameraExposureCost(Vec2f(5.0f, 8.0f), Vec2f(15.0f, 8.0f)) == 0.0f);
  // The weight scales it; a camera on the left side swaps the directions.
  p.camera_weight = 2.5f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  CHECK(g_risk.cameraExposureCost(east_end, west_end) == Approx(2.5f * west).epsilon(1e-5));
  p.camera_weight = 1.0f;
  p.camera_axis_rad = uvp::degToRad(-90.0f);
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  CHECK(g_risk.cameraExposureCost(east_end, west_end) == 0.0f);
  CHECK(g_risk.cameraExposureCost(west_end, east_end) == Approx(west).margin(1e-4));
  // Degenerate and non-finite input: a point has no direction (0), infinity costs infinity.
  CHECK(g_risk.cameraExposureCost(west_end, west_end) == 0.0f);
  CHECK(g_risk.cameraExposureCost(west_end, Vec2f(std::nanf(""), 3.0f)) == 0.0f);
  CHECK(std::isinf(g_risk.edgeCost(west_end, Vec2f(std::numeric_limits<float>::infinity(), 3.0f))));

  // Bad camera parameters are refused and leave the map's parameters as they were.
  for (int bad = 0; bad < 7; ++bad) {
    RiskParams q = p;
    switch (bad) {
      case 0: q.camera_weight = -0.1f; break;
      case 1: q.camera_weight = std::nanf(""); break;
      case 2: q.camera_weight = std::nextafter(RiskParams::kMaxCameraWeight, 1000.0f); break;
      case 3: q.camera_range_m = 0.0f; break;
      case 4: q.camera_range_m = std::numeric_limits<float>::infinity(); break;
      case 5: q.camera_axis_rad = 3.2f; break;
      default: q.camera_axis_rad = std::nanf(""); break;
    }
    INFO("bad case " << bad);
    CHECK(g_risk.setParams(q) == RiskMapError::bad_params);
    CHECK(g_risk.cameraExposureCost(west_end, east_end) == Approx(west).margin(1e-4));
  }
  CHECK(std::string(uvp::describe(RiskMapError::bad_params)).find("camera") != std::string::npos);
  REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
}

TEST_CASE("PLAN-08 refresh and queries do not allocate", "[plan][risk][PLAN-08][alloc]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(200, 200), 0.5f));  // full capacity, 400 x 400
  fillRect(g_grid, Vec2f(50, 50), Vec2f(60, 120), CellLabel::occupied);
  fillRect(g_grid, Vec2f(120, 20), Vec2f(122, 180), CellLabel::viewed);
  float sink = 0.0f;
  static RiskMap camera;
  RiskParams with_camera;
  with_camera.camera_weight = 1.0f;
  REQUIRE(camera.setParams(with_camera) == RiskMapError::ok);
  UVP_REQUIRE_NO_ALLOCATIONS({
    REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
    REQUIRE(camera.refresh(g_grid) == RiskMapError::ok);
    for (int i = 0; i < 1000; ++i) {
      const Vec2f a(static_cast<float>(i % 200), static_cast<float>((i * 7) % 200));
      const Vec2f b(static_cast<float>((i * 3) % 200), static_cast<float>((i * 11) % 200));
      sink += g_risk.segmentCost(a, b) + g_risk.risk(a) + g_risk.clearanceM(b);
      sink += camera.edgeCost(a, b);  // the camera term's rays too (PLAN-24)
      sink += g_risk.stateValid(a) ? 1.0f : 0.0f;
      sink += g_risk.motionValid(a, b) ? 1.0f : 0.0f;
      uvp::SegmentIntegral s;
      g_risk.beginSegment(s, a, b, 0.0f, 0.0f);
      sink += g_risk.segmentFloorBound(s);
    }
    REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);  // rebuilds the floors
  });
  REQUIRE(sink > 0.0f);
  REQUIRE_FALSE(g_risk.stateValid(Vec2f(55, 80)));
  REQUIRE(g_risk.clearanceM(Vec2f(70, 80)) == Approx(10.0f).margin(0.5f));
}

TEST_CASE("PLAN-05 clearance bounds on the segment cost hold", "[plan][risk][PLAN-05]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(40, 40), 0.5f));
  TestRng rng;
  rng.s = 31337u;
  randomObstacles(g_grid, rng, 30);
  fillRect(g_grid, Vec2f(10, 5), Vec2f(12, 30), CellLabel::occupied);
  RiskParams p;
  p.risk_gain = 10.0f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  int free_count = 0;
  int tight = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec2f a(rng.uniform(0.0f, 39.99f), rng.uniform(0.0f, 39.99f));
    const Vec2f b(rng.uniform(0.0f, 39.99f), rng.uniform(0.0f, 39.99f));
    const float len = (b - a).norm();
    const float ca = g_risk.clearanceM(a);
    const float cb = g_risk.clearanceM(b);
    const float cost = g_risk.segmentCost(a, b);
    const float lower = g_risk.segmentCostLowerBound(ca, cb, len);
    REQUIRE(lower <= cost * (1.0f + 1e-6f));
    if (lower > len * 1.01f) ++tight;
    if (g_risk.segmentRiskFree(ca, cb, len)) {
      REQUIRE(cost == len);
      ++free_count;
    }
  }
  REQUIRE(tight > 100);  // the bound does more than cost >= length
  CAPTURE(free_count);
}

TEST_CASE("PLAN-05 samplings computed four at a time begin the same integral bit for bit",
          "[plan][risk][PLAN-05]") {
  TestRng rng;
  randomWorld40(rng, 5151u, RiskParams{});
  int integrals = 0;
  for (int i = 0; i < 3000; ++i) {
    Vec2f a[4], b[4];
    float len[4];
    for (int l = 0; l < 4; ++l) {
      a[l] = Vec2f(rng.uniform(0.0f, 39.99f), rng.uniform(0.0f, 39.99f));
      const float pick = rng.uniform(0.0f, 1.0f);
      if (pick < 0.05f) {
        b[l] = a[l];  // no length: n = 0
      } else if (pick < 0.15f) {
        // A whole number of half cells along north: where ceil must not round up.
        const float k = std::floor(rng.uniform(1.0f, 40.0f));
        b[l] = Vec2f(std::min(a[l].x() + 0.25f * k, 39.99f), a[l].y());
      } else {
        b[l] = Vec2f(rng.uniform(0.0f, 39.99f), rng.uniform(0.0f, 39.99f));
      }
      len[l] = std::sqrt((a[l] - b[l]).squaredNorm());  // as the planner takes it
    }
    RiskMap::Sampling sampling[4];
    g_risk.segmentSamplings4(len, sampling);
    for (int l = 0; l < 4; ++l) {
      uvp::SegmentIntegral plain, given;
      g_risk.beginSegment(plain, a[l], b[l], 0.0f, 0.0f);
      g_risk.beginSegment(given, a[l], b[l], 0.0f, 0.0f, sampling[l]);
      CAPTURE(len[l], plain.n, sampling[l].n);
      REQUIRE(given.length_m == plain.length_m);
      REQUIRE(given.n == plain.n);
      REQUIRE(given.inv_n == plain.inv_n);
      if (i % 10 == 0) {
        (void)g_risk.advanceSegment(given, RiskMap::kMaxCostSamples);
        REQUIRE(g_risk.segmentValue(given) == g_risk.segmentCost(a[l], b[l]));
        ++integrals;
      }
    }
  }
  REQUIRE(integrals == 1200);
}

TEST_CASE("PLAN-05 the four-lane clearance bound equals the scalar one bit for bit",
          "[plan][risk][PLAN-05]") {
  TestRng rng;
  RiskParams p;
  p.risk_gain = 10.0f;
  randomWorld40(rng, 4242u, p);
  int risky = 0;
  for (int i = 0; i < 5000; ++i) {
    float ca[4], len[4], bound[4];
    // Clearances from 0 (touching) to well beyond radius + influence, lengths from 0 (the
    // scalar form's own case) to a long edge.
    for (int l = 0; l < 4; ++l) {
      ca[l] = rng.uniform(0.0f, 1.0f) < 0.1f ? 0.0f : rng.uniform(0.0f, 6.0f);
      len[l] = rng.uniform(0.0f, 1.0f) < 0.05f ? 0.0f : rng.uniform(0.0f, 15.0f);
    }
    const float cb = rng.uniform(0.0f, 6.0f);
    g_risk.segmentCostLowerBounds4(ca, cb, len, bound);
    for (int l = 0; l < 4; ++l) {
      const float scalar = g_risk.segmentCostLowerBound(ca[l], cb, len[l]);
      CAPTURE(ca[l], cb, len[l]);
      REQUIRE(bound[l] == scalar);
      if (scalar > len[l] * 1.01f) ++risky;
    }
  }
  REQUIRE(risky > 1000);  // the risk part is exercised, not only the length
}

namespace {
// Integrates a begun segment by chunks of 8, checking after every chunk that the partial bound
// stays at or below the final value; returns the final value.
float integrateChecked(const RiskMap& risk, uvp::SegmentIntegral& s, float cost) {
  for (int guard = 0; guard <= RiskMap::kMaxCostSamples && !s.done(); ++guard) {
    (void)risk.advanceSegment(s, 8);
    REQUIRE(risk.segmentPartialLowerBound(s) <= cost * (1.0f + 1e-6f));
  }
  return risk.segmentValue(s);
}
}  // namespace

TEST_CASE("PLAN-05 risk-floor bounds on the segment cost hold, alone and under a partial integral",
          "[plan][risk][PLAN-05]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(40, 40), 0.5f));
  TestRng rng;
  rng.s = 4242u;
  randomObstacles(g_grid, rng, 40);
  fillRect(g_grid, Vec2f(10, 5), Vec2f(12, 30), CellLabel::occupied);
  fillRect(g_grid, Vec2f(25, 20), Vec2f(30, 24), CellLabel::viewed);
  RiskParams p;
  p.risk_gain = 10.0f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  int tighter = 0, stopped = 0, coarse_tighter = 0, coarse_stopped = 0, groups_of_three = 0;
  for (int round = 0; round < 2; ++round) {
    if (round == 1) {
      // New risk parameters take effect without a refresh: the floors follow them (a smaller
      // risk everywhere, so floors left from the old parameters would exceed it).
      p.risk_gain = 40.0f;
      p.influence_m = 1.0f;
      p.vehicle_radius_m = 0.0f;
      REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
    }
    for (int i = 0; i < 10000; ++i) {
      // Every fourth segment runs along the box's edges, where the interpolation clamps.
      const bool edge = (i % 4) == 0;
      const Vec2f a = edge ? Vec2f(0.0f, rng.uniform(0.0f, 39.99f))
                           : Vec2f(rng.uniform(0.0f, 39.99f), rng.uniform(0.0f, 39.99f));
      const Vec2f b = edge ? Vec2f(rng.uniform(39.9f, 39.999f), rng.uniform(0.0f, 39.99f))
                           : Vec2f(rng.uniform(0.0f, 39.99f), rng.uniform(0.0f, 39.99f));
      const float cost = g_risk.segmentCost(a, b);
      const float ca = g_risk.clearanceM(a), cb = g_risk.clearanceM(b);
      uvp::SegmentIntegral s;
      g_risk.beginSegment(s, a, b, ca, cb);
      const float floor_bound = g_risk.segmentFloorBound(s);
      REQUIRE(s.floor_complete());
      REQUIRE(floor_bound <= cost * (1.0f + 1e-6f));
      if (floor_bound > g_risk.segmentCostLowerBound(ca, cb, (b - a).norm()) * 1.01f) ++tighter;
      // The integral with the floors bounding its tail: every partial bound below the value,
      // and the value the same as segmentCost, bit for bit.
      REQUIRE(integrateChecked(g_risk, s, cost) == cost);
      // The floor pass (four samples at a time) read the squares the integral read.
      REQUIRE(s.floor_before_i == s.floor_sum);
      // The coarse floors: at most the floors (sample by sample, group by group), so a lower
      // bound too.
      uvp::SegmentIntegral c;
      g_risk.beginSegment(c, a, b, ca, cb);
      const float coarse_bound = g_risk.segmentCoarseFloorBound(c);
      REQUIRE(c.coarse_complete());
      REQUIRE(c.coarse_sum <= s.floor_sum);
      REQUIRE(coarse_bound <= floor_bound);
      if (coarse_bound > g_risk.segmentCostLowerBound(ca, cb, (b - a).norm()) * 1.01f) {
        ++coarse_tighter;
      }
      if (c.coarse_group == 3) ++groups_of_three;
      // Either pass stopped early at a threshold below its full bound answers above the
      // threshold; resumed, it gives the sum and the bound of one pass. True if it stopped.
      using uvp::SegmentIntegral;
      auto stopsAndResumes = [&](float (RiskMap::*pass)(SegmentIntegral&, float) const,
                                 bool (SegmentIntegral::*complete)() const,
                                 std::uint32_t SegmentIntegral::*sum, float full_bound,
                                 std::uint32_t full_sum) {
        SegmentIntegral r;
        g_risk.beginSegment(r, a, b, ca, cb);
        const float threshold = 0.5f * (full_bound + (b - a).norm());
        const float early = (g_risk.*pass)(r, threshold);
        if ((r.*complete)()) return false;
        REQUIRE(early > threshold);
        REQUIRE((g_risk.*pass)(r, std::numeric_limits<float>::infinity()) == full_bound);
        REQUIRE(r.*sum == full_sum);
        return true;
      };
      if (stopsAndResumes(&RiskMap::segmentCoarseFloorBound, &SegmentIntegral::coarse_complete,
                          &SegmentIntegral::coarse_sum, coarse_bound, c.coarse_sum)) {
        ++coarse_stopped;
      }
      if (stopsAndResumes(&RiskMap::segmentFloorBound, &SegmentIntegral::floor_complete,
                          &SegmentIntegral::floor_sum, floor_bound, s.floor_sum)) {
        ++stopped;
      }
    }
  }
  CAPTURE(tighter, stopped, coarse_tighter, coarse_stopped, groups_of_three);
  REQUIRE(tighter > 2000);  // tighter than the end-clearance bound on many segments
  REQUIRE(stopped > 100);   // the early stop was exercised
  REQUIRE(coarse_tighter > 1000);
  REQUIRE(coarse_stopped > 100);
  REQUIRE(groups_of_three > 10000);  // most segments read one block per three samples
  REQUIRE(groups_of_three < 20000);  // and the groups of two (2h near a cell) occur too
  // A segment with an end outside the box: the length only, and no floors recorded.
  uvp::SegmentIntegral out;
  g_risk.beginSegment(out, Vec2f(-1.0f, 5.0f), Vec2f(20.0f, 20.0f), 0.0f, 0.0f);
  REQUIRE(g_risk.segmentFloorBound(out) <= (Vec2f(20.0f, 20.0f) - Vec2f(-1.0f, 5.0f)).norm());
  REQUIRE_FALSE(out.floor_complete());
  REQUIRE(g_risk.segmentCoarseFloorBound(out) <= (Vec2f(20.0f, 20.0f) - Vec2f(-1.0f, 5.0f)).norm());
  REQUIRE_FALSE(out.coarse_complete());
}

TEST_CASE("PLAN-09 reachability: a sealed region is unreachable, a gap as wide as the vehicle is not",
          "[plan][risk][PLAN-09]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(40, 40), 0.5f));
  REQUIRE(g_risk.setParams(RiskParams{10.0f, 1.5f, 0.8f}) == RiskMapError::ok);
  // A closed ring of wall (one cell thick) around [10, 20] x [10, 20].
  fillRect(g_grid, Vec2f(10, 10), Vec2f(20, 10.5f), CellLabel::occupied);
  fillRect(g_grid, Vec2f(10, 19.5f), Vec2f(20, 20), CellLabel::occupied);
  fillRect(g_grid, Vec2f(10, 10), Vec2f(10.5f, 20), CellLabel::occupied);
  fillRect(g_grid, Vec2f(19.5f, 10), Vec2f(20, 20), CellLabel::viewed);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  // Unknown until computed: nothing is called unreachable.
  REQUIRE_FALSE(g_risk.reachableKnown());
  REQUIRE(g_risk.reachable(Vec2f(15, 15)));
  REQUIRE(g_risk.computeReachable(Vec2f(5, 5)));
  REQUIRE(g_risk.reachableKnown());
  CHECK(g_risk.reachable(Vec2f(5, 5)));
  CHECK(g_risk.reachable(Vec2f(35, 35)));
  CHECK(g_risk.reachable(Vec2f(15, 25)));
  CHECK_FALSE(g_risk.reachable(Vec2f(15, 15)));  // inside the ring
  CHECK_FALSE(g_risk.reachable(Vec2f(10.2f, 15)));  // the wall itself
  CHECK_FALSE(g_risk.reachable(Vec2f(-1, 5)));    // outside the box
  // From inside, the outside is unreachable.
  REQUIRE(g_risk.computeReachable(Vec2f(15, 15)));
  CHECK(g_risk.reachable(Vec2f(13, 17)));
  CHECK_FALSE(g_risk.reachable(Vec2f(5, 5)));

  // A 1 m gap in the south wall: narrower than the vehicle (1.6 m): still sealed.
  fillRect(g_grid, Vec2f(10, 14.5f), Vec2f(10.5f, 15.5f), CellLabel::empty);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  REQUIRE_FALSE(g_risk.reachableKnown());  // a refresh makes the last computation stale
  REQUIRE(g_risk.computeReachable(Vec2f(5, 5)));
  CHECK_FALSE(g_risk.reachable(Vec2f(15, 15)));
  // A 3 m gap: open, and the planner's own validity agrees there is a way through.
  fillRect(g_grid, Vec2f(10, 13.5f), Vec2f(10.5f, 16.5f), CellLabel::empty);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  REQUIRE(g_risk.computeReachable(Vec2f(5, 5)));
  CHECK(g_risk.reachable(Vec2f(15, 15)));
  CHECK(g_risk.motionValid(Vec2f(7, 15), Vec2f(13, 15)));
}

TEST_CASE("PLAN-09 reachability from a vehicle too close to a wall starts at the nearest passable cell",
          "[plan][risk][PLAN-09]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(20, 20), 0.5f));
  REQUIRE(g_risk.setParams(RiskParams{10.0f, 1.5f, 0.8f}) == RiskMapError::ok);
  fillRect(g_grid, Vec2f(10, 0), Vec2f(10.5f, 20), CellLabel::occupied);  // a wall across the box
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  // 0.3 m from the wall (its estimate has drifted): its own cell is not passable.
  REQUIRE_FALSE(g_risk.stateValid(Vec2f(9.7f, 5)));
  REQUIRE(g_risk.computeReachable(Vec2f(9.7f, 5)));
  CHECK(g_risk.reachable(Vec2f(5, 15)));          // its side of the wall
  CHECK_FALSE(g_risk.reachable(Vec2f(15, 15)));   // the other side
  // Boxed in with nothing passable near: unknown, nothing declared unreachable.
  fillRect(g_grid, Vec2f(0, 0), Vec2f(20, 20), CellLabel::occupied);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  REQUIRE_FALSE(g_risk.computeReachable(Vec2f(5, 5)));
  CHECK_FALSE(g_risk.reachableKnown());
  CHECK(g_risk.reachable(Vec2f(15, 15)));
}

TEST_CASE("PLAN-09 reachability at full capacity allocates nothing", "[plan][risk][PLAN-09][alloc]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(200, 200), 0.5f));  // 400 x 400
  fillRect(g_grid, Vec2f(50, 50), Vec2f(60, 120), CellLabel::occupied);
  REQUIRE(g_risk.setParams(RiskParams{10.0f, 1.5f, 0.8f}) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  bool ok = false;
  UVP_REQUIRE_NO_ALLOCATIONS({ ok = g_risk.computeReachable(Vec2f(1, 1)); });
  REQUIRE(ok);
  REQUIRE(g_risk.reachable(Vec2f(199, 199)));
  REQUIRE_FALSE(g_risk.reachable(Vec2f(55, 80)));
}

TEST_CASE("PLAN-20 water reachability: a pocket the sonar cleared behind a wall with an unseen far side",
          "[plan][risk][PLAN-20]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(40, 40), 0.5f));
  REQUIRE(g_risk.setParams(RiskParams{10.0f, 1.5f, 0.8f}) == RiskMapError::ok);
  // The vehicle's water: the south half of the box, seen empty.
  fillRect(g_grid, Vec2f(0, 0), Vec2f(20, 40), CellLabel::empty);
  // A structure's south wall at north 20 (confirmed), and behind it a pocket of water that
  // missed echoes cleared, [20.5, 25] x [10, 20]; the rest of the north half is unseen.
  fillRect(g_grid, Vec2f(20, 5), Vec2f(20.5f, 25), CellLabel::occupied);
  fillRect(g_grid, Vec2f(20.5f, 10), Vec2f(25, 20), CellLabel::empty);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  const Vec2f vehicle(5, 15), pocket(22.5f, 15), open_water(15, 30);
  // Unknown until computed: nothing is called unreachable.
  REQUIRE_FALSE(g_risk.waterReachableKnown());
  REQUIRE(g_risk.waterReachable(pocket));
  REQUIRE(g_risk.computeReachable(vehicle));
  REQUIRE(g_risk.computeWaterReachable(vehicle, g_grid));
  REQUIRE(g_risk.waterReachableKnown());
  // Round the wall's end through unseen cells the pocket is reachable; through water it is not.
  CHECK(g_risk.reachable(pocket));
  CHECK_FALSE(g_risk.waterReachable(pocket));
  CHECK(g_risk.waterReachable(open_water));
  CHECK(g_risk.reachable(open_water));     // the first flood's answers are kept
  CHECK_FALSE(g_risk.waterReachable(Vec2f(30, 35)));  // unseen
  CHECK_FALSE(g_risk.waterReachable(Vec2f(-1, 5)));   // outside the box
  // The sonar sees the water round the wall's east end: the pocket joins the vehicle's water.
  fillRect(g_grid, Vec2f(20.5f, 20), Vec2f(25, 35), CellLabel::empty);
  fillRect(g_grid, Vec2f(20, 25), Vec2f(20.5f, 35), CellLabel::empty);
  REQUIRE(g_risk.computeWaterReachable(vehicle, g_grid));  // labels newer than the refresh
  CHECK(g_risk.waterReachable(pocket));
  // A refresh makes the computation stale; a grid of another geometry is refused.
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  REQUIRE_FALSE(g_risk.waterReachableKnown());
  static Grid other;  // static storage: a grid is too large for the stack
  REQUIRE(makeBox(other, Vec2f(0, 0), Vec2f(20, 40), 0.5f));
  CHECK_FALSE(g_risk.computeWaterReachable(vehicle, other));
  CHECK_FALSE(g_risk.waterReachableKnown());
  CHECK(g_risk.waterReachable(Vec2f(30, 35)));  // unknown again: nothing declared unreachable
  CHECK_FALSE(g_risk.computeWaterReachable(Vec2f(NAN, 5), g_grid));
}

TEST_CASE("PLAN-20 water reachability at full capacity allocates nothing", "[plan][risk][PLAN-20][alloc]") {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(200, 200), 0.5f));  // 400 x 400
  fillRect(g_grid, Vec2f(0, 0), Vec2f(200, 200), CellLabel::empty);
  fillRect(g_grid, Vec2f(50, 50), Vec2f(60, 120), CellLabel::occupied);
  REQUIRE(g_risk.setParams(RiskParams{10.0f, 1.5f, 0.8f}) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  bool ok = false;
  UVP_REQUIRE_NO_ALLOCATIONS({ ok = g_risk.computeWaterReachable(Vec2f(1, 1), g_grid); });
  REQUIRE(ok);
  REQUIRE(g_risk.waterReachable(Vec2f(199, 199)));
  REQUIRE_FALSE(g_risk.waterReachable(Vec2f(55, 80)));
}

TEST_CASE("PLAN-25 the camera axis meets a wall obliquely, squarely, or not within range",
          "[plan][risk][PLAN-25]") {
  // A wall east [9.5, 10.5] along the whole box; the camera 2.5 m west of its face.
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(20, 20), 0.5f));
  fillRect(g_grid, Vec2f(0, 9.6f), Vec2f(20, 10.4f), CellLabel::occupied);
  RiskParams p;
  p.camera_range_m = 5.0f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  const Vec2f cam(10.0f, 7.0f);
  const float square = uvp::degToRad(5.0f);
  const float east = uvp::degToRad(90.0f);
  CHECK_FALSE(g_risk.cameraAxisOblique(cam, east, square));                          // square on
  CHECK_FALSE(g_risk.cameraAxisOblique(cam, east - uvp::degToRad(3.0f), square));   // within the band
  CHECK(g_risk.cameraAxisOblique(cam, east - uvp::degToRad(30.0f), square));        // 2.9 m, 30 deg off
  CHECK(g_risk.cameraAxisOblique(cam, east + uvp::degToRad(45.0f), square));        // either side
  CHECK_FALSE(g_risk.cameraAxisOblique(cam, east - uvp::degToRad(70.0f), square));  // 7.3 m: beyond range
  CHECK_FALSE(g_risk.cameraAxisOblique(cam, -east, square));                        // open water
  // cameraAxisHit tells a square hit from none, and names the wall cell met.
  CellCoord hit{-1, -1};
  CHECK(g_risk.cameraAxisHit(cam, east, square, &hit) == RiskMap::AxisHit::square);
  CHECK(hit.north == g_grid.geometry().cellOf(Vec2f(10.0f, 9.75f)).north);
  CHECK(hit.east == g_grid.geometry().cellOf(Vec2f(10.0f, 9.75f)).east);
  CHECK(g_risk.cameraAxisHit(cam, east - uvp::degToRad(30.0f), square, nullptr) == RiskMap::AxisHit::oblique);
  CHECK(g_risk.cameraAxisHit(cam, -east, square, &hit) == RiskMap::AxisHit::none);
  // A wider band takes 30 deg as square; a shorter range puts the wall out of it.
  CHECK_FALSE(g_risk.cameraAxisOblique(cam, east - uvp::degToRad(30.0f), uvp::degToRad(35.0f)));
  p.camera_range_m = 2.0f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  CHECK_FALSE(g_risk.cameraAxisOblique(cam, east - uvp::degToRad(30.0f), square));
  // Defined answers: non-finite input, and a map never refreshed.
  CHECK_FALSE(g_risk.cameraAxisOblique(Vec2f(NAN, 7.0f), east, square));
  CHECK_FALSE(g_risk.cameraAxisOblique(cam, INFINITY, square));
  static RiskMap fresh;  // static storage, as on the vehicle
  CHECK_FALSE(fresh.cameraAxisOblique(cam, east - uvp::degToRad(30.0f), square));
}
