#include <catch2/catch.hpp>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>

#include "firmware/core/plan/rrt_star.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/plan/plan_test_maps.hpp"

using uvp::CellCoord;
using uvp::CellLabel;
using uvp::Grid;
using uvp::Path;
using uvp::RiskMap;
using uvp::RiskMapError;
using uvp::RiskParams;
using uvp::RrtParams;
using uvp::RrtSlice;
using uvp::RrtStar;
using uvp::RrtStatus;
using uvp::Vec2f;
using uvp::test::fillRect;
using uvp::test::makeBox;

namespace {
Grid g_grid;  // static storage, as on the vehicle
RiskMap g_risk;
RrtStar g_rrt;
RrtStar g_rrt2;

const Vec2f kStart(-15.0f, 0.0f);
const Vec2f kGoal(15.0f, 0.0f);

// 40 m x 40 m box with a wall across the straight line from start to goal, open at the west end.
void wallWorld() {
  REQUIRE(makeBox(g_grid, Vec2f(-20, -20), Vec2f(40, 40), 0.5f));
  fillRect(g_grid, Vec2f(-0.5f, -12.0f), Vec2f(0.5f, 20.0f), CellLabel::occupied);
  fillRect(g_grid, Vec2f(6.0f, -20.0f), Vec2f(8.0f, -14.0f), CellLabel::viewed);
  RiskParams p;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
}

void requireValidPath(const RiskMap& map, const Path& path, const Vec2f& start, const Vec2f& goal) {
  REQUIRE(path.points_ne.size() >= 2);
  REQUIRE((path.points_ne[0] - start).norm() < 1e-5f);
  REQUIRE((path.points_ne.back() - goal).norm() <= 0.011f);
  float cost = 0.0f;
  for (std::size_t i = 1; i < path.points_ne.size(); ++i) {
    REQUIRE(map.motionValid(path.points_ne[i - 1], path.points_ne[i]));
    cost += map.edgeCost(path.points_ne[i - 1], path.points_ne[i]);  // in the direction flown
  }
  REQUIRE(path.cost == Approx(cost).epsilon(1e-4));
}

bool samePath(const Path& a, const Path& b) {
  if (a.points_ne.size() != b.points_ne.size() || a.cost != b.cost) return false;
  for (std::size_t i = 0; i < a.points_ne.size(); ++i) {
    if (a.points_ne[i] != b.points_ne[i]) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("PLAN-10 RRT* finds a valid path around a wall, cost = risk integral", "[plan][rrt][PLAN-10]") {
  wallWorld();
  REQUIRE(g_rrt.setParams(RrtParams{}) == RrtStatus::ok);
  REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 1u) == RrtStatus::ok);
  const RrtSlice s = g_rrt.iterate(g_risk, 3000);
  REQUIRE(s.status == RrtStatus::ok);
  REQUIRE(s.iterations == 3000u);
  REQUIRE(g_rrt.hasSolution());
  requireValidPath(g_risk, g_rrt.bestPath(), kStart, kGoal);
  // Must go around the west end of the wall (east < -12): longer than the straight line.
  REQUIRE(g_rrt.bestPath().lengthM() > 30.0f);
  REQUIRE(g_rrt.bestCost() >= g_rrt.bestPath().lengthM());
  REQUIRE(g_rrt.invariantsHold(g_risk));
}

TEST_CASE("PLAN-11 planning does not allocate", "[plan][rrt][PLAN-11][alloc]") {
  wallWorld();
  bool kept = false;
  UVP_REQUIRE_NO_ALLOCATIONS({
    REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 5u) == RrtStatus::ok);
    for (int slice = 0; slice < 20; ++slice) (void)g_rrt.iterate(g_risk, 100);
    REQUIRE(g_rrt.revalidate(g_risk, kept) == RrtStatus::ok);
    (void)g_rrt.iterate(g_risk, 200);
  });
  REQUIRE(kept);
  REQUIRE(g_rrt.hasSolution());
}

