#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "firmware/core/control/los_controller.hpp"
#include "tests/support/alloc_guard.hpp"

using uvp::degToRad;
using uvp::LosController;
using uvp::LosError;
using uvp::LosFailure;
using uvp::LosOutput;
using uvp::LosParams;
using uvp::LosStatus;
using uvp::Path;
using uvp::Pose2;
using uvp::Vec2f;

namespace {

// Kinematic vehicle: heading slews to the set-point at most 20 deg/s, the surge set-point is
// reached at once, a constant current adds to the velocity over ground.
struct Vehicle {
  Pose2 pose{};
  float max_yaw_rate = degToRad(20.0f);
  Vec2f current_ne{0.0f, 0.0f};
  bool stuck = false;   // does not move (e.g. entangled)
  bool no_turn = false; // cannot turn
  void step(const LosOutput& cmd, float dt) {
    if (!no_turn) {
      const float err = uvp::wrapPi(cmd.heading_rad - pose.yaw_rad);
      const float max_step = max_yaw_rate * dt;
      pose.yaw_rad = uvp::wrapPi(pose.yaw_rad + (err > max_step ? max_step : (err < -max_step ? -max_step : err)));
    }
    if (!stuck) pose.position_ne += (uvp::headingVector(pose.yaw_rad) * cmd.surge_mps + current_ne) * dt;
  }
};

struct RunResult {
  LosStatus status = LosStatus::idle;
  LosFailure failure = LosFailure::none;
  float max_cross_after_m = 0.0f;  // after the first `settle_m` of path
  float max_surge = 0.0f;
  float min_surge_in_window = 1.0f;  // inside [window_lo, window_hi] of along-track
  float time_s = 0.0f;
  float final_dist_m = 0.0f;
};

RunResult run(LosController& los, Vehicle& v, const Path& path, float final_heading, float settle_m,
              float t_max_s, float window_lo = -1.0f, float window_hi = -1.0f) {
  RunResult r;
  REQUIRE(los.follow(path, final_heading) == LosError::ok);
  const float dt = 0.1f;
  for (float t = 0.0f; t < t_max_s; t += dt) {
    const LosOutput out = los.update(v.pose, dt);
    REQUIRE(out.surge_mps >= 0.0f);
    REQUIRE(out.surge_mps <= los.params().max_speed_mps + 1e-6f);
    REQUIRE(std::isfinite(out.heading_rad));
    if (out.status == LosStatus::following && out.along_track_m > settle_m) {
      r.max_cross_after_m = std::fmax(r.max_cross_after_m, std::fabs(out.cross_track_m));
    }
    if (out.status == LosStatus::following && out.along_track_m >= window_lo && out.along_track_m <= window_hi) {
      r.min_surge_in_window = std::fmin(r.min_surge_in_window, out.surge_mps);
    }
    r.max_surge = std::fmax(r.max_surge, out.surge_mps);
    r.status = out.status;
    r.failure = out.failure;
    r.time_s = t;
    if (out.status == LosStatus::reached || out.status == LosStatus::failed) break;
    v.step(out, dt);
  }
  r.final_dist_m = (v.pose.position_ne - path.points_ne.back()).norm();
  return r;
}

Path straight(const Vec2f& a, const Vec2f& b) {
  Path p;
  REQUIRE(p.points_ne.push_back(a));
  REQUIRE(p.points_ne.push_back(b));
  return p;
}

LosController g_los;

}  // namespace

TEST_CASE("CTL-01 straight path: on the line, end reached, final heading turned to", "[control][los][CTL-01]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  Vehicle v;
  v.pose.position_ne = Vec2f(0.0f, 0.5f);
  v.pose.yaw_rad = 0.0f;
  const RunResult r = run(g_los, v, straight(Vec2f(0, 0), Vec2f(40, 0)), degToRad(90.0f), 10.0f, 400.0f);
  REQUIRE(r.status == LosStatus::reached);
  REQUIRE(r.max_cross_after_m < 0.1f);
  REQUIRE(r.final_dist_m <= g_los.params().position_tolerance_m);
  REQUIRE(std::fabs(uvp::wrapPi(v.pose.yaw_rad - degToRad(90.0f))) <= g_los.params().heading_tolerance_rad);
  REQUIRE(r.max_surge == Approx(0.4f));
  REQUIRE(r.time_s > 40.0f / 0.4f);  // respects the speed limit
}

