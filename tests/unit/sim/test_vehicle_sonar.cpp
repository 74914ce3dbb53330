// SIM-05..08: vehicle dynamics, navigation drift, sonar head and measurement model.
#include <catch2/catch.hpp>

#include <cmath>

#include "host/sim/sonar.hpp"
#include "host/sim/vehicle.hpp"

using namespace uvp::sim;

namespace {
VehicleLimits limits() { return VehicleLimits{0.4, 20.0 * M_PI / 180.0}; }
Vehicle still(double drift = 0.0, V2 current = V2(0, 0), std::uint64_t seed = 1) {
  return Vehicle(limits(), VehicleState{}, current, drift, seed);
}
}  // namespace

TEST_CASE("SIM-05 surge is first order toward the command and limited", "[sim][vehicle][SIM-05]") {
  Vehicle v = still();
  for (int i = 0; i < 200; ++i) v.step({0.3, 0.0, 0.0}, 0.01);  // 2 s = one time constant
  CHECK(v.truth().surge_mps == Approx(0.3 * (1 - std::exp(-1.0))).epsilon(0.02));
  for (int i = 0; i < 3000; ++i) v.step({5.0, 0.0, 0.0}, 0.01);
  CHECK(v.truth().surge_mps == Approx(0.4).epsilon(0.001));  // clamped to max_speed
  CHECK(v.truth().position_ne.y() == Approx(0.0).margin(1e-9));
  CHECK(v.truth().position_ne.x() > 10.0);
}

TEST_CASE("SIM-05 yaw follows the heading within the rate limit, slowly in place", "[sim][vehicle][SIM-05]") {
  Vehicle v = still();
  double max_rate = 0.0;
  for (int i = 0; i < 2000; ++i) {
    v.step({0.0, M_PI / 2, 0.0}, 0.01);
    max_rate = std::max(max_rate, std::abs(v.truth().yaw_rate_rad_s));
  }
  CHECK(v.truth().yaw_rad == Approx(M_PI / 2).margin(0.01));
  CHECK(max_rate <= 0.5 * limits().max_yaw_rate_rad_s + 1e-9);  // in place: half the rate
  CHECK(max_rate > 0.4 * limits().max_yaw_rate_rad_s);
  CHECK(v.truth().position_ne.norm() < 1e-9);  // turned without moving

  Vehicle w = still();
  for (int i = 0; i < 1500; ++i) w.step({0.4, 0.0, 0.0}, 0.01);
  max_rate = 0.0;
  for (int i = 0; i < 2000; ++i) {
    w.step({0.4, -M_PI / 2, 0.0}, 0.01);
    max_rate = std::max(max_rate, std::abs(w.truth().yaw_rate_rad_s));
  }
  CHECK(w.truth().yaw_rad == Approx(-M_PI / 2).margin(0.01));
  CHECK(max_rate <= limits().max_yaw_rate_rad_s + 1e-9);
  CHECK(max_rate > 0.9 * limits().max_yaw_rate_rad_s);
}

TEST_CASE("SIM-05 depth approaches the command; current adds to the motion", "[sim][vehicle][SIM-05]") {
  Vehicle v = still(0.0, V2(0.0, 0.1));
  for (int i = 0; i < 6000; ++i) v.step({0.0, 0.0, 1.5}, 0.01);  // 60 s
  CHECK(v.truth().depth_m == Approx(1.5).margin(0.01));
  CHECK(v.truth().position_ne.y() == Approx(6.0).epsilon(1e-6));  // 0.1 m/s east for 60 s
  CHECK(v.truth().position_ne.x() == Approx(0.0).margin(1e-9));
}

TEST_CASE("SIM-06 reported position drifts by a random walk per metre travelled", "[sim][vehicle][SIM-06]") {
  // No drift: reported == truth.
  Vehicle z = still(0.0);
  for (int i = 0; i < 1000; ++i) z.step({0.4, 0.3, 1.0}, 0.01);
  CHECK(z.reported(0).north_m == Approx(z.truth().position_ne.x()));
  CHECK(z.navError().norm() == 0.0);

  // Drift 0.02 per sqrt(m) over ~100 m: per-axis std ~ 0.2 m, estimated over many seeds.
  const double drift = 0.02;
  double sum2 = 0.0, dist = 0.0;
  const int seeds = 200;
  for (int s = 1; s <= seeds; ++s) {
    Vehicle v = still(drift, V2(0, 0), static_cast<std::uint64_t>(s));
    dist = 0.0;
    for (int i = 0; i < 25000; ++i) dist += v.step({0.4, 0.0, 1.0}, 0.01);
    sum2 += v.navError().squaredNorm();
    // The truth never sees the error: the vehicle went straight north.
    REQUIRE(v.truth().position_ne.y() == Approx(0.0).margin(1e-9));
  }
  const double per_axis_var = sum2 / (2.0 * seeds);
  CHECK(per_axis_var == Approx(drift * drift * dist).epsilon(0.2));
  // Stationary vehicle: no drift at all.
  Vehicle s = still(drift);
  for (int i = 0; i < 1000; ++i) s.step({0.0, 0.0, 0.0}, 0.01);
  CHECK(s.navError().norm() == 0.0);
}

