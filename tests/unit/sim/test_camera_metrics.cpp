// SIM-09 camera coverage and views metric; SIM-10 metrics.json.
#include <catch2/catch.hpp>

#include <set>

#include "host/sim/camera.hpp"
#include "host/sim/metrics.hpp"
#include "sim_test_util.hpp"

using namespace uvp::sim;

namespace {
// A long wall whose south face runs along north = 0 from east -20 to 20; the area covers it.
World wallWorld(const std::string& extra_structure = "") {
  return loadWorldText(
      test::minimalWorld("structures:\n  - name: wall\n    polygon: [[0, -20], [2, -20], [2, 20], [0, 20]]\n" +
                             extra_structure,
                         "", "start: {north: -10, east: 0, yaw: 90}\n",
                         "area: {origin: [-30, -30], size: [60, 60], resolution: 0.5}\n"),
      "wall");
}
}  // namespace

TEST_CASE("SIM-09 a frame covers the samples inside the field of view", "[sim][camera][SIM-09]") {
  const World w = wallWorld();
  const Scene scene(w.polygons());
  CameraCoverage cam(w, scene);
  // Heading west (yaw -90 deg) with the camera on the right: it looks north at the wall, 3 m away.
  const FrameResult r = cam.frame(V2(-3, 0), -M_PI / 2, w.depth_m);
  const double half_width = 3.0 * std::tan(30.0 * M_PI / 180.0);
  CHECK(r.samples_seen == Approx(2 * half_width / 0.25).margin(1.5));
  CHECK(r.on_structure);
  CHECK(r.square);
  CHECK(r.axis_angle_deg == Approx(0.0).margin(1e-6));
  for (std::size_t i = 0; i < cam.samples().size(); ++i) {
    const auto& s = cam.samples()[i];
    if (cam.seen()[i]) {
      CHECK(std::abs(s.point.y()) <= half_width + 1e-9);
      CHECK(s.point.x() == Approx(0.0));  // only the face toward the camera
    }
  }
  const double total = static_cast<double>(cam.samples().size());
  CHECK(cam.coverage() == Approx(r.samples_seen / total));
  // The same view again adds nothing new.
  CHECK(cam.frame(V2(-3, 0), -M_PI / 2, w.depth_m).samples_new == 0);
}

TEST_CASE("SIM-09 range limits, depth gate, wrong side, obliquity", "[sim][camera][SIM-09]") {
  const World w = wallWorld();
  const Scene scene(w.polygons());
  CameraCoverage cam(w, scene);
  CHECK(cam.frame(V2(-6, 0), -M_PI / 2, w.depth_m).samples_seen == 0);    // beyond 5 m
  CHECK(cam.frame(V2(-0.3, 0), -M_PI / 2, w.depth_m).samples_seen == 0);  // closer than 0.5 m
  CHECK(cam.frame(V2(-3, 0), -M_PI / 2, 0.2).samples_seen == 0);          // not at mission depth
  const FrameResult wrong = cam.frame(V2(-3, 0), M_PI / 2, w.depth_m);    // camera looks south
  CHECK(wrong.samples_seen == 0);
  CHECK_FALSE(wrong.on_structure);
  const FrameResult oblique = cam.frame(V2(-3, 0), -M_PI / 2 + 10 * M_PI / 180, w.depth_m);
  CHECK(oblique.on_structure);
  CHECK_FALSE(oblique.square);
  CHECK(oblique.axis_angle_deg == Approx(10.0).margin(0.01));
  // On structure: the shallow frame (views are not depth-gated) and the oblique one.
  CHECK(cam.framesOnStructure() == 2);
  CHECK(cam.framesSquare() == 1);
}

TEST_CASE("SIM-09 occluded samples are not covered", "[sim][camera][SIM-09]") {
  // A post between the camera and the wall.
  const World w = wallWorld("  - name: post\n    polygon: [[-1.6, -0.3], [-1.4, -0.3], [-1.4, 0.3], [-1.6, 0.3]]\n");
  const Scene scene(w.polygons());
  CameraCoverage cam(w, scene);
  (void)cam.frame(V2(-3, 0), -M_PI / 2, w.depth_m);
  int seen_behind = 0, seen_beside = 0;
  for (std::size_t i = 0; i < cam.samples().size(); ++i) {
    const auto& s = cam.samples()[i];
    if (s.structure != 0 || !cam.seen()[i]) continue;
    if (std::abs(s.point.y()) < 0.3) ++seen_behind;
    else ++seen_beside;
  }
  CHECK(seen_behind == 0);
  CHECK(seen_beside > 4);
  // The post has < 1 m^2: not scored.
  CHECK(cam.coverageByStructure()[1] < 0);
}

TEST_CASE("SIM-10 metrics.json carries every FORMAT.md key", "[sim][metrics][SIM-10]") {
  Metrics m;
  m.world = "w";
  m.seed = 3;
  m.min_clearance_m = 0.7;
  const auto j = toJson(m);
  const std::set<std::string> keys{"world", "seed", "coverage", "views_within_5deg", "frames_on_structure",
                                   "path_length_m", "mission_time_s", "collisions", "min_clearance_m",
                                   "end_reason", "structures_total", "structures_completed", "cycle_us",
                                   "heap_allocs_after_init"};
  std::set<std::string> got;
  for (auto it = j.begin(); it != j.end(); ++it) got.insert(it.key());
  CHECK(got == keys);
  CHECK(j["cycle_us"].contains("p50"));
  CHECK(j["cycle_us"].contains("p99"));
  CHECK(j["cycle_us"].contains("max"));
  CHECK(j["end_reason"] == "timeout");
  m.min_clearance_m = std::numeric_limits<double>::infinity();
  CHECK(toJson(m)["min_clearance_m"].is_null());
}

TEST_CASE("SIM-10 cycle percentiles and distinct contacts", "[sim][metrics][SIM-10]") {
  std::vector<std::uint32_t> s;
  for (std::uint32_t i = 1; i <= 100; ++i) s.push_back(101 - i);
  const CycleStats c = cycleStats(s);
  CHECK(c.p50 == 50);
  CHECK(c.p99 == 99);
  CHECK(c.max == 100);
  CHECK(cycleStats({}).max == 0);

  ContactCounter k;
  for (double d : {1.0, 0.5, -0.01, -0.2, 0.02, -0.01, 0.3, 0.1, -0.05, 1.0}) k.update(d);
  CHECK(k.contacts() == 2);  // the 0.02 bounce is within the release hysteresis
  CHECK_FALSE(k.inContact());
}
