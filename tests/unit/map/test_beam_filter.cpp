// MAP-02 (rejection by reason, counted) and MAP-03 (projection to the mission plane).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "firmware/core/map/beam_filter.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/map/map_test_helpers.hpp"

using namespace uvp;
using uvp::test::levelBeam;

namespace {
BeamFilter makeFilter() {
  BeamFilter f;
  REQUIRE(f.configure(SonarParams{}, BeamFilterParams{}, uvp::test::kMissionDepth) ==
          BeamFilterConfigError::ok);
  return f;
}
}  // namespace

TEST_CASE("MAP-02 each rejection reason is detected and counted", "[map][filter][MAP-02]") {
  BeamFilter f = makeFilter();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  ProjectedBeam out;
  struct Case {
    Beam beam;
    BeamVerdict expected;
  };
  const Beam good = levelBeam(1, 2, 0.3f, true, 5.0f);
  Case cases[] = {
      {good, BeamVerdict::accepted},
      {levelBeam(1, 2, 0.3f, false, nan), BeamVerdict::accepted},  // no detection: range ignored
      {levelBeam(nan, 2, 0.3f, true, 5.0f), BeamVerdict::non_finite},
      {levelBeam(1, inf, 0.3f, true, 5.0f), BeamVerdict::non_finite},
      {levelBeam(1, 2, nan, true, 5.0f), BeamVerdict::non_finite},
      {levelBeam(1, 2, 0.3f, true, inf), BeamVerdict::non_finite},
      {levelBeam(1, 2, 0.3f, true, 0.6f), BeamVerdict::near_min_range},   // < 0.5 + 0.25
      {levelBeam(1, 2, 0.3f, true, 0.1f), BeamVerdict::near_min_range},   // below min range
      {levelBeam(1, 2, 0.3f, true, 19.8f), BeamVerdict::near_max_range},  // > 20 - 0.5
      {levelBeam(1, 2, 0.3f, true, 25.0f), BeamVerdict::near_max_range},
      {levelBeam(1, 2, 0.3f, true, 0.8f), BeamVerdict::accepted},
      {levelBeam(1, 2, 0.3f, true, 19.4f), BeamVerdict::accepted},
  };
  Beam shallow = good;
  shallow.pose.depth_m = 0.3f;
  Beam deep = good;
  deep.pose.depth_m = 3.0f;
  Beam rolled = good;
  rolled.pose.roll_rad = degToRad(-12.0f);
  Beam pitched = good;
  pitched.pose.pitch_rad = degToRad(11.0f);
  Beam nan_roll = good;
  nan_roll.pose.roll_rad = nan;
  Beam nan_depth = good;
  nan_depth.pose.depth_m = nan;
  const Case more[] = {{shallow, BeamVerdict::too_shallow},      {deep, BeamVerdict::off_depth},
                       {rolled, BeamVerdict::roll_exceeded},     {pitched, BeamVerdict::pitch_exceeded},
                       {nan_roll, BeamVerdict::non_finite},      {nan_depth, BeamVerdict::non_finite}};
  std::uint32_t expected_counts[kBeamVerdictCount] = {};
  for (const Case& c : cases) {
    CHECK(f.apply(c.beam, out) == c.expected);
    ++expected_counts[static_cast<std::size_t>(c.expected)];
  }
  for (const Case& c : more) {
    CHECK(f.apply(c.beam, out) == c.expected);
    ++expected_counts[static_cast<std::size_t>(c.expected)];
  }
  std::uint32_t rejected = 0;
  for (std::size_t i = 0; i < kBeamVerdictCount; ++i) {
    const auto v = static_cast<BeamVerdict>(i);
    CHECK(f.count(v) == expected_counts[i]);
    CHECK(expected_counts[i] > 0);  // every reason exercised
    if (i > 0) rejected += expected_counts[i];
    CHECK(std::string(describe(v)).size() > 3);
  }
  CHECK(f.rejectedCount() == rejected);
  CHECK(std::string(describe(BeamVerdict::roll_exceeded)) != describe(BeamVerdict::pitch_exceeded));
}

TEST_CASE("MAP-02 a rejected beam leaves the projection untouched", "[map][filter][MAP-02]") {
  BeamFilter f = makeFilter();
  ProjectedBeam out;
  out.origin_ne = Vec2f(-7, -7);
  REQUIRE(f.apply(levelBeam(1, 2, 0.0f, true, 0.2f), out) == BeamVerdict::near_min_range);
  REQUIRE(out.origin_ne.x() == -7.0f);
}

TEST_CASE("MAP-02 bad filter parameters are refused with a reason", "[map][filter][MAP-02]") {
  BeamFilter f;
  SonarParams s;
  BeamFilterParams p;
  s.max_range_m = 0.4f;  // below min range
  CHECK(f.configure(s, p, 1.5f) == BeamFilterConfigError::sonar_range_invalid);
  s = SonarParams{};
  p.max_range_margin_m = 19.5f;  // no window left
  CHECK(f.configure(s, p, 1.5f) == BeamFilterConfigError::margin_invalid);
  p = BeamFilterParams{};
  p.min_range_margin_m = -1.0f;
  CHECK(f.configure(s, p, 1.5f) == BeamFilterConfigError::margin_invalid);
  p = BeamFilterParams{};
  CHECK(f.configure(s, p, std::nanf("")) == BeamFilterConfigError::depth_invalid);
  p.max_roll_rad = 0.0f;
  CHECK(f.configure(s, p, 1.5f) == BeamFilterConfigError::attitude_limit_invalid);
  p = BeamFilterParams{};
  p.max_pitch_rad = 2.0f;
  CHECK(f.configure(s, p, 1.5f) == BeamFilterConfigError::attitude_limit_invalid);
  CHECK(std::string(describe(BeamFilterConfigError::margin_invalid)).find("margin") !=
        std::string::npos);
}