TEST_CASE("CTL-02 straight path with a cross current: bounded cross-track, end reached", "[control][los][CTL-02]") {
  for (float sigma : {0.0f, 0.1f}) {
    LosParams p;
    p.integral_gain = sigma;
    REQUIRE(g_los.setParams(p) == LosError::ok);
    Vehicle v;
    v.pose.position_ne = Vec2f(0.0f, 0.0f);
    v.current_ne = Vec2f(0.0f, 0.1f);  // 0.1 m/s towards east, across a northbound path
    const RunResult r = run(g_los, v, straight(Vec2f(0, 0), Vec2f(60, 0)), degToRad(0.0f), 5.0f, 600.0f);
    CAPTURE(sigma, r.max_cross_after_m);
    REQUIRE(r.status == LosStatus::reached);
    // Pure LOS settles at lookahead * tan(asin(current / speed)) = 0.52 m; ILOS removes it.
    REQUIRE(r.max_cross_after_m < 0.7f);
    REQUIRE(r.final_dist_m <= 2.0f * g_los.params().position_tolerance_m);
  }
}

TEST_CASE("CTL-03 curved path with a current: bounded cross-track, end reached", "[control][los][CTL-03]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  Path path;
  const float radius = 12.0f;
  for (int i = 0; i <= 40; ++i) {  // half circle, 5 deg per waypoint
    const float a = degToRad(-90.0f + 4.5f * static_cast<float>(i));
    REQUIRE(path.points_ne.push_back(Vec2f(radius * std::cos(a), radius + radius * std::sin(a))));
  }
  Vehicle v;
  v.pose.position_ne = path.points_ne[0];
  v.pose.yaw_rad = degToRad(90.0f);
  v.current_ne = Vec2f(-0.07f, 0.05f);
  const RunResult r = run(g_los, v, path, degToRad(180.0f), 3.0f, 800.0f);
  CAPTURE(r.max_cross_after_m);
  REQUIRE(r.status == LosStatus::reached);
  REQUIRE(r.max_cross_after_m < 1.0f);
}

TEST_CASE("CTL-04 cornered path: slows for the corners, bounded cross-track, end reached", "[control][los][CTL-04]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  Path path;
  REQUIRE(path.points_ne.push_back(Vec2f(0, 0)));
  REQUIRE(path.points_ne.push_back(Vec2f(20, 0)));     // 90 deg corner at along = 20
  REQUIRE(path.points_ne.push_back(Vec2f(20, 15)));    // 135 deg hairpin at along = 35
  REQUIRE(path.points_ne.push_back(Vec2f(10, 5)));
  Vehicle v;
  v.current_ne = Vec2f(0.05f, -0.05f);
  const RunResult r = run(g_los, v, path, std::nanf(""), 3.0f, 900.0f, 18.0f, 20.0f);
  CAPTURE(r.max_cross_after_m, r.min_surge_in_window, uvp::describe(r.failure), r.time_s, r.final_dist_m);
  REQUIRE(r.status == LosStatus::reached);  // no final heading: reached on arrival
  REQUIRE(r.max_cross_after_m < 2.5f);      // corners are cut by about the lookahead
  REQUIRE(r.min_surge_in_window < 0.5f * g_los.params().max_speed_mps);
  REQUIRE(r.final_dist_m <= g_los.params().position_tolerance_m + 0.1f);
}

