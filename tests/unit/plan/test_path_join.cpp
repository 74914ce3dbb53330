// PLAN-19: joinPathFrom connects the vehicle's position to a planned path by a valid motion.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "firmware/core/plan/path_join.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/plan/plan_test_maps.hpp"

using uvp::CellLabel;
using uvp::Grid;
using uvp::JoinResult;
using uvp::Path;
using uvp::RiskMap;
using uvp::RiskMapError;
using uvp::RiskParams;
using uvp::Vec2f;
using uvp::test::fillRect;
using uvp::test::makeBox;

namespace {
Grid g_grid;  // static storage, as on the vehicle
RiskMap g_risk;

// 40 m x 40 m box; a wall north 10..20, east 10..12; a closed ring of rock around (30, 32).
void joinWorld() {
  REQUIRE(makeBox(g_grid, Vec2f(0, 0), Vec2f(40, 40), 0.5f));
  fillRect(g_grid, Vec2f(10.0f, 10.0f), Vec2f(20.0f, 12.0f), CellLabel::occupied);
  fillRect(g_grid, Vec2f(26.0f, 28.0f), Vec2f(34.0f, 28.5f), CellLabel::occupied);
  fillRect(g_grid, Vec2f(26.0f, 35.5f), Vec2f(34.0f, 36.0f), CellLabel::occupied);
  fillRect(g_grid, Vec2f(26.0f, 28.0f), Vec2f(26.5f, 36.0f), CellLabel::occupied);
  fillRect(g_grid, Vec2f(33.5f, 28.0f), Vec2f(34.0f, 36.0f), CellLabel::occupied);
  REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
  REQUIRE(g_risk.refresh(g_grid) == RiskMapError::ok);
}

// South of the wall, then north along its east side: valid on joinWorld().
Path southPath() {
  Path p;
  for (const Vec2f& q : {Vec2f(5.0f, 6.0f), Vec2f(5.0f, 20.0f), Vec2f(25.0f, 20.0f)}) {
    REQUIRE(p.points_ne.push_back(q));
  }
  for (std::size_t i = 1; i < p.points_ne.size(); ++i) {
    REQUIRE(g_risk.motionValid(p.points_ne[i - 1], p.points_ne[i]));
    p.cost += g_risk.edgeCost(p.points_ne[i - 1], p.points_ne[i]);
  }
  return p;
}

// Every segment valid, the stored cost the sum of edgeCost in the direction flown, the first point `from`.
void checkJoined(const Path& out, const Vec2f& from) {
  REQUIRE(out.points_ne.size() >= 2);
  CHECK((out.points_ne[0] - from).norm() == 0.0f);
  float sum = 0.0f;
  for (std::size_t i = 1; i < out.points_ne.size(); ++i) {
    CHECK(g_risk.motionValid(out.points_ne[i - 1], out.points_ne[i]));
    sum += g_risk.edgeCost(out.points_ne[i - 1], out.points_ne[i]);
  }
  CHECK(out.cost == Approx(sum).epsilon(1e-4));
}
}  // namespace

TEST_CASE("PLAN-19 a vehicle behind a wall joins the path at its start, not across the wall",
          "[plan][join][PLAN-19]") {
  joinWorld();
  const Path path = southPath();
  // West of the wall: the lines to the second and third waypoints cross it.
  const Vec2f from(15.0f, 6.0f);
  REQUIRE_FALSE(g_risk.motionValid(from, path.points_ne[1]));
  REQUIRE_FALSE(g_risk.motionValid(from, path.points_ne[2]));
  Path out;
  REQUIRE(uvp::joinPathFrom(g_risk, from, path, out) == JoinResult::joined);
  checkJoined(out, from);
  REQUIRE(out.points_ne.size() == 4);
  CHECK(out.points_ne[1] == path.points_ne[0]);
  CHECK(out.points_ne.back() == path.points_ne.back());
}

TEST_CASE("PLAN-19 a vehicle ahead on the route joins the cheapest reachable waypoint",
          "[plan][join][PLAN-19]") {
  joinWorld();
  const Path path = southPath();
  // Between the first two waypoints: going back to the first costs more than going on, and the
  // line to the last one crosses the wall's south-west corner.
  const Vec2f from(5.5f, 8.0f);
  REQUIRE_FALSE(g_risk.motionValid(from, path.points_ne[2]));
  Path out;
  REQUIRE(uvp::joinPathFrom(g_risk, from, path, out) == JoinResult::joined);
  checkJoined(out, from);
  REQUIRE(out.points_ne.size() == 3);
  CHECK(out.points_ne[1] == path.points_ne[1]);
  // The joined path is the cheapest of the valid joins.
  const float back_via_start = g_risk.segmentCost(from, path.points_ne[0]) + path.cost;
  CHECK(out.cost < back_via_start);
  // In place: out may be the path itself.
  Path same = path;
  REQUIRE(uvp::joinPathFrom(g_risk, from, same, same) == JoinResult::joined);
  CHECK(same.points_ne.size() == out.points_ne.size());
  CHECK(same.cost == out.cost);
}