TEST_CASE("PLAN-12 planning is deterministic per seed", "[plan][rrt][PLAN-12]") {
  wallWorld();
  g_rrt.forgetSolution();
  g_rrt2.forgetSolution();
  REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 42u) == RrtStatus::ok);
  REQUIRE(g_rrt2.start(g_risk, kStart, kGoal, 42u) == RrtStatus::ok);
  for (int i = 0; i < 10; ++i) {
    (void)g_rrt.iterate(g_risk, 150);
    (void)g_rrt2.iterate(g_risk, 150);
  }
  REQUIRE(g_rrt.nodeCount() == g_rrt2.nodeCount());
  REQUIRE(g_rrt.hasSolution());
  REQUIRE(samePath(g_rrt.bestPath(), g_rrt2.bestPath()));
  // Another seed grows another tree.
  g_rrt2.forgetSolution();
  REQUIRE(g_rrt2.start(g_risk, kStart, kGoal, 43u) == RrtStatus::ok);
  for (int i = 0; i < 10; ++i) (void)g_rrt2.iterate(g_risk, 150);
  REQUIRE_FALSE(samePath(g_rrt.bestPath(), g_rrt2.bestPath()));
}

TEST_CASE("PLAN-13 re-planning on an unchanged map never returns a costlier path", "[plan][rrt][PLAN-13]") {
  wallWorld();
  g_rrt.forgetSolution();
  REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 7u) == RrtStatus::ok);
  (void)g_rrt.iterate(g_risk, 600);
  REQUIRE(g_rrt.hasSolution());
  float previous = g_rrt.bestCost();
  bool improved_once = false;
  // The re-seeded path's cost is re-summed segment by segment, so the same path may differ from
  // the stored cost in the last float bit: "not costlier" allows that rounding, nothing more.
  auto notCostlier = [](float now, float before) { return now <= before * (1.0f + 1.0e-6f); };
  for (std::uint32_t seed = 100; seed < 112; ++seed) {
    REQUIRE(g_rrt.start(g_risk, kStart, kGoal, seed) == RrtStatus::ok);
    REQUIRE(g_rrt.hasSolution());                  // seeded with the last best path at once
    REQUIRE(notCostlier(g_rrt.bestCost(), previous));
    (void)g_rrt.iterate(g_risk, 400);
    REQUIRE(notCostlier(g_rrt.bestCost(), previous));
    requireValidPath(g_risk, g_rrt.bestPath(), kStart, kGoal);
    improved_once = improved_once || g_rrt.bestCost() < previous;
    previous = g_rrt.bestCost();
  }
  REQUIRE(improved_once);
  // A re-plan from a point further along the old path joins it.
  const Vec2f moved = g_rrt.bestPath().points_ne[1];
  REQUIRE(g_rrt.start(g_risk, moved, kGoal, 999u) == RrtStatus::ok);
  REQUIRE(g_rrt.hasSolution());
  REQUIRE(g_rrt.bestCost() < previous);
  requireValidPath(g_risk, g_rrt.bestPath(), moved, kGoal);
}

TEST_CASE("PLAN-14 a full pool stops growth and keeps the best path", "[plan][rrt][PLAN-14][alloc]") {
  wallWorld();
  RrtParams p;
  p.steer_range_m = 3.0f;
  REQUIRE(g_rrt.setParams(p) == RrtStatus::ok);
  g_rrt.forgetSolution();
  REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 11u) == RrtStatus::ok);
  RrtSlice s;
  int slices = 0;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (; slices < 200 && s.status != RrtStatus::pool_full; ++slices) s = g_rrt.iterate(g_risk, 500);
  });
  REQUIRE(s.status == RrtStatus::pool_full);
  REQUIRE(g_rrt.poolFull());
  REQUIRE(g_rrt.nodeCount() == RrtStar::kCapacity);
  REQUIRE(g_rrt.hasSolution());
  const Path kept = g_rrt.bestPath();
  RrtSlice after;
  UVP_REQUIRE_NO_ALLOCATIONS({ after = g_rrt.iterate(g_risk, 1000); });
  REQUIRE(after.status == RrtStatus::pool_full);
  REQUIRE(after.iterations == 0u);
  REQUIRE(after.nodes_added == 0u);
  REQUIRE(samePath(kept, g_rrt.bestPath()));
  requireValidPath(g_risk, g_rrt.bestPath(), kStart, kGoal);
  REQUIRE(g_rrt.invariantsHold(g_risk));
  REQUIRE(g_rrt.setParams(RrtParams{}) == RrtStatus::ok);
}

