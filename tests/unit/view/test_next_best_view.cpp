#include <catch2/catch.hpp>

#include <cmath>

#include "firmware/core/view/next_best_view.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/view/synthetic_maps.hpp"

using namespace uvp;
using namespace uvp::test;

namespace {
Grid g_grid;
ObjectMap g_objects;

Viewpoint makeVp(float n, float e, float heading_deg, std::uint16_t structure,
                 CellCoord anchor = CellCoord{0, 0},
                 ViewpointKind kind = ViewpointKind::camera) {
  Viewpoint v;
  v.position_ne = Vec2f(n, e);
  v.heading_rad = degToRad(heading_deg);
  v.structure = structure;
  v.anchor = anchor;
  v.target = anchor;
  v.kind = kind;
  return v;
}

// Two structures in a 40 m box: A (cells 10..13 x 10..13) and B (cells 60..63 x 60..63).
void paintTwoStructures() {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 10, 10, 13, 13, CellLabel::occupied);
  paintRect(g_grid, 60, 60, 63, 63, CellLabel::occupied);
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  REQUIRE(g_objects.structures().size() == 2);
}
constexpr CellCoord kCellA{10, 10};
constexpr CellCoord kCellB{60, 60};
}  // namespace

TEST_CASE("VIEW-B01 Eq. 3: distance plus D times bearing and heading penalties",
          "[view][nbv][VIEW-B01][VIEW-14]") {
  const Pose2 pose{Vec2f(0.0f, 0.0f), 0.0f};
  const float D = 5.0f;
  // Ahead, aligned: distance only.
  CHECK(viewpointCost(pose, makeVp(10, 0, 0, 0), D) == Approx(10.0f));
  // Behind (bearing pi), aligned: + D.
  CHECK(viewpointCost(pose, makeVp(-10, 0, 0, 0), D) == Approx(15.0f));
  // Ahead but facing back: + D.
  CHECK(viewpointCost(pose, makeVp(10, 0, 180, 0), D) == Approx(15.0f));
  // To the right (east), heading east: bearing pi/2 and heading pi/2: + D.
  CHECK(viewpointCost(pose, makeVp(0, 10, 90, 0), D) == Approx(15.0f));
  // Left and right are symmetric.
  CHECK(viewpointCost(pose, makeVp(0, -10, -90, 0), D) == Approx(15.0f));
  // The bearing is taken in the vehicle's frame: a vehicle heading east sees (0, 10) ahead.
  const Pose2 east{Vec2f(0.0f, 0.0f), degToRad(90.0f)};
  CHECK(viewpointCost(east, makeVp(0, 10, 90, 0), D) == Approx(10.0f));
  // Standing on it: no bearing term.
  CHECK(viewpointCost(pose, makeVp(0, 0, 90, 0), D) == Approx(2.5f));
}

TEST_CASE("VIEW-B02 a viewpoint ahead is preferred over a nearer one behind",
          "[view][nbv][VIEW-B02][VIEW-14]") {
  paintTwoStructures();
  ViewpointSet set;
  set.push_back(makeVp(-4, 0, 0, 0, kCellA));  // 4 m behind: 4 + 5 = 9
  set.push_back(makeVp(6, 0, 0, 0, kCellA));   // 6 m ahead: 6
  NextBestView nbv;
  const NbvResult r = nbv.select(Pose2{Vec2f(0, 0), 0.0f}, set, g_objects);
  REQUIRE(r.status == NbvStatus::chosen);
  CHECK(r.index == 1);
  CHECK(r.cost == Approx(6.0f));
  CHECK_FALSE(r.kept);
}

