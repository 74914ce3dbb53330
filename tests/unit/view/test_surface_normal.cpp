#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "firmware/core/view/surface_normal.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/view/synthetic_maps.hpp"

using namespace uvp;
using namespace uvp::test;

namespace {
Grid g_grid;

struct WallError {
  float max_deg = 0.0f;
  float mean_deg = 0.0f;
  int cells = 0;
  int failures = 0;
};

// Paints a 2-cell-thick wall through the box centre with outward normal at `angle_deg` and
// measures the normal error over every surface cell at least `margin` cells from the box edge.
WallError measureWall(float angle_deg, std::int32_t depth, const Vec2f& through_ne) {
  REQUIRE(uvp::test::makeBox(g_grid, 20.0f, 0.5f));
  const Vec2f n = headingVector(degToRad(angle_deg));
  paintHalfPlaneWall(g_grid, through_ne, n, 1.0f);
  WallError w;
  float sum = 0.0f;
  const GridGeometry& geo = g_grid.geometry();
  const std::int32_t margin = depth + 2;
  for (std::int32_t r = margin; r < geo.cells_north - margin; ++r) {
    for (std::int32_t c = margin; c < geo.cells_east - margin; ++c) {
      const CellCoord cc{r, c};
      if (g_grid.label(cc) != CellLabel::occupied) continue;
      bool surface = false;
      const CellCoord nb[4] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const CellCoord& k : nb) surface = surface || g_grid.label(k) == CellLabel::empty;
      if (!surface) continue;
      const NormalResult res = estimateSurfaceNormal(g_grid, cc, depth);
      if (res.status != NormalStatus::ok) {
        ++w.failures;
        continue;
      }
      const float err = angleBetweenDeg(res.normal_ne, n);
      sum += err;
      if (err > w.max_deg) w.max_deg = err;
      ++w.cells;
    }
  }
  w.mean_deg = w.cells > 0 ? sum / static_cast<float>(w.cells) : 0.0f;
  return w;
}
}  // namespace

TEST_CASE("VIEW-N01 normal on straight walls of many orientations is within a few degrees",
          "[view][normal][VIEW-N01][VIEW-05]") {
  const float angles[] = {0.0f, 90.0f, 180.0f, 270.0f, 45.0f, 135.0f, -45.0f, 22.5f,
                          30.0f, 60.0f, 10.0f, 112.5f, 200.0f, 337.5f};
  // Several offsets of the wall line, so that rasterisations of the same angle differ.
  const Vec2f through[] = {Vec2f(10.0f, 10.0f), Vec2f(10.13f, 10.07f), Vec2f(9.81f, 10.29f),
                           Vec2f(10.37f, 9.66f)};
  float worst_mean = 0.0f;
  float worst_max = 0.0f;
  for (const float a : angles) {
    for (const Vec2f& p : through) {
      const WallError w = measureWall(a, kDefaultNormalDepthCells, p);
      INFO("wall normal angle " << a << " through " << p.x() << "," << p.y());
      REQUIRE(w.failures == 0);
      REQUIRE(w.cells > 10);
      CHECK(w.mean_deg < 3.0f);
      CHECK(w.max_deg < 10.0f);
      worst_mean = std::fmax(worst_mean, w.mean_deg);
      worst_max = std::fmax(worst_max, w.max_deg);
    }
  }
  std::printf("VIEW-N01 straight walls: worst mean error %.2f deg, worst single cell %.2f deg\n",
              static_cast<double>(worst_mean), static_cast<double>(worst_max));
}

TEST_CASE("VIEW-N02 normal at a convex corner points along the outward bisector",
          "[view][normal][VIEW-N02][VIEW-06]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  // Block occupying cells north 20..29, east 20..29; the corner cell (20, 20) faces south-west.
  paintRect(g_grid, 20, 20, 29, 29, CellLabel::occupied);
  const NormalResult r = estimateSurfaceNormal(g_grid, CellCoord{20, 20});
  REQUIRE(r.status == NormalStatus::ok);
  CHECK(angleBetweenDeg(r.normal_ne, Vec2f(-1.0f, -1.0f)) < 2.0f);
  // One cell away from the corner along the south face the normal already leans to the face's.
  const NormalResult s = estimateSurfaceNormal(g_grid, CellCoord{20, 22});
  REQUIRE(s.status == NormalStatus::ok);
  const float to_face = angleBetweenDeg(s.normal_ne, Vec2f(-1.0f, 0.0f));
  CHECK(to_face < 45.0f);
  CHECK(to_face > 0.5f);  // still influenced by the corner: a real centroid, not a constant
  // Far from the corner the south face's normal is exact.
  const NormalResult f = estimateSurfaceNormal(g_grid, CellCoord{20, 26});
  REQUIRE(f.status == NormalStatus::ok);
  CHECK(angleBetweenDeg(f.normal_ne, Vec2f(-1.0f, 0.0f)) < 0.5f);
}