TEST_CASE("PLAN-15 a map change re-validates: a blocked path is dropped and re-planned", "[plan][rrt][PLAN-15]") {
  wallWorld();
  g_rrt.forgetSolution();
  REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 3u) == RrtStatus::ok);
  (void)g_rrt.iterate(g_risk, 2000);
  REQUIRE(g_rrt.hasSolution());
  // A change far from the path: kept.
  g_grid.setLabel(CellCoord{75, 75}, CellLabel::occupied);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  REQUIRE(g_rrt.iterate(g_risk, 10).status == RrtStatus::map_changed);
  bool kept = false;
  REQUIRE(g_rrt.revalidate(g_risk, kept) == RrtStatus::ok);
  REQUIRE(kept);
  REQUIRE(g_rrt.hasSolution());
  // Close the west gap: the path around the west end is blocked; the east is opened instead.
  fillRect(g_grid, Vec2f(-0.5f, -20.0f), Vec2f(0.5f, -11.0f), CellLabel::occupied);
  fillRect(g_grid, Vec2f(-0.5f, 12.0f), Vec2f(0.5f, 20.0f), CellLabel::empty);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  REQUIRE(g_rrt.revalidate(g_risk, kept) == RrtStatus::ok);
  REQUIRE_FALSE(kept);
  REQUIRE_FALSE(g_rrt.hasSolution());
  (void)g_rrt.iterate(g_risk, 3000);
  REQUIRE(g_rrt.hasSolution());
  requireValidPath(g_risk, g_rrt.bestPath(), kStart, kGoal);
  bool east = false;
  for (const Vec2f& q : g_rrt.bestPath().points_ne) east = east || q.y() > 11.0f;
  REQUIRE(east);
}

TEST_CASE("PLAN-16 no plan through a diagonal gap", "[plan][rrt][PLAN-16][PLAN-04]") {
  // A staircase of cells touching only at corners splits the box in two.
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(10, 10), 0.5f));
  for (std::int32_t i = 0; i < 20; ++i) g_grid.setLabel(CellCoord{i, i}, CellLabel::occupied);
  RiskParams rp;
  rp.vehicle_radius_m = 0.0f;
  REQUIRE(g_risk.setParams(rp) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  g_rrt.forgetSolution();
  REQUIRE(g_rrt.start(g_risk, Vec2f(8.0f, 2.0f), Vec2f(2.0f, 8.0f), 9u) == RrtStatus::ok);
  (void)g_rrt.iterate(g_risk, 4000);
  REQUIRE_FALSE(g_rrt.hasSolution());
  REQUIRE(g_rrt.invariantsHold(g_risk));
  REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
}

TEST_CASE("PLAN-26 a start or goal at the very edge of validity is refused, not planned from forever",
          "[plan][rrt][PLAN-26]") {
  // One obstacle square [5, 5.5] x [5, 5.5] and a vehicle radius of 0.75 m (every figure exact
  // in binary). A point 0.75 m + 2^-15 m east of the square is a valid state (no square within
  // the closed disc) but lies within motionValid's rounding margin (0.1 mm): no motion leaves
  // it, not even one straight away from the square.
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(10, 10), 0.5f));
  g_grid.setLabel(CellCoord{10, 10}, CellLabel::occupied);
  RiskParams p;
  p.vehicle_radius_m = 0.75f;
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
  const Vec2f edge(5.25f, 6.25f + 3.0517578125e-5f);
  const Vec2f clear(5.25f, 6.25f + 2.0e-3f);  // 2 mm out: beyond the margin
  const Vec2f goal(5.25f, 9.0f);
  REQUIRE(g_risk.stateValid(edge));
  REQUIRE_FALSE(g_risk.motionValid(edge, edge + Vec2f(0.0f, 1.0f)));
  CHECK_FALSE(g_risk.endpointValid(edge));
  CHECK(g_risk.endpointValid(clear));
  CHECK(g_risk.motionValid(clear, clear + Vec2f(0.0f, 1.0f)));
  // The planner refuses the edge as a start and as a goal at once (before PLAN-26 it accepted
  // the start and ran its iterations with one node); a start 2 mm out plans.
  static RrtStar edge_rrt;
  REQUIRE(edge_rrt.start(g_risk, edge, goal, 3u) == RrtStatus::start_invalid);
  REQUIRE(edge_rrt.start(g_risk, goal, edge, 3u) == RrtStatus::goal_invalid);
  REQUIRE(edge_rrt.start(g_risk, clear, goal, 3u) == RrtStatus::ok);
  (void)edge_rrt.iterate(g_risk, 500);
  REQUIRE(edge_rrt.hasSolution());
  REQUIRE(edge_rrt.nodeCount() > 1);
  REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
}