TEST_CASE("CTL-09 a pivot waypoint is stopped on and turned at in place, not rounded", "[control][los][CTL-09]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  Path path;
  REQUIRE(path.points_ne.push_back(Vec2f(0, 0)));
  REQUIRE(path.points_ne.push_back(Vec2f(20, 0)));   // 90 deg corner at along = 20
  REQUIRE(path.points_ne.push_back(Vec2f(20, 15)));
  const float leg_rad = uvp::headingOf(Vec2f(0, 1));
  // max cross-track after the corner, closest approach to it, and whether the vehicle ever
  // stood still (surge 0) on the corner while turning towards the next leg.
  auto fly = [&](const LosController::PivotMask* pivots, float& heading_err_after_deg, float& closest_m,
                 bool& turned_in_place, LosStatus& status) {
    Vehicle v;
    REQUIRE(g_los.follow(path, std::nanf(""), pivots) == LosError::ok);
    heading_err_after_deg = 0.0f;
    closest_m = 1e9f;
    turned_in_place = false;
    const float dt = 0.1f;
    for (float t = 0.0f; t < 600.0f; t += dt) {
      const LosOutput out = g_los.update(v.pose, dt);
      status = out.status;
      if (out.status != LosStatus::following) break;
      const float to_corner = (v.pose.position_ne - Vec2f(20, 0)).norm();
      closest_m = std::fmin(closest_m, to_corner);
      if (out.surge_mps == 0.0f && to_corner <= g_los.params().position_tolerance_m &&
          std::fabs(uvp::wrapPi(out.heading_rad - leg_rad)) < 1e-4f &&
          std::fabs(uvp::wrapPi(v.pose.yaw_rad - leg_rad)) > degToRad(30.0f)) {
        turned_in_place = true;
      }
      // On the next leg, from 1 m along it: how far the heading is off the leg.
      if (v.pose.position_ne.y() > 1.0f) {
        heading_err_after_deg = std::fmax(heading_err_after_deg,
                                          uvp::radToDeg(std::fabs(uvp::wrapPi(v.pose.yaw_rad - leg_rad))));
      }
      v.step(out, dt);
    }
  };
  LosController::PivotMask pivots;
  pivots[1] = true;
  float err_pivot = 0.0f, closest_pivot = 0.0f, err_round = 0.0f, closest_round = 0.0f;
  bool in_place_pivot = false, in_place_round = false;
  LosStatus st_pivot = LosStatus::idle, st_round = LosStatus::idle;
  fly(&pivots, err_pivot, closest_pivot, in_place_pivot, st_pivot);
  fly(nullptr, err_round, closest_round, in_place_round, st_round);
  CAPTURE(err_pivot, closest_pivot, err_round, closest_round);
  REQUIRE(st_pivot == LosStatus::reached);
  REQUIRE(st_round == LosStatus::reached);
  CHECK(in_place_pivot);
  CHECK_FALSE(in_place_round);
  CHECK(closest_pivot <= g_los.params().position_tolerance_m);
  CHECK(closest_round > closest_pivot);    // rounding cuts the corner
  // Squarer on the next leg from 1 m along it: the pivoted vehicle starts the leg on its
  // heading, only correcting for stopping up to position_tolerance_m short of the corner (atan
  // of 0.5 m over the 2 m lookahead, 14 deg at most); the rounding one is still turning onto it
  // (10.1 against 16.8 deg measured).
  CHECK(err_pivot < 15.0f);
  CHECK(err_pivot < 0.75f * err_round);
  // A mark on the first or the last waypoint is no pivot (defined, not an error).
  LosController::PivotMask ends;
  ends[0] = true;
  ends[2] = true;
  float c = 0.0f, d = 0.0f;
  bool in_place = false;
  LosStatus st = LosStatus::idle;
  fly(&ends, c, d, in_place, st);
  CHECK(st == LosStatus::reached);
  CHECK_FALSE(in_place);
}

TEST_CASE("CTL-05 slows down for the end of the path", "[control][los][CTL-05]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  REQUIRE(g_los.follow(straight(Vec2f(0, 0), Vec2f(20, 0)), 0.0f) == LosError::ok);
  Pose2 pose;
  pose.position_ne = Vec2f(5.0f, 0.0f);
  REQUIRE(g_los.update(pose, 0.1f).surge_mps == Approx(0.4f));
  pose.position_ne = Vec2f(19.0f, 0.0f);
  const LosOutput near_end = g_los.update(pose, 0.1f);
  REQUIRE(near_end.surge_mps < 0.25f);
  REQUIRE(near_end.surge_mps >= g_los.params().min_speed_mps);
  REQUIRE(near_end.remaining_m == Approx(1.0f).margin(1e-3));
  // Facing away from the lookahead point: turn in place.
  pose.position_ne = Vec2f(10.0f, 0.0f);
  pose.yaw_rad = degToRad(180.0f);
  REQUIRE(g_los.update(pose, 0.1f).surge_mps == 0.0f);
}