TEST_CASE("VIEW-B03 the chosen viewpoint is kept until reached or invalidated (no flicker)",
          "[view][nbv][VIEW-B03][VIEW-15]") {
  paintTwoStructures();
  ViewpointSet set;
  set.push_back(makeVp(10, -1, 0, 0, kCellA));
  set.push_back(makeVp(10, 1.2f, 0, 0, kCellA));
  NextBestView nbv;
  NbvResult r = nbv.select(Pose2{Vec2f(0, 0), 0.0f}, set, g_objects);
  REQUIRE(r.status == NbvStatus::chosen);
  REQUIRE(r.index == 0);  // 1 m off the bow beats 1.2 m
  // The vehicle drifts east: viewpoint 1 is now cheaper, yet the choice stays.
  const Pose2 drifted{Vec2f(1.0f, 1.0f), 0.05f};
  REQUIRE(viewpointCost(drifted, set[1], 5.0f) < viewpointCost(drifted, set[0], 5.0f));
  for (int cycle = 0; cycle < 5; ++cycle) {
    r = nbv.select(drifted, set, g_objects);
    REQUIRE(r.status == NbvStatus::chosen);
    CHECK(r.index == 0);
    CHECK(r.kept);
  }
  // The set is regenerated in another order, and the viewpoint moved by one cell: still kept.
  ViewpointSet regenerated;
  regenerated.push_back(set[1]);
  regenerated.push_back(makeVp(10.5f, -1, 5, 0, kCellA));
  r = nbv.select(drifted, regenerated, g_objects);
  CHECK(r.index == 1);
  CHECK(r.kept);
  CHECK(r.viewpoint.position_ne.x() == Approx(10.5f));
  // Invalidated (gone from the set): the other one is chosen.
  ViewpointSet without;
  without.push_back(set[1]);
  r = nbv.select(drifted, without, g_objects);
  CHECK(r.index == 0);
  CHECK_FALSE(r.kept);
  CHECK(r.viewpoint.position_ne.y() == Approx(1.2f));
  // Reached: the next select chooses afresh and a reached viewpoint is not chosen again.
  nbv.markReached(nbv.current());
  CHECK_FALSE(nbv.hasChoice());
  r = nbv.select(drifted, set, g_objects);
  REQUIRE(r.status == NbvStatus::chosen);
  CHECK(r.index == 0);  // the one at east -1: the one at 1.2 is now visited
  nbv.markUnreachable();  // no path to it: remembered like a reached one
  CHECK(nbv.unreachableCount() == 1);
  CHECK(nbv.select(drifted, set, g_objects).status == NbvStatus::complete);
  CHECK(nbv.visitedCount() == 2);
  nbv.reset();
  CHECK(nbv.select(drifted, set, g_objects).status == NbvStatus::chosen);
}

TEST_CASE("VIEW-B04 the structure being inspected is finished before moving to the nearest other",
          "[view][nbv][VIEW-B04][VIEW-16]") {
  paintTwoStructures();
  const std::uint16_t a = g_objects.structureOf(kCellA);
  const std::uint16_t b = g_objects.structureOf(kCellB);
  ViewpointSet set;
  set.push_back(makeVp(3, 3, 0, a, kCellA));     // 0: on A, near the start
  set.push_back(makeVp(3, 12, 0, a, kCellA));    // 1: on A, far along it
  set.push_back(makeVp(8, 6, 0, b, kCellB));     // 2: on B, closer than 1 to where 0 is
  NextBestView nbv;
  NbvResult r = nbv.select(Pose2{Vec2f(0, 0), 0.0f}, set, g_objects);
  REQUIRE(r.index == 0);
  nbv.markReached(nbv.current());
  // At viewpoint 0, B's viewpoint (5.8 m) is cheaper than A's other one (9 m + turn), but A is
  // finished first.
  const Pose2 at0{Vec2f(3, 3), 0.0f};
  REQUIRE(viewpointCost(at0, set[2], 5.0f) < viewpointCost(at0, set[1], 5.0f));
  r = nbv.select(at0, set, g_objects);
  CHECK(r.index == 1);
  CHECK_FALSE(r.switched_structure);
  nbv.markReached(nbv.current());
  // A has nothing left: move on to B.
  r = nbv.select(Pose2{Vec2f(3, 12), 0.0f}, set, g_objects);
  CHECK(r.index == 2);
  CHECK(r.switched_structure);
  nbv.markReached(nbv.current());
  CHECK(nbv.select(Pose2{Vec2f(8, 6), 0.0f}, set, g_objects).status == NbvStatus::complete);
}