TEST_CASE("SIM-07 ping period follows FORMAT.md", "[sim][sonar][SIM-07]") {
  const SonarHead h(SonarModel{}, presetNoise(NoisePreset::none), 1);
  CHECK(h.pingPeriod_s() == Approx(2.0 * 20.0 / 1500.0 + 0.010));
  // A 120-degree sweep of 1.8-degree steps: about 2.5 s.
  CHECK(h.pingPeriod_s() * 120.0 / 1.8 == Approx(2.5).epsilon(0.03));
}

TEST_CASE("SIM-07 default sector sweep and commanded sector", "[sim][sonar][SIM-07]") {
  SonarHead h(SonarModel{}, presetNoise(NoisePreset::none), 1);
  const Scene empty;
  const double deg = M_PI / 180.0;
  double lo = 1e9, hi = -1e9;
  int reversals = 0;
  double prev = h.headBearing(), prev_step = 0.0;
  for (int i = 0; i < 300; ++i) {
    const SonarPing p = h.ping(0, empty, V2(0, 0), 0.0);
    lo = std::min(lo, static_cast<double>(p.head_bearing_rad));
    hi = std::max(hi, static_cast<double>(p.head_bearing_rad));
    const double stepv = h.headBearing() - prev;
    REQUIRE(std::abs(stepv) <= 1.8 * deg + 1e-9);
    if (prev_step * stepv < 0) ++reversals;
    if (stepv != 0.0) prev_step = stepv;
    prev = h.headBearing();
  }
  CHECK_FALSE(h.commanded());
  CHECK(lo == Approx(-60 * deg).margin(1e-6));
  CHECK(hi == Approx(60 * deg).margin(1e-6));
  CHECK(reversals >= 4);  // back and forth: 300 pings = 4.5 sweeps

  // Command a sector on the right; the head walks there step by step and then stays inside.
  REQUIRE(h.command(SonarSectorCommand{80 * deg, 100 * deg, 1.8 * deg}));
  CHECK(h.commanded());
  int outside = 0;
  for (int i = 0; i < 200; ++i) {
    const SonarPing p = h.ping(0, empty, V2(0, 0), 0.0);
    if (i > 100) {
      REQUIRE(p.head_bearing_rad >= 80 * deg - 1e-6);
      REQUIRE(p.head_bearing_rad <= 100 * deg + 1e-6);
    } else if (p.head_bearing_rad < 80 * deg - 1e-6) {
      ++outside;
    }
  }
  CHECK(outside > 0);  // it had to travel: no jump
  // Invalid commands are refused and counted; the sector stays.
  CHECK_FALSE(h.command(SonarSectorCommand{1.0, 0.5, 0.03}));
  CHECK_FALSE(h.command(SonarSectorCommand{0.0, 1.0, 0.0}));
  CHECK_FALSE(h.command(SonarSectorCommand{NAN, 1.0, 0.03}));
  CHECK(h.rejectedCommands() == 3);
  CHECK(h.sector().left_rad == Approx(80 * deg));
}

TEST_CASE("SIM-08 noiseless ranges equal the geometry; min and max range gate", "[sim][sonar][SIM-08]") {
  const Scene wall({Polygon({{5, -50}, {6, -50}, {6, 50}, {5, 50}})});  // 5 m north
  SonarModel m;
  m.beam_width_deg = 0.0;
  SonarHead h(m, presetNoise(NoisePreset::none), 1);
  for (int i = 0; i < 67; ++i) {
    const SonarPing p = h.ping(0, wall, V2(0, 0), 0.0);
    REQUIRE(p.detected);
    REQUIRE(p.range_m == Approx(5.0 / std::cos(p.head_bearing_rad)).epsilon(1e-5));
    REQUIRE(p.intensity > 0);
  }
  SonarModel shortm;
  shortm.max_range_m = 4.0;
  SonarHead hs(shortm, presetNoise(NoisePreset::none), 1);
  for (int i = 0; i < 67; ++i) REQUIRE_FALSE(hs.ping(0, wall, V2(0, 0), 0.0).detected);
  SonarModel nearm;
  nearm.min_range_m = 6.0;
  nearm.sector_deg = 20.0;  // every beam meets the wall nearer than 5.1 m
  SonarHead hn(nearm, presetNoise(NoisePreset::none), 1);
  for (int i = 0; i < 30; ++i) REQUIRE_FALSE(hn.ping(0, wall, V2(0, 0), 0.0).detected);
}