TEST_CASE("PLAN-17 bad requests get defined answers", "[plan][rrt][PLAN-17]") {
  static RrtStar fresh;
  wallWorld();
  REQUIRE(fresh.iterate(g_risk, 10).status == RrtStatus::not_started);
  bool kept = true;
  REQUIRE(fresh.revalidate(g_risk, kept) == RrtStatus::not_started);
  REQUIRE(fresh.start(g_risk, Vec2f(0.0f, 0.0f), kGoal, 1u) == RrtStatus::start_invalid);
  REQUIRE(fresh.start(g_risk, kStart, Vec2f(0.0f, 5.0f), 1u) == RrtStatus::goal_invalid);
  REQUIRE(fresh.start(g_risk, Vec2f(std::nanf(""), 0.0f), kGoal, 1u) == RrtStatus::bad_input);
  REQUIRE(fresh.start(g_risk, Vec2f(50.0f, 0.0f), kGoal, 1u) == RrtStatus::start_invalid);
  RrtParams p;
  p.rewire_factor = 2.0f;  // k would exceed kMaxNeighbours at full pool
  REQUIRE(fresh.setParams(p) == RrtStatus::bad_params);
  p = RrtParams{};
  p.steer_range_m = 0.0f;
  REQUIRE(fresh.setParams(p) == RrtStatus::bad_params);
  REQUIRE_FALSE(fresh.hasSolution());
  REQUIRE(std::isinf(fresh.bestCost()));
  REQUIRE(std::string(uvp::describe(RrtStatus::pool_full)).find("full") != std::string::npos);
}

namespace {
// Grows the pruned planner (g_rrt) and the reference mode that evaluates every neighbour exactly
// (g_rrt2) on g_risk from the same seeds, 15 slices of 100 iterations, and requires the same
// choices with far fewer exact integrals. Identical decisions except where two parents tie
// exactly in float (the heap order then picks one), which can happen with collinear risk-free
// edges: the trees stay equivalent. With `check_costs`, also every slice's tree invariants (each
// node's cost is its parent's plus map.edgeCost parent -> node) and both best paths.
void requirePruningMakesReferenceChoices(std::initializer_list<std::uint32_t> seeds, bool check_costs) {
  RrtParams pruned;
  RrtParams full;
  full.bound_pruning = false;
  for (std::uint32_t seed : seeds) {
    CAPTURE(seed);
    REQUIRE(g_rrt.setParams(pruned) == RrtStatus::ok);
    REQUIRE(g_rrt2.setParams(full) == RrtStatus::ok);
    g_rrt.forgetSolution();
    g_rrt2.forgetSolution();
    REQUIRE(g_rrt.start(g_risk, kStart, kGoal, seed) == RrtStatus::ok);
    REQUIRE(g_rrt2.start(g_risk, kStart, kGoal, seed) == RrtStatus::ok);
    for (int i = 0; i < 15; ++i) {
      (void)g_rrt.iterate(g_risk, 100);
      (void)g_rrt2.iterate(g_risk, 100);
      if (check_costs) {
        REQUIRE(g_rrt.invariantsHold(g_risk));
        REQUIRE(g_rrt2.invariantsHold(g_risk));
      }
    }
    if (check_costs) {
      REQUIRE(g_rrt.hasSolution());
      requireValidPath(g_risk, g_rrt.bestPath(), kStart, kGoal);
      requireValidPath(g_risk, g_rrt2.bestPath(), kStart, kGoal);
      REQUIRE(g_rrt.stats().parent_fallbacks == 0);
    }
    REQUIRE(g_rrt.nodeCount() == g_rrt2.nodeCount());
    const double ra = static_cast<double>(g_rrt.stats().rewires);
    const double rb = static_cast<double>(g_rrt2.stats().rewires);
    REQUIRE(ra == Approx(rb).epsilon(0.02));
    REQUIRE(g_rrt.bestCost() == Approx(g_rrt2.bestCost()).epsilon(0.01));
    CAPTURE(g_rrt.stats().cost_evaluations, g_rrt2.stats().cost_evaluations);
    REQUIRE(g_rrt.stats().cost_evaluations * 3 < g_rrt2.stats().cost_evaluations);
  }
}
}  // namespace

