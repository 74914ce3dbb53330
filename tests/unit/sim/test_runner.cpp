// SIM-11 runner, SIM-12 speed, SIM-16 the autonomy boundary. The scripted autonomy used here is
// a ground-truth test driver, not the firmware.
#include <catch2/catch.hpp>

#include <chrono>

#include "host/sim/runner.hpp"
#include "host/sim/scripted_autonomy.hpp"
#include "sim_test_util.hpp"

using namespace uvp::sim;

namespace {
// Drives at a fixed heading and records what it is given.
class Straight final : public Autonomy {
 public:
  explicit Straight(float heading, float speed = 0.4f) : heading_(heading), speed_(speed) {}
  bool start(const MissionSetup& s, std::string&) override {
    setup = s;
    return true;
  }
  void step(uvp::TimeUs now, const SensorBatch& in, ActuatorCommands& out) override {
    out = ActuatorCommands{};
    out.surge_mps = speed_;
    out.heading_rad = heading_;
    out.depth_m = setup.depth_m;
    if (sector) {
      out.has_sonar_sector = true;
      out.sonar_left_rad = 1.40f;
      out.sonar_right_rad = 1.75f;
      out.sonar_step_rad = 0.0314f;
    }
    times.push_back(now);
    for (const auto& p : in.pings) {
      if (!pings.empty()) ordered = ordered && p.time_us >= pings.back().time_us;
      pings.push_back(p);
    }
    navs.push_back(in.nav);
    nav_counts.push_back(in.nav_samples.size());
    for (const auto& n : in.nav_samples) {
      nav_ok = nav_ok && n.time_us <= now && n.time_us > last_nav_us;
      last_nav_us = n.time_us;
    }
    if (allocate) junk.push_back(new int(1));
    if (fault_at > 0 && now >= fault_at) out.fault = true;
  }
  ~Straight() override {
    for (int* p : junk) delete p;
  }
  std::string name() const override { return "straight test driver"; }
  MissionSetup setup;
  std::vector<uvp::TimeUs> times;
  std::vector<PingReport> pings;
  std::vector<uvp::NavState> navs;
  std::vector<std::size_t> nav_counts;
  bool nav_ok = true;
  uvp::TimeUs last_nav_us = -1;
  std::vector<int*> junk;
  bool ordered = true, sector = false, allocate = false;
  uvp::TimeUs fault_at = 0;

 private:
  float heading_, speed_;
};

class Refuse final : public Autonomy {
 public:
  bool start(const MissionSetup&, std::string& err) override {
    err = "box too large";
    return false;
  }
  void step(uvp::TimeUs, const SensorBatch&, ActuatorCommands&) override { FAIL("step after refusal"); }
  std::string name() const override { return "refuse"; }
};

World single() { return loadWorldFile(test::worldsDir() + "/single-block.yaml"); }
}  // namespace

TEST_CASE("SIM-11 scripted circuits complete every sample world", "[sim][runner][SIM-11]") {
  for (const char* name : {"single-block", "blocks4", "harbor"}) {
    const World w = loadWorldFile(test::worldsDir() + "/" + name + ".yaml");
    for (std::uint64_t seed : {1u, 2u}) {
      RunOptions o;
      o.seed = seed;
      MissionRunner r(w, o);
      ScriptedCircuitAutonomy a(w);
      const RunResult res = r.run(a);
      INFO(name << " seed " << seed << ": " << res.message);
      CHECK(res.metrics.end_reason == EndReason::complete);
      CHECK(res.metrics.collisions == 0);
      CHECK(res.metrics.coverage >= 0.98);
      CHECK(res.metrics.structures_completed == res.metrics.structures_total);
      CHECK(res.metrics.structures_total == static_cast<int>(w.structures.size()));
      CHECK(res.metrics.min_clearance_m > 0.0);
      CHECK(res.metrics.heap_allocs_after_init == 0);
      CHECK(res.metrics.path_length_m > 0.0);
      CHECK(res.metrics.frames_on_structure > 0);
    }
  }
}