TEST_CASE("SIM-08 beam width: the nearest echo of the fan", "[sim][sonar][SIM-08]") {
  // A post just beside the centre ray of a forward-looking head.
  const Scene post({Polygon({{8, 0.15}, {9, 0.15}, {9, 1.15}, {8, 1.15}})});
  SonarModel m;
  m.sector_deg = 0.001;  // keep the head straight ahead
  SonarHead narrow([&] { SonarModel n = m; n.beam_width_deg = 0.0; return n; }(), presetNoise(NoisePreset::none), 1);
  SonarHead wide([&] { SonarModel n = m; n.beam_width_deg = 3.0; return n; }(), presetNoise(NoisePreset::none), 1);
  CHECK_FALSE(narrow.ping(0, post, V2(0, 0), 0.0).detected);
  const SonarPing p = wide.ping(0, post, V2(0, 0), 0.0);
  REQUIRE(p.detected);
  CHECK(p.range_m == Approx(8.0).epsilon(0.01));
}

TEST_CASE("SIM-08 noise statistics: sigma, outliers, misses", "[sim][sonar][SIM-08]") {
  const Scene wall({Polygon({{10, -50}, {11, -50}, {11, 50}, {10, 50}})});
  SonarModel m;
  m.beam_width_deg = 0.0;
  m.sector_deg = 0.001;
  NoiseModel n{0.1, 0.05, 0.2, 0.0};
  SonarHead h(m, n, 42);
  const int N = 20000;
  int detected = 0, outliers = 0;
  double sum = 0, sum2 = 0;
  int normal = 0;
  for (int i = 0; i < N; ++i) {
    const SonarPing p = h.ping(0, wall, V2(0, 0), 0.0);
    if (p.truth_outlier) {
      ++outliers;
      REQUIRE(p.detected);
      REQUIRE(p.range_m >= m.min_range_m);
      REQUIRE(p.range_m <= m.max_range_m);
      continue;
    }
    if (p.detected) {
      ++detected;
      const double e = p.range_m - 10.0;
      sum += e;
      sum2 += e * e;
      ++normal;
    }
  }
  CHECK(outliers / double(N) == Approx(0.05).margin(0.006));
  // Of the non-outlier pings, a fraction miss_rate is missed.
  CHECK(1.0 - detected / double(N - outliers) == Approx(0.2).margin(0.012));
  CHECK(sum / normal == Approx(0.0).margin(0.005));
  CHECK(std::sqrt(sum2 / normal) == Approx(0.1).epsilon(0.05));
  // Outliers also appear where nothing is: open water.
  SonarHead o(m, NoiseModel{0.0, 0.1, 0.0, 0.0}, 3);
  int false_alarms = 0;
  for (int i = 0; i < 5000; ++i) false_alarms += o.ping(0, Scene(), V2(0, 0), 0.0).detected ? 1 : 0;
  CHECK(false_alarms / 5000.0 == Approx(0.1).margin(0.015));
}

TEST_CASE("SIM-08 the same seed gives the same pings", "[sim][sonar][SIM-08]") {
  const Scene wall({Polygon({{10, -50}, {11, -50}, {11, 50}, {10, 50}})});
  SonarHead a(SonarModel{}, presetNoise(NoisePreset::harsh), 9), b(SonarModel{}, presetNoise(NoisePreset::harsh), 9),
      c(SonarModel{}, presetNoise(NoisePreset::harsh), 10);
  int differ = 0;
  for (int i = 0; i < 500; ++i) {
    const SonarPing pa = a.ping(0, wall, V2(0, 0), 0.0), pb = b.ping(0, wall, V2(0, 0), 0.0),
                    pc = c.ping(0, wall, V2(0, 0), 0.0);
    REQUIRE(pa.range_m == pb.range_m);
    REQUIRE(pa.detected == pb.detected);
    differ += (pa.range_m != pc.range_m) ? 1 : 0;
  }
  CHECK(differ > 100);
}