TEST_CASE("VIEW-B05 the nearest structure with work is chosen, then its cheapest viewpoint",
          "[view][nbv][VIEW-B05][VIEW-16]") {
  paintTwoStructures();
  const std::uint16_t a = g_objects.structureOf(kCellA);
  const std::uint16_t b = g_objects.structureOf(kCellB);
  ViewpointSet set;
  set.push_back(makeVp(20, 0, 180, a, kCellA));  // A: 20 m, facing back: 20 + 5 = 25
  set.push_back(makeVp(0, 30, 0, a, kCellA));    // A: 30 m, to the right
  set.push_back(makeVp(19.5f, 0, 0, b, kCellB));  // B: 19.5 m ahead, cheaper than A's 23 by Eq. 3
  set.push_back(makeVp(-18, 0, 0, a, kCellA));   // A: the nearest viewpoint of all (18 m)
  NextBestView nbv;
  const NbvResult r = nbv.select(Pose2{Vec2f(0, 0), 0.0f}, set, g_objects);
  REQUIRE(r.status == NbvStatus::chosen);
  // Nearest structure with work: A (18 m). Its cheapest: min(25, 30 + 5, 18 + 5) = index 3.
  CHECK(r.viewpoint.structure == a);
  CHECK(r.index == 3);
  CHECK(r.cost == Approx(23.0f));
}

TEST_CASE("VIEW-B06 the structure is followed across refreshes by its anchor cell",
          "[view][nbv][VIEW-B06][VIEW-16]") {
  paintTwoStructures();
  ViewpointSet set;
  set.push_back(makeVp(3, 3, 0, g_objects.structureOf(kCellA), kCellA));
  NextBestView nbv;
  REQUIRE(nbv.select(Pose2{Vec2f(0, 0), 0.0f}, set, g_objects).index == 0);
  nbv.markReached(nbv.current());
  // A new structure appears south-west of both in scan order: ids shift by one.
  paintRect(g_grid, 1, 1, 3, 3, CellLabel::occupied);
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  const std::uint16_t a = g_objects.structureOf(kCellA);
  const std::uint16_t b = g_objects.structureOf(kCellB);
  const std::uint16_t c = g_objects.structureOf(CellCoord{1, 1});
  REQUIRE(c == 0);
  REQUIRE(a == 1);
  set.clear();
  set.push_back(makeVp(1, 1, 0, c, CellCoord{1, 1}));  // C: nearest
  set.push_back(makeVp(9, 9, 0, a, kCellA));           // A: farther, but it is the current one
  set.push_back(makeVp(2, 2, 0, b, kCellB));
  const NbvResult r = nbv.select(Pose2{Vec2f(3, 3), 0.0f}, set, g_objects);
  CHECK(r.index == 1);
}

TEST_CASE("VIEW-B07 complete when nothing is left; parameters are checked",
          "[view][nbv][VIEW-B07][VIEW-17][VIEW-19][VIEW-20]") {
  paintTwoStructures();
  ViewpointSet empty;
  NextBestView nbv;
  CHECK(nbv.select(Pose2{}, empty, g_objects).status == NbvStatus::complete);
  NbvParams bad;
  bad.angle_weight_m = -1.0f;
  CHECK(nbv.configure(bad) == NbvParamsError::not_finite_or_negative);
  bad = NbvParams{};
  bad.match_heading_rad = 4.0f;
  CHECK(nbv.configure(bad) == NbvParamsError::not_finite_or_negative);
  CHECK(nbv.configure(NbvParams{}) == NbvParamsError::ok);
  // The visited ring forgets the oldest when full, and counts it.
  ViewpointSet one;
  for (std::size_t k = 0; k < config::kMaxVisitedViewpoints + 3; ++k) {
    one.clear();
    one.push_back(makeVp(static_cast<float>(3 * k), 0, 0, 0, kCellA));
    REQUIRE(nbv.select(Pose2{}, one, g_objects).status == NbvStatus::chosen);
    nbv.markReached(nbv.current());
  }
  CHECK(nbv.visitedCount() == config::kMaxVisitedViewpoints);
  CHECK(nbv.visitedOverflow() == 3);
  one.clear();
  one.push_back(makeVp(0, 0, 0, 0, kCellA));  // the very first, forgotten: chosen again
  CHECK(nbv.select(Pose2{}, one, g_objects).status == NbvStatus::chosen);
  nbv.reset();
  ViewpointSet many;
  for (int k = 0; k < 100; ++k) many.push_back(makeVp(static_cast<float>(k % 10), static_cast<float>(k / 10), 0, 0, kCellA));
  NbvResult r;
  UVP_REQUIRE_NO_ALLOCATIONS({ r = nbv.select(Pose2{}, many, g_objects); });
  CHECK(r.status == NbvStatus::chosen);
}