TEST_CASE("SIM-11 deterministic per seed", "[sim][runner][SIM-11]") {
  const World w = single();
  auto once = [&](std::uint64_t seed) {
    RunOptions o;
    o.seed = seed;
    o.noise = NoisePreset::harsh;
    MissionRunner r(w, o);
    ScriptedCircuitAutonomy a(w);
    return r.run(a);
  };
  const RunResult a = once(5), b = once(5), c = once(6);
  CHECK(a.metrics.path_length_m == b.metrics.path_length_m);
  CHECK(a.metrics.mission_time_s == b.metrics.mission_time_s);
  CHECK(a.metrics.coverage == b.metrics.coverage);
  REQUIRE(a.trajectory.size() == b.trajectory.size());
  CHECK(a.trajectory.back().nav_ne == b.trajectory.back().nav_ne);
  CHECK(a.trajectory.back().nav_ne != c.trajectory.back().nav_ne);
}

TEST_CASE("SIM-11 control period, ping timing and sector commands", "[sim][runner][SIM-11][SIM-07]") {
  const World w = single();
  RunOptions o;
  o.max_time_s = 20.0;
  MissionRunner r(w, o);
  Straight a(static_cast<float>(M_PI));  // south, away from the block
  a.sector = true;
  const RunResult res = r.run(a);
  CHECK(res.metrics.end_reason == EndReason::timeout);
  CHECK(res.metrics.mission_time_s == Approx(20.0));
  REQUIRE(a.times.size() == 201);  // t = 0, 0.1, ..., 20.0
  for (std::size_t i = 0; i < a.times.size(); ++i) REQUIRE(a.times[i] == static_cast<uvp::TimeUs>(i) * 100000);
  const double period = 2.0 * 20.0 / 1500.0 + 0.01;
  CHECK(static_cast<double>(a.pings.size()) == Approx(20.0 / period).margin(2));
  CHECK(a.ordered);
  // Navigation messages at 20 Hz: one at t = 0, then two per control period, in order.
  CHECK(a.nav_ok);
  CHECK(a.nav_counts.front() == 1);
  for (std::size_t i = 1; i < a.nav_counts.size(); ++i) REQUIRE(a.nav_counts[i] == 2);
  // The commanded sector [1.40, 1.75] rad is reached and then followed.
  const auto& last = a.pings.back();
  CHECK(last.head_bearing_rad >= 1.40f - 1e-4f);
  CHECK(last.head_bearing_rad <= 1.75f + 1e-4f);
  // The setup carries the operator inputs and the sensor specs.
  CHECK(a.setup.depth_m == 1.5f);
  CHECK(a.setup.box_size_ne.x() == 40.0f);
  CHECK(a.setup.sonar.max_range_m == 20.0f);
  CHECK(a.setup.camera.side == uvp::CameraSide::right);
}

TEST_CASE("SIM-11 contacts are counted, resolved, and may end the mission", "[sim][runner][SIM-11][SIM-10]") {
  const World w = single();
  RunOptions o;
  o.max_time_s = 120.0;
  {
    MissionRunner r(w, o);
    Straight a(0.0f);  // north, into the block 15 m ahead
    const RunResult res = r.run(a);
    CHECK(res.metrics.collisions == 1);  // pressing on the wall is one contact
    CHECK(res.metrics.min_clearance_m < 0.0);
    CHECK(res.metrics.min_clearance_m > -0.05);  // pushed back: never passes through
    for (const auto& s : res.trajectory) REQUIRE(s.truth_ne.x() < 0.0);
    CHECK(res.metrics.end_reason == EndReason::timeout);
  }
  o.stop_on_collision = true;
  MissionRunner r(w, o);
  Straight a(0.0f);
  const RunResult res = r.run(a);
  CHECK(res.metrics.end_reason == EndReason::collision);
  CHECK(res.metrics.mission_time_s < 60.0);
}