TEST_CASE("PLAN-18 bound pruning makes the same choices as evaluating every neighbour", "[plan][rrt][PLAN-18]") {
  wallWorld();
  requirePruningMakesReferenceChoices({21u, 22u, 23u}, false);
  REQUIRE(g_rrt.setParams(RrtParams{}) == RrtStatus::ok);
  REQUIRE(g_rrt2.setParams(RrtParams{}) == RrtStatus::ok);
}

TEST_CASE("PLAN-24 with the camera term: directed edge costs in the tree and the path, the reference's choices",
          "[plan][rrt][PLAN-24]") {
  wallWorld();
  RiskParams p;
  p.camera_weight = 1.0f;
  p.camera_axis_rad = uvp::degToRad(90.0f);
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  REQUIRE(g_risk.cameraAware());
  // Not a symmetric cost here: beside the wall (north 0), flying west looks onto it.
  const Vec2f beside_west(-2.0f, -10.0f), beside_east(-2.0f, 10.0f);
  REQUIRE(g_risk.edgeCost(beside_east, beside_west) > g_risk.edgeCost(beside_west, beside_east) + 10.0f);
  // The bounds of the risk integral stay bounds of the edge cost (the term is never negative):
  // pruning makes the reference mode's choices; tree and path costs are the directed ones.
  requirePruningMakesReferenceChoices({31u, 32u, 33u}, true);
  // The shortcut's bounded test answers as the exact directed cost does (PLAN-22 with the term).
  const std::size_t n = g_rrt.nodeCount();
  for (std::size_t a = 1; a < n; a += 97) {
    const std::size_t b = (a * 31u) % n;
    const float exact = g_risk.edgeCost(g_rrt.nodePosition(a), g_rrt.nodePosition(b));
    for (float limit : {exact, std::nextafter(exact, 0.0f), 1.01f * exact, 0.99f * exact}) {
      INFO("nodes " << a << ", " << b << ", exact " << exact << ", limit " << limit);
      REQUIRE(g_rrt.costBelowExact(g_risk, a, b, limit));
    }
  }
  REQUIRE(g_rrt.setParams(RrtParams{}) == RrtStatus::ok);
  REQUIRE(g_rrt2.setParams(RrtParams{}) == RrtStatus::ok);
  REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
}

TEST_CASE("PLAN-22 the shortcut's bounded cost test answers as the exact cost does",
          "[plan][rrt][PLAN-22]") {
  // costBelow settles a shortcut candidate by the first bound that reaches the run's cost and
  // integrates the rest: its answer must be the exact one, and its cost segmentCost's own, at
  // limits just below, at and just above the exact cost and far from it, on segments that
  // cross the walls (every bound level gets to decide some).
  wallWorld();
  REQUIRE(g_rrt.setParams(RrtParams{}) == RrtStatus::ok);
  g_rrt.forgetSolution();
  REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 9u) == RrtStatus::ok);
  for (int i = 0; i < 20; ++i) (void)g_rrt.iterate(g_risk, 100);
  const std::size_t n = g_rrt.nodeCount();
  REQUIRE(n > 1000);
  std::uint32_t lcg = 777u;
  auto pick = [&lcg, n]() {
    lcg = lcg * 1664525u + 1013904223u;
    return static_cast<std::size_t>(lcg >> 8) % n;
  };
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t a = pick(), b = pick();
    const float exact = g_risk.segmentCost(g_rrt.nodePosition(a), g_rrt.nodePosition(b));
    const float length = (g_rrt.nodePosition(b) - g_rrt.nodePosition(a)).norm();
    const float limits[] = {exact, std::nextafter(exact, 0.0f),
                            std::nextafter(exact, std::numeric_limits<float>::infinity()),
                            0.999f * exact, 1.001f * exact, 0.9f * exact, 1.5f * exact, length,
                            0.5f * (length + exact)};
    for (float limit : limits) {
      INFO("nodes " << a << ", " << b << ", exact " << exact << ", limit " << limit);
      REQUIRE(g_rrt.costBelowExact(g_risk, a, b, limit));
      ++checked;
    }
  }
  REQUIRE(checked == 3600);
  REQUIRE_FALSE(g_rrt.costBelowExact(g_risk, n, 0, 1.0f));  // index out of range
}