TEST_CASE("CTL-06 failures are detected: no progress, off track, final turn timeout", "[control][los][CTL-06]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  {
    Vehicle v;
    v.stuck = true;
    const RunResult r = run(g_los, v, straight(Vec2f(0, 0), Vec2f(30, 0)), 0.0f, 0.0f, 100.0f);
    REQUIRE(r.status == LosStatus::failed);
    REQUIRE(r.failure == LosFailure::no_progress);
    REQUIRE(r.time_s == Approx(g_los.params().progress_timeout_s).margin(0.5));
  }
  {
    Vehicle v;
    v.current_ne = Vec2f(0.0f, 0.6f);  // stronger than the vehicle
    const RunResult r = run(g_los, v, straight(Vec2f(0, 0), Vec2f(60, 0)), 0.0f, 0.0f, 200.0f);
    REQUIRE(r.status == LosStatus::failed);
    REQUIRE(r.failure == LosFailure::off_track);
  }
  {
    Vehicle v;
    const RunResult ok = run(g_los, v, straight(Vec2f(0, 0), Vec2f(8, 0)), 0.0f, 0.0f, 100.0f);
    REQUIRE(ok.status == LosStatus::reached);
    v.pose.position_ne = Vec2f(0, 0);
    v.no_turn = true;
    const RunResult r = run(g_los, v, straight(Vec2f(0, 0), Vec2f(8, 0)), degToRad(120.0f), 0.0f, 200.0f);
    REQUIRE(r.status == LosStatus::failed);
    REQUIRE(r.failure == LosFailure::turn_timeout);
  }
  REQUIRE(std::string(uvp::describe(LosFailure::off_track)).find("path") != std::string::npos);
}

TEST_CASE("CTL-07 bad input gets defined answers", "[control][los][CTL-07]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  Path empty;
  REQUIRE(g_los.follow(empty, 0.0f) == LosError::empty_path);
  REQUIRE(g_los.status() == LosStatus::idle);
  Path bad = straight(Vec2f(0, 0), Vec2f(std::nanf(""), 1.0f));
  REQUIRE(g_los.follow(bad, 0.0f) == LosError::non_finite);
  LosParams p;
  p.max_speed_mps = -1.0f;
  REQUIRE(g_los.setParams(p) == LosError::bad_params);
  p = LosParams{};
  p.min_speed_mps = 1.0f;  // above the limit
  REQUIRE(g_los.setParams(p) == LosError::bad_params);
  // Idle: no motion.
  Pose2 pose;
  REQUIRE(g_los.update(pose, 0.1f).surge_mps == 0.0f);
  // Non-finite pose or dt: rejected, nothing changes.
  REQUIRE(g_los.follow(straight(Vec2f(0, 0), Vec2f(10, 0)), 0.0f) == LosError::ok);
  Pose2 nan_pose;
  nan_pose.position_ne = Vec2f(std::nanf(""), 0.0f);
  const LosOutput o1 = g_los.update(nan_pose, 0.1f);
  REQUIRE(o1.input_rejected);
  REQUIRE(o1.surge_mps == 0.0f);
  REQUIRE(g_los.update(pose, 0.0f).input_rejected);
  REQUIRE(g_los.status() == LosStatus::following);
  // A one-waypoint path is joined from the current pose.
  Path one;
  REQUIRE(one.points_ne.push_back(Vec2f(5.0f, 5.0f)));
  REQUIRE(g_los.follow(one, std::nanf("")) == LosError::ok);
  Vehicle v;
  const RunResult r = run(g_los, v, one, std::nanf(""), 0.0f, 200.0f);
  REQUIRE(r.status == LosStatus::reached);
}

TEST_CASE("CTL-08 update does not allocate", "[control][los][CTL-08][alloc]") {
  REQUIRE(g_los.setParams(LosParams{}) == LosError::ok);
  Path path;
  for (int i = 0; i < 256; ++i) {
    REQUIRE(path.points_ne.push_back(Vec2f(static_cast<float>(i), (i % 2) ? 1.0f : 0.0f)));
  }
  Vehicle v;
  float sink = 0.0f;
  UVP_REQUIRE_NO_ALLOCATIONS({
    REQUIRE(g_los.follow(path, 0.0f) == LosError::ok);
    for (int k = 0; k < 2000; ++k) {
      const LosOutput out = g_los.update(v.pose, 0.1f);
      sink += out.surge_mps;
      v.step(out, 0.1f);
    }
  });
  REQUIRE(sink > 0.0f);
}