TEST_CASE("SIM-11 faults and refusals end the mission", "[sim][runner][SIM-11]") {
  const World w = single();
  RunOptions o;
  o.max_time_s = 100.0;
  {
    MissionRunner r(w, o);
    Straight a(static_cast<float>(M_PI));
    a.fault_at = 5000000;
    const RunResult res = r.run(a);
    CHECK(res.metrics.end_reason == EndReason::fault);
    CHECK(res.metrics.mission_time_s == Approx(5.0));
  }
  MissionRunner r(w, o);
  Refuse a;
  const RunResult res = r.run(a);
  CHECK_FALSE(res.started);
  CHECK(res.metrics.end_reason == EndReason::fault);
  CHECK_THAT(res.message, Catch::Matchers::Contains("box too large"));
}

TEST_CASE("SIM-16 the autonomy sees the drifting pose, not ground truth", "[sim][runner][SIM-16][SIM-06]") {
  const World w = loadWorldText(test::minimalWorld() + "noise: {drift_per_m: 0.05}\n", "drift");
  RunOptions o;
  o.max_time_s = 200.0;
  MissionRunner r(w, o);
  Straight a(static_cast<float>(M_PI));
  const RunResult res = r.run(a);
  // What the autonomy was given at each recorded instant is the reported pose, and it departs from
  // the ground truth as the vehicle travels.
  REQUIRE(res.trajectory.size() >= 300);
  for (std::size_t k = 0; k + 1 < res.trajectory.size(); ++k) {
    const auto& s = res.trajectory[k];
    const auto& n = a.navs[5 * k];
    REQUIRE(n.north_m == Approx(s.nav_ne.x()).margin(1e-4));
    REQUIRE(n.east_m == Approx(s.nav_ne.y()).margin(1e-4));
  }
  const auto& end = res.trajectory[res.trajectory.size() - 2];
  CHECK((end.nav_ne - end.truth_ne).norm() > 0.01);
  CHECK((res.trajectory[0].nav_ne - res.trajectory[0].truth_ne).norm() == 0.0);  // no travel, no drift
}

TEST_CASE("SIM-16 allocations inside step() are counted", "[sim][runner][SIM-16]") {
  const World w = single();
  RunOptions o;
  o.max_time_s = 2.0;
  MissionRunner r(w, o);
  Straight a(static_cast<float>(M_PI));
  a.allocate = true;
  const RunResult res = r.run(a);
  CHECK(res.metrics.heap_allocs_after_init >= 21);  // one per step at least
}

namespace {
// Optimised, uninstrumented builds must meet the budget; Debug and sanitizer builds only show it.
#if defined(__OPTIMIZE__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
constexpr double kMinSpeedup = 500.0;
#else
constexpr double kMinSpeedup = 5.0;
#endif
}  // namespace

TEST_CASE("SIM-12 the simulation runs far faster than real time", "[sim][runner][SIM-12]") {
  for (const char* name : {"single-block", "blocks4", "harbor"}) {
    const World w = loadWorldFile(test::worldsDir() + "/" + name + ".yaml");
    RunOptions o;
    MissionRunner r(w, o);
    ScriptedCircuitAutonomy a(w);
    const RunResult res = r.run(a);
    const double ratio = res.metrics.mission_time_s / res.wall_time_s;
    INFO(name << ": " << res.metrics.mission_time_s << " s simulated in " << res.wall_time_s << " s");
    // The firmware needs most of the 50x budget: the simulator's own share must be tiny.
    CHECK(ratio >= kMinSpeedup);
  }
  // The simulator alone (an autonomy that does nothing but hold still, sonar on the block).
  const World w = single();
  RunOptions o;
  o.max_time_s = 1000.0;
  MissionRunner r(w, o);
  Straight idle(0.0f, 0.0f);
  const RunResult res = r.run(idle);
  const double ratio = res.metrics.mission_time_s / res.wall_time_s;
  INFO("idle: " << res.metrics.mission_time_s << " s simulated in " << res.wall_time_s << " s, "
                << res.pings << " pings, " << res.frames << " frames");
  CHECK(res.pings > 25000u);
  CHECK(ratio >= kMinSpeedup);
}
