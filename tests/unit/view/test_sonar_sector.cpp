#include <catch2/catch.hpp>

#include <cmath>

#include "firmware/core/view/sonar_sector.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/view/synthetic_maps.hpp"

using namespace uvp;
using namespace uvp::test;

namespace {
Grid g_grid;

// 60 m box, all seen water, vehicle at the centre (30, 30) heading north.
void paintOpenWater() {
  REQUIRE(makeBox(g_grid, 60.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
}

// Paints a small occplane patch centred at the given bearing (from north) and range.
void patchAt(float bearing_deg, float range_m, const Vec2f& from = Vec2f(30, 30)) {
  const Vec2f c = from + range_m * headingVector(degToRad(bearing_deg));
  const CellCoord k = g_grid.geometry().cellOf(c);
  paintRect(g_grid, k.north - 1, k.east - 1, k.north + 1, k.east + 1, CellLabel::occplane);
}
}  // namespace

TEST_CASE("VIEW-S01 the sweep is centred on the work that needs scanning",
          "[view][sector][VIEW-S01][VIEW-18]") {
  const float bearings[] = {0.0f, 30.0f, -25.0f, 45.0f, -50.0f};
  for (const float b : bearings) {
    paintOpenWater();
    patchAt(b, 10.0f);
    const SectorChoice s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, SectorParams{});
    INFO("work at " << b << " deg");
    REQUIRE(s.status == SectorStatus::ok);
    CHECK(s.covered);
    CHECK(radToDeg(s.centre_offset_rad) == Approx(b).margin(3.0f));
  }
  // Relative to the bow: the same patch seen by a vehicle heading east (90 deg) is at -60 + ...
  paintOpenWater();
  patchAt(120.0f, 10.0f);
  const SectorChoice s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), degToRad(90.0f)}, SectorParams{});
  CHECK(radToDeg(s.centre_offset_rad) == Approx(30.0f).margin(3.0f));
}

TEST_CASE("VIEW-S02 the centre is never more than 60 deg off the bow",
          "[view][sector][VIEW-S02][VIEW-18]") {
  struct Case { float bearing; float expected; };
  const Case cases[] = {{90.0f, 60.0f}, {-100.0f, -60.0f}, {150.0f, 60.0f}, {-170.0f, -60.0f}};
  for (const Case& c : cases) {
    paintOpenWater();
    patchAt(c.bearing, 12.0f);
    const SectorChoice s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, SectorParams{});
    INFO("work at " << c.bearing << " deg");
    REQUIRE(s.status == SectorStatus::ok);
    CHECK(radToDeg(s.centre_offset_rad) == Approx(c.expected).margin(0.01f));
    CHECK(std::fabs(s.centre_offset_rad) <= degToRad(60.0f) + 1e-6f);
  }
  // A narrower limit is honoured too.
  paintOpenWater();
  patchAt(50.0f, 10.0f);
  SectorParams p;
  p.max_offset_rad = degToRad(20.0f);
  CHECK(radToDeg(chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, p).centre_offset_rad) ==
        Approx(20.0f).margin(0.01f));
}

TEST_CASE("VIEW-S03 no work: straight ahead; out of range work does not count; focus wins",
          "[view][sector][VIEW-S03][VIEW-18][VIEW-19][VIEW-20]") {
  paintOpenWater();
  SectorChoice s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.3f}, SectorParams{});
  CHECK(s.status == SectorStatus::no_work);
  CHECK(s.centre_offset_rad == 0.0f);
  patchAt(40.0f, 25.0f);  // beyond the 20 m range
  s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, SectorParams{});
  CHECK(s.status == SectorStatus::no_work);
  // Work on both sides: more on the left wins...
  paintOpenWater();
  patchAt(-40.0f, 8.0f);
  patchAt(-40.0f, 10.0f);
  patchAt(40.0f, 9.0f);
  s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, SectorParams{});
  CHECK(s.centre_offset_rad < 0.0f);
  CHECK_FALSE(s.focused);
  // ...unless the focus (the structure being inspected) is on the right.
  const Vec2f focus = Vec2f(30, 30) + 9.0f * headingVector(degToRad(40.0f));
  SectorParams p;
  p.focus_radius_m = 3.0f;
  s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, p, &focus);
  CHECK(s.focused);
  CHECK(radToDeg(s.centre_offset_rad) == Approx(40.0f).margin(3.0f));
  // A focus with nothing to scan near it falls back to all the work in range.
  const Vec2f empty_focus(50.0f, 50.0f);
  s = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, p, &empty_focus);
  CHECK_FALSE(s.focused);
  CHECK(s.centre_offset_rad < 0.0f);
  // Bad input is a status, with the sweep on the bow.
  const Pose2 nan_pose{Vec2f(std::nanf(""), 0.0f), 0.0f};
  CHECK(chooseSonarSector(g_grid, nan_pose, SectorParams{}).status == SectorStatus::bad_input);
  SectorParams bad;
  bad.max_range_m = -1.0f;
  CHECK(chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, bad).status == SectorStatus::bad_input);
  SectorChoice a;
  UVP_REQUIRE_NO_ALLOCATIONS({ a = chooseSonarSector(g_grid, Pose2{Vec2f(30, 30), 0.0f}, SectorParams{}); });
  CHECK(a.status == SectorStatus::ok);
}