namespace {
// Answers every turn with `sign` and counts the questions.
struct FixedAdvisor final : uvp::TurnAdvisor {
  int sign = 0;
  int asked = 0;
  int preferredTurnSign(const Vec2f&, float, float) override {
    ++asked;
    return sign;
  }
};

// Flies `path` to `final_heading` from start_yaw with `advisor` (nullptr: none); reports how far
// the vehicle turned each way, unwrapped (a turn through the stern goes past 180 deg).
struct TurnTrace {
  LosStatus status = LosStatus::idle;
  float max_yaw_deg = 0.0f;  // most clockwise from start_yaw
  float min_yaw_deg = 0.0f;  // most anticlockwise
};
TurnTrace flyTurn(uvp::TurnAdvisor* advisor, const Path& path, float final_heading, float start_yaw) {
  LosController los;
  REQUIRE(los.setParams(LosParams{}) == LosError::ok);
  los.setTurnAdvisor(advisor);
  REQUIRE(los.follow(path, final_heading) == LosError::ok);
  Vehicle v;
  v.pose.position_ne = path.points_ne[0];
  v.pose.yaw_rad = start_yaw;
  TurnTrace t;
  float turned_deg = 0.0f;
  const float dt = 0.1f;
  for (float time = 0.0f; time < 200.0f; time += dt) {
    const LosOutput out = los.update(v.pose, dt);
    t.status = out.status;
    if (out.status == LosStatus::reached || out.status == LosStatus::failed) break;
    const float before = v.pose.yaw_rad;
    v.step(out, dt);
    turned_deg += uvp::radToDeg(uvp::wrapPi(v.pose.yaw_rad - before));
    t.max_yaw_deg = std::fmax(t.max_yaw_deg, turned_deg);
    t.min_yaw_deg = std::fmin(t.min_yaw_deg, turned_deg);
  }
  return t;
}
}  // namespace

TEST_CASE("CTL-11 a turn in place goes the way the advisor prefers, asked once per turn",
          "[control][los][CTL-11]") {
  // Final turn: on the end of the path, from heading 0 to 90 deg (shorter: clockwise).
  Path end;
  REQUIRE(end.points_ne.push_back(Vec2f(0, 0)));
  FixedAdvisor longer;
  longer.sign = -1;
  const TurnTrace a = flyTurn(&longer, end, degToRad(90.0f), 0.0f);
  CAPTURE(a.min_yaw_deg, a.max_yaw_deg);
  CHECK(a.status == LosStatus::reached);
  CHECK(a.min_yaw_deg < -170.0f);  // anticlockwise through the stern, 270 deg
  CHECK(longer.asked == 1);
  // No advisor, an advisor with no preference, one that prefers the shorter way: clockwise.
  FixedAdvisor none;
  FixedAdvisor shorter;
  shorter.sign = 1;
  for (uvp::TurnAdvisor* adv : {static_cast<uvp::TurnAdvisor*>(nullptr), static_cast<uvp::TurnAdvisor*>(&none),
                                static_cast<uvp::TurnAdvisor*>(&shorter)}) {
    const TurnTrace b = flyTurn(adv, end, degToRad(90.0f), 0.0f);
    CAPTURE(b.min_yaw_deg, b.max_yaw_deg);
    CHECK(b.status == LosStatus::reached);
    CHECK(b.min_yaw_deg > -1.0f);
    CHECK(b.max_yaw_deg < 91.0f);
  }
  CHECK(none.asked == 1);
  // A value other than +-1 is no preference.
  FixedAdvisor odd;
  odd.sign = 7;
  CHECK(flyTurn(&odd, end, degToRad(90.0f), 0.0f).min_yaw_deg > -1.0f);

  // Following: the path lies 135 deg anticlockwise of the bow (shorter: anticlockwise), too far
  // off to move; the advisor's clockwise turn goes round through the stern and the path is flown.
  const Path behind = straight(Vec2f(0, 0), uvp::headingVector(degToRad(-135.0f)) * 20.0f);
  FixedAdvisor clockwise;
  clockwise.sign = 1;
  const TurnTrace c = flyTurn(&clockwise, behind, std::nanf(""), 0.0f);
  CAPTURE(c.min_yaw_deg, c.max_yaw_deg);
  CHECK(c.status == LosStatus::reached);
  CHECK(c.max_yaw_deg > 170.0f);
  CHECK(c.min_yaw_deg > -1.0f);
  CHECK(clockwise.asked >= 1);
  const TurnTrace d = flyTurn(nullptr, behind, std::nanf(""), 0.0f);
  CHECK(d.status == LosStatus::reached);
  CHECK(d.max_yaw_deg < 1.0f);
}