TEST_CASE("VIEW-N03 normal at a concave corner points into the open quadrant",
          "[view][normal][VIEW-N03][VIEW-06]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  // L shape (paper Fig. 3): a wall along the north edge (rows 30..31) and one along the east
  // edge (cols 30..31); the inner corner cell (29, 29)... is empty; the wall cells (30, 29) and
  // (29, 30) face it. The corner cell of the L's inside is (30, 30).
  paintRect(g_grid, 30, 5, 31, 31, CellLabel::occupied);
  paintRect(g_grid, 5, 30, 31, 31, CellLabel::occupied);
  const NormalResult r = estimateSurfaceNormal(g_grid, CellCoord{30, 30});
  REQUIRE(r.status == NormalStatus::ok);
  CHECK(angleBetweenDeg(r.normal_ne, Vec2f(-1.0f, -1.0f)) < 2.0f);
  // Beside the corner on the north wall, the normal is between the wall's (-1, 0) and the
  // bisector, closer to the wall's as the distance grows.
  const NormalResult a = estimateSurfaceNormal(g_grid, CellCoord{30, 28});
  const NormalResult b = estimateSurfaceNormal(g_grid, CellCoord{30, 20});
  REQUIRE(a.status == NormalStatus::ok);
  REQUIRE(b.status == NormalStatus::ok);
  const float a_wall = angleBetweenDeg(a.normal_ne, Vec2f(-1.0f, 0.0f));
  CHECK(a_wall < 45.0f);
  CHECK(a_wall > angleBetweenDeg(b.normal_ne, Vec2f(-1.0f, 0.0f)));
  CHECK(angleBetweenDeg(b.normal_ne, Vec2f(-1.0f, 0.0f)) < 0.5f);
}

TEST_CASE("VIEW-N04 normal of an occplane frontier cell points to the seen water",
          "[view][normal][VIEW-N04][VIEW-07]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 20, 0, 39, 39, CellLabel::occluded);  // north half never seen
  markOccplane(g_grid);
  REQUIRE(g_grid.label(CellCoord{20, 10}) == CellLabel::occplane);
  const NormalResult r = estimateSurfaceNormal(g_grid, CellCoord{20, 10});
  REQUIRE(r.status == NormalStatus::ok);
  CHECK(angleBetweenDeg(r.normal_ne, Vec2f(-1.0f, 0.0f)) < 0.5f);
}

TEST_CASE("VIEW-N05 normal failures are values: interior, isolated, out of box, bad depth",
          "[view][normal][VIEW-N05][VIEW-07][VIEW-20]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 10, 10, 20, 20, CellLabel::occupied);
  CHECK(estimateSurfaceNormal(g_grid, CellCoord{15, 15}).status == NormalStatus::no_empty_cells);
  paint(g_grid, CellCoord{30, 30}, CellLabel::occupied);  // lone cell: empty all around
  CHECK(estimateSurfaceNormal(g_grid, CellCoord{30, 30}).status == NormalStatus::ambiguous);
  CHECK(estimateSurfaceNormal(g_grid, CellCoord{-1, 3}).status == NormalStatus::out_of_bounds);
  CHECK(estimateSurfaceNormal(g_grid, CellCoord{40, 3}).status == NormalStatus::out_of_bounds);
  CHECK(estimateSurfaceNormal(g_grid, CellCoord{10, 12}, 0).status == NormalStatus::bad_depth);
  CHECK(estimateSurfaceNormal(g_grid, CellCoord{10, 12}, config::kMaxNormalDepthCells + 1).status ==
        NormalStatus::bad_depth);
  // The largest depth works and stays exact on a straight face.
  const NormalResult r = estimateSurfaceNormal(g_grid, CellCoord{10, 15}, config::kMaxNormalDepthCells);
  REQUIRE(r.status == NormalStatus::ok);
  CHECK(angleBetweenDeg(r.normal_ne, Vec2f(-1.0f, 0.0f)) < 0.5f);
  // Growth does not pass through unseen cells: a face whose water is unseen has no normal.
  fill(g_grid, CellLabel::unseen);
  paintRect(g_grid, 10, 10, 20, 20, CellLabel::occupied);
  CHECK(estimateSurfaceNormal(g_grid, CellCoord{10, 15}).status == NormalStatus::no_empty_cells);
  CHECK(std::string(describe(NormalStatus::ambiguous)).size() > 5);
}

TEST_CASE("VIEW-N06 normal growth does not leak through a thin diagonal wall",
          "[view][normal][VIEW-N06][VIEW-07]") {
  // A block's south face with a one-cell, 8-connected diagonal fin leaving it toward the
  // south-east: (19,22), (18,23), ... (15,26). Water east of the fin is reachable from the
  // target (20,20) only diagonally through the fin or around its end (outside the radius).
  auto paintFin = [](bool east_of_fin_seen) {
    REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
    fill(g_grid, CellLabel::empty);
    paintRect(g_grid, 20, 5, 30, 35, CellLabel::occupied);
    for (std::int32_t k = 0; k <= 4; ++k) paint(g_grid, CellCoord{19 - k, 22 + k}, CellLabel::occupied);
    if (!east_of_fin_seen) {
      for (std::int32_t n = 15; n <= 19; ++n) {
        for (std::int32_t e = 22 + (19 - n) + 1; e <= 35; ++e) paint(g_grid, CellCoord{n, e}, CellLabel::unseen);
      }
    }
  };
  paintFin(true);
  const NormalResult with_far = estimateSurfaceNormal(g_grid, CellCoord{20, 20});
  paintFin(false);
  const NormalResult without_far = estimateSurfaceNormal(g_grid, CellCoord{20, 20});
  REQUIRE(with_far.status == NormalStatus::ok);
  REQUIRE(without_far.status == NormalStatus::ok);
  CHECK(with_far.empty_cells == without_far.empty_cells);
  CHECK(with_far.normal_ne.x() == Approx(without_far.normal_ne.x()));
  CHECK(with_far.normal_ne.y() == Approx(without_far.normal_ne.y()));
}

TEST_CASE("VIEW-N07 normal estimation does not allocate", "[view][normal][alloc][VIEW-N07][VIEW-19]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
  paintHalfPlaneWall(g_grid, Vec2f(10.0f, 10.0f), headingVector(degToRad(30.0f)), 1.0f);
  NormalResult r;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (std::int32_t e = 5; e < 35; ++e) r = estimateSurfaceNormal(g_grid, CellCoord{19, e});
  });
  (void)r;
}