TEST_CASE("MAP-03 a level beam projects along yaw + head bearing", "[map][filter][MAP-03]") {
  BeamFilter f = makeFilter();
  ProjectedBeam out;
  Beam b = levelBeam(10.0f, 20.0f, degToRad(30.0f), true, 4.0f);
  b.pose.yaw_rad = degToRad(60.0f);  // heading 90 deg: east
  UVP_REQUIRE_NO_ALLOCATIONS({ REQUIRE(f.apply(b, out) == BeamVerdict::accepted); });
  CHECK(out.detected);
  CHECK(out.origin_ne.x() == Approx(10.0f));
  CHECK(out.origin_ne.y() == Approx(20.0f));
  CHECK(out.hit_ne.x() == Approx(10.0f).margin(1e-4));
  CHECK(out.hit_ne.y() == Approx(24.0f));
  CHECK(out.reach_ne.x() == Approx(10.0f).margin(1e-3));
  CHECK(out.reach_ne.y() == Approx(40.0f));
  // No detection: the hit is the reach point.
  b.detected = false;
  REQUIRE(f.apply(b, out) == BeamVerdict::accepted);
  CHECK_FALSE(out.detected);
  CHECK(out.hit_ne.y() == Approx(40.0f));
}

TEST_CASE("MAP-03 pitch and roll shorten the horizontal projection", "[map][filter][MAP-03]") {
  BeamFilter f = makeFilter();
  ProjectedBeam out;
  const float a = degToRad(8.0f);
  Beam ahead = levelBeam(0, 0, 0.0f, true, 10.0f);  // along the bow: pitch tilts it
  ahead.pose.pitch_rad = a;
  REQUIRE(f.apply(ahead, out) == BeamVerdict::accepted);
  CHECK(out.hit_ne.x() == Approx(10.0f * std::cos(a)));
  CHECK(out.hit_ne.y() == Approx(0.0f).margin(1e-5));
  ahead.pose.roll_rad = a;  // roll does not move a beam along the bow
  ahead.pose.pitch_rad = 0.0f;
  REQUIRE(f.apply(ahead, out) == BeamVerdict::accepted);
  CHECK(out.hit_ne.x() == Approx(10.0f));
  Beam side = levelBeam(0, 0, 0.5f * kPi, true, 10.0f);  // to starboard: roll tilts it
  side.pose.roll_rad = a;
  REQUIRE(f.apply(side, out) == BeamVerdict::accepted);
  CHECK(out.hit_ne.y() == Approx(10.0f * std::cos(a)));
  CHECK(out.hit_ne.x() == Approx(0.0f).margin(1e-5));
}

TEST_CASE("MAP-03 the projection equals a double-precision rotation over the whole attitude range",
          "[map][filter][MAP-03]") {
  // Limits near 90 degrees, so the attitude series is exercised where it is least accurate.
  BeamFilterParams params;
  params.max_roll_rad = degToRad(89.0f);
  params.max_pitch_rad = degToRad(89.0f);
  BeamFilter f;
  REQUIRE(f.configure(SonarParams{}, params, uvp::test::kMissionDepth) == BeamFilterConfigError::ok);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    Beam b = levelBeam(1.0f, -2.0f, degToRad(-60.0f + 0.006f * static_cast<float>(i)), true, 10.0f);
    b.pose.yaw_rad = degToRad(-180.0f + 0.018f * static_cast<float>(i));
    b.pose.roll_rad = degToRad(-89.0f + 0.0089f * static_cast<float>(i));
    b.pose.pitch_rad = degToRad(89.0f - 0.0089f * static_cast<float>((i * 7) % 20000));
    ProjectedBeam out;
    REQUIRE(f.apply(b, out) == BeamVerdict::accepted);
    // NED = Rz(yaw) Ry(pitch) Rx(roll) (cos h, sin h, 0), horizontal part, in double.
    const double h = b.head_bearing_rad, r = b.pose.roll_rad, p = b.pose.pitch_rad, y = b.pose.yaw_rad;
    const double vx = std::cos(h), vy = std::sin(h) * std::cos(r), vz = std::sin(h) * std::sin(r);
    const double wx = vx * std::cos(p) + vz * std::sin(p), wy = vy;
    const double dn = wx * std::cos(y) - wy * std::sin(y), de = wx * std::sin(y) + wy * std::cos(y);
    const double en = std::fabs(out.hit_ne.x() - (1.0 + 10.0 * dn));
    const double ee = std::fabs(out.hit_ne.y() - (-2.0 + 10.0 * de));
    worst = std::max(worst, std::max(en, ee));
  }
  INFO("worst hit-point error " << worst << " m at 10 m range");
  REQUIRE(worst < 1e-5);  // float rounding of a 10 m vector; the series adds at most 2e-6 m
}