TEST_CASE("PLAN-21 the k-nearest search returns exactly the k nearest nodes", "[plan][rrt][PLAN-21]") {
  // The search reads the bucket-sorted nodes plus the unsorted newest ones, within a radius
  // learnt from the last query: slices of odd lengths leave the tail at every length, and the
  // queries jump between far points so the learnt radius is often too small or too large.
  wallWorld();
  REQUIRE(g_rrt.setParams(RrtParams{}) == RrtStatus::ok);
  g_rrt.forgetSolution();
  REQUIRE(g_rrt.start(g_risk, kStart, kGoal, 5u) == RrtStatus::ok);
  std::uint32_t lcg = 12345u;
  auto coord = [&lcg]() {
    lcg = lcg * 1664525u + 1013904223u;
    return -25.0f + 50.0f * static_cast<float>(lcg >> 8) / 16777216.0f;  // also outside the box
  };
  const std::size_t ks[] = {1, 7, 36, 287, RrtStar::kMaxNeighbours};
  int checked = 0;
  for (int slice = 0; slice < 400 && !g_rrt.poolFull(); ++slice) {
    (void)g_rrt.iterate(g_risk, static_cast<std::uint32_t>(1 + (slice * 37) % 113));
    for (int j = 0; j < 3; ++j) {
      const Vec2f q(coord(), coord());
      const std::size_t k = ks[(slice + j) % 5];
      INFO("slice " << slice << ", nodes " << g_rrt.nodeCount() << ", k " << k << ", q " << q.x()
                    << "," << q.y());
      REQUIRE(g_rrt.nearestKExact(q, k));
      ++checked;
    }
  }
  CHECK(g_rrt.nodeCount() > 3000);
  // A query on a node itself and one far outside the box.
  REQUIRE(g_rrt.nearestKExact(kStart, 36));
  REQUIRE(g_rrt.nearestKExact(Vec2f(1000.0f, -1000.0f), 287));
  REQUIRE(!g_rrt.nearestKExact(kStart, 0));
  REQUIRE(!g_rrt.nearestKExact(kStart, RrtStar::kMaxNeighbours + 1));
  CHECK(checked > 300);
}

TEST_CASE("PLAN-23 every parent choice ends at an exact least key, never at the fallback",
          "[plan][rrt][PLAN-23]") {
  // A refinement asked to stop below the bound it already has made no progress: on a tie the
  // same heap top came back until the pop guard ran out, and the nearest node became the parent
  // (37 times in the 40 uvp-plancheck problems). Many seeds on two maps, thousands of choices.
  std::uint64_t choices = 0;
  for (int world = 0; world < 2; ++world) {
    if (world == 0) {
      wallWorld();
    } else {  // a field of small blocks: many near-equal keys among risky neighbours
      REQUIRE(makeBox(g_grid, Vec2f(-20, -20), Vec2f(40, 40), 0.5f));
      for (int bn = -3; bn <= 3; ++bn) {
        for (int be = -3; be <= 3; ++be) {
          if ((bn + be) % 2 != 0) continue;
          const Vec2f c(5.0f * static_cast<float>(bn), 5.0f * static_cast<float>(be));
          fillRect(g_grid, c - Vec2f(0.75f, 0.75f), c + Vec2f(0.75f, 0.75f), CellLabel::occupied);
        }
      }
      REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
      REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
    }
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
      REQUIRE(g_rrt.setParams(RrtParams{}) == RrtStatus::ok);
      g_rrt.forgetSolution();
      const Vec2f start = world == 0 ? kStart : Vec2f(-17.5f, -17.5f);
      const Vec2f goal = world == 0 ? kGoal : Vec2f(17.5f, 17.5f);
      REQUIRE(g_rrt.start(g_risk, start, goal, seed) == RrtStatus::ok);
      for (int i = 0; i < 20; ++i) (void)g_rrt.iterate(g_risk, 100);
      choices += g_rrt.nodeCount();
      CAPTURE(world, seed, g_rrt.nodeCount());
      REQUIRE(g_rrt.stats().parent_fallbacks == 0);
    }
  }
  REQUIRE(choices > 20000);
}