TEST_CASE("PLAN-19 PLAN-24 with the camera term the join costs the legs in the direction flown",
          "[plan][join][PLAN-19][PLAN-24]") {
  joinWorld();
  RiskParams p;
  p.camera_weight = 1.0f;
  p.camera_axis_rad = uvp::degToRad(90.0f);  // right
  REQUIRE(g_risk.setParams(p) == RiskMapError::ok);
  const Path path = southPath();  // its cost: the directed edge costs, start to end
  // North of the wall's north end: the leg east to the path's last waypoint has the camera
  // (right, to the south) on the wall's end; the reverse leg looks north into open water.
  const Vec2f from(22.0f, 8.0f);
  const float toward = g_risk.edgeCost(from, path.points_ne[2]);
  const float away = g_risk.edgeCost(path.points_ne[2], from);
  CHECK(toward > away);
  Path out;
  REQUIRE(uvp::joinPathFrom(g_risk, from, path, out) == JoinResult::joined);
  checkJoined(out, from);  // sum of edgeCost in the direction flown
  CHECK(out.points_ne.back() == path.points_ne.back());
  REQUIRE(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
}

TEST_CASE("PLAN-19 at the start, sealed in, bad input: defined answers, nothing changed",
          "[plan][join][PLAN-19]") {
  joinWorld();
  const Path path = southPath();
  Path out;
  REQUIRE(uvp::joinPathFrom(g_risk, path.points_ne[0] + Vec2f(0.01f, 0.0f), path, out) ==
          JoinResult::at_start);
  CHECK(out.points_ne.size() == path.points_ne.size());
  CHECK(out.cost == path.cost);
  // Inside the closed ring: no waypoint is in reach.
  Path untouched;
  REQUIRE(untouched.points_ne.push_back(Vec2f(1.0f, 1.0f)));
  REQUIRE(uvp::joinPathFrom(g_risk, Vec2f(30.0f, 32.0f), path, untouched) ==
          JoinResult::no_valid_join);
  CHECK(untouched.points_ne.size() == 1);
  CHECK(uvp::joinPathFrom(g_risk, Vec2f(std::nanf(""), 3.0f), path, untouched) ==
        JoinResult::bad_input);
  CHECK(uvp::joinPathFrom(g_risk, Vec2f(3.0f, 3.0f), Path{}, untouched) == JoinResult::bad_input);
  CHECK(untouched.points_ne.size() == 1);
  CHECK(std::string(uvp::describe(JoinResult::no_valid_join)).find("valid") != std::string::npos);
}

TEST_CASE("PLAN-19 the joined path stays within the path capacity, without allocating",
          "[plan][join][PLAN-19][alloc]") {
  joinWorld();
  // West of the wall, only the first waypoint is in reach; the others lie behind the wall, on
  // east = 20 from north 10 to 20. With kMaxPathPoints waypoints, joining at the first one would
  // need one point more than a path holds: no valid join. With one waypoint less it fits.
  const Vec2f from(15.0f, 6.0f);
  auto behindWall = [](std::size_t count) {
    Path p;
    REQUIRE(p.points_ne.push_back(Vec2f(5.0f, 6.0f)));
    REQUIRE(p.points_ne.push_back(Vec2f(5.0f, 20.0f)));
    const std::size_t rest = count - 2;
    for (std::size_t i = 0; i < rest; ++i) {
      REQUIRE(p.points_ne.push_back(
          Vec2f(10.0f + 10.0f * static_cast<float>(i) / static_cast<float>(rest - 1), 20.0f)));
    }
    for (std::size_t i = 1; i < p.points_ne.size(); ++i) {
      p.cost += g_risk.edgeCost(p.points_ne[i - 1], p.points_ne[i]);
    }
    return p;
  };
  const Path full = behindWall(uvp::config::kMaxPathPoints);
  for (std::size_t j = 1; j < full.points_ne.size(); j += 17) {
    REQUIRE_FALSE(g_risk.motionValid(from, full.points_ne[j]));
  }
  Path out;
  JoinResult r = JoinResult::bad_input;
  UVP_REQUIRE_NO_ALLOCATIONS({ r = uvp::joinPathFrom(g_risk, from, full, out); });
  CHECK(r == JoinResult::no_valid_join);
  CHECK(out.points_ne.empty());
  const Path almost = behindWall(uvp::config::kMaxPathPoints - 1);
  UVP_REQUIRE_NO_ALLOCATIONS({ r = uvp::joinPathFrom(g_risk, from, almost, out); });
  REQUIRE(r == JoinResult::joined);
  checkJoined(out, from);
  CHECK(out.points_ne.size() == uvp::config::kMaxPathPoints);
  CHECK(out.points_ne[1] == almost.points_ne[0]);
}
