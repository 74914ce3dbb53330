// SIM-01..03: world files load, every rule of FORMAT.md is enforced with a message naming the
// key and the file, noise presets and key-by-key overrides.
#include <catch2/catch.hpp>

#include "host/sim/world.hpp"
#include "sim_test_util.hpp"

using namespace uvp::sim;
using uvp::sim::test::minimalWorld;
using Catch::Matchers::Contains;

namespace {
// Loads text expected to fail; returns the message.
std::string failure(const std::string& text, const std::string& source = "bad.yaml") {
  try {
    (void)loadWorldText(text, source);
  } catch (const WorldError& e) {
    return e.what();
  }
  FAIL("world loaded although it breaks a rule:\n" << text);
  return {};
}
}  // namespace

TEST_CASE("SIM-01 the three sample worlds load", "[sim][world][SIM-01]") {
  const World a = loadWorldFile(test::worldsDir() + "/single-block.yaml");
  CHECK(a.name == "single-block");
  REQUIRE(a.structures.size() == 1);
  CHECK(a.structures[0].polygon.area() == Approx(60.0));
  CHECK(a.camera_side == uvp::CameraSide::right);
  CHECK(a.resolution_m == 0.5);

  const World b = loadWorldFile(test::worldsDir() + "/blocks4.yaml");
  CHECK(b.name == "blocks-4");
  CHECK(b.structures.size() == 4);
  CHECK(b.camera_side == uvp::CameraSide::left);
  CHECK(b.start_yaw_rad == Approx(M_PI / 2));

  const World c = loadWorldFile(test::worldsDir() + "/harbor.yaml");
  CHECK(c.name == "harbor-corner");
  REQUIRE(c.structures.size() == 1);
  CHECK(c.structures[0].polygon.size() == 6);
  // Defaults of the optional sections.
  CHECK(c.sonar.max_range_m == 20.0);
  CHECK(c.camera.hfov_deg == 60.0);
  CHECK(c.vehicle.radius_m == 0.8);
}

TEST_CASE("SIM-01 the built-in world is the single-block sample", "[sim][world][SIM-01]") {
  const World w = builtinWorld();
  const World f = loadWorldFile(test::worldsDir() + "/single-block.yaml");
  CHECK(w.name == f.name);
  CHECK(w.area_origin_ne == f.area_origin_ne);
  CHECK(w.area_size_ne == f.area_size_ne);
  CHECK(w.start_ne == f.start_ne);
  REQUIRE(w.structures.size() == f.structures.size());
  CHECK(w.structures[0].polygon.vertices() == f.structures[0].polygon.vertices());
}

TEST_CASE("SIM-02 unknown keys are errors at every level", "[sim][world][SIM-02]") {
  CHECK_THAT(failure(minimalWorld() + "colour: red\n"), Contains("bad.yaml") && Contains("colour") && Contains("unknown key"));
  CHECK_THAT(failure(minimalWorld("", "", "start: {north: -15, east: 0, yaw: 0, roll: 1}\n") +
                     "structures: []\n"),
             Contains("start.roll"));
  CHECK_THAT(failure(minimalWorld() + "sonar: {max_rnage: 10}\n"), Contains("sonar.max_rnage"));
  CHECK_THAT(failure(minimalWorld() + "noise: {sigma: 1}\n"), Contains("noise.sigma"));
  CHECK_THAT(failure(minimalWorld("structures:\n  - name: b\n    colour: 1\n    polygon: [[0,0],[1,0],[1,1]]\n")),
             Contains("structures[0].colour"));
  CHECK_THAT(failure(minimalWorld("", "", "start: {north: -15, east: 0, yaw: 0}\n",
                                  "area: {origin: [-20, -20], size: [40, 40], resolution: 0.5, unit: m}\n") +
                     "structures: []\n"),
             Contains("area.unit"));
}

TEST_CASE("SIM-02 required keys and types", "[sim][world][SIM-02]") {
  CHECK_THAT(failure("version: 1\nname: t\n"), Contains("area") && Contains("missing"));
  CHECK_THAT(failure(minimalWorld("")), Contains("structures") && Contains("missing"));
  CHECK_THAT(failure(minimalWorld("", "", "start: {north: -15, east: 0}\n") + "structures: []\n"),
             Contains("start.yaw"));
  CHECK_THAT(failure(minimalWorld() + "vehicle: {radius: abc}\n"), Contains("vehicle.radius") && Contains("number"));
  CHECK_THAT(failure("version: 2\nname: t\n"), Contains("version"));
  CHECK_THAT(failure("version: 1\nname: t\narea: {origin: [-20, -20], size: [40, 40], resolution: 0.5}\n"
                     "depth: 1.5\nstart: {north: -15, east: 0, yaw: 0}\ncamera: up\nstructures: []\n"),
             Contains("camera") && Contains("left or right"));
  CHECK_THAT(failure("version: 1\nname: [unclosed\n"), Contains("bad.yaml") && Contains("YAML"));
}

TEST_CASE("SIM-02 resolution and grid capacity", "[sim][world][SIM-02]") {
  CHECK_THAT(failure(minimalWorld("structures: []\n", "", "start: {north: -15, east: 0, yaw: 0}\n",
                                  "area: {origin: [-20, -20], size: [40, 40], resolution: 0}\n")),
             Contains("area.resolution") && Contains("> 0"));
  CHECK_THAT(failure(minimalWorld("structures: []\n", "", "start: {north: -15, east: 0, yaw: 0}\n",
                                  "area: {origin: [-20, -20], size: [40, 40], resolution: -1}\n")),
             Contains("area.resolution"));
  // 401 x 401 cells exceed the 400 x 400 capacity.
  CHECK_THAT(failure(minimalWorld("structures: []\n", "", "start: {north: -15, east: 0, yaw: 0}\n",
                                  "area: {origin: [-20, -20], size: [200.5, 200.5], resolution: 0.5}\n")),
             Contains("area") && Contains("capacity"));
  // Exactly the capacity is fine.
  CHECK_NOTHROW(loadWorldText(minimalWorld("structures: []\n", "", "start: {north: -15, east: 0, yaw: 0}\n",
                                           "area: {origin: [-20, -20], size: [200, 200], resolution: 0.5}\n"),
                              "ok.yaml"));
}

TEST_CASE("SIM-02 start inside the area and clear of structures", "[sim][world][SIM-02]") {
  CHECK_THAT(failure(minimalWorld("structures: []\n", "", "start: {north: 25, east: 0, yaw: 0}\n")),
             Contains("start") && Contains("outside the area"));
  // Inside the block.
  CHECK_THAT(failure(minimalWorld("structures:\n  - name: b\n    polygon: [[0, -5], [6, -5], [6, 5], [0, 5]]\n",
                                  "", "start: {north: 3, east: 0, yaw: 0}\n")),
             Contains("start") && Contains("vehicle.radius"));
  // 0.7 m from the wall with a 0.8 m radius: too close; 0.9 m: fine.
  CHECK_THAT(failure(minimalWorld("structures:\n  - name: b\n    polygon: [[0, -5], [6, -5], [6, 5], [0, 5]]\n", "",
                                  "start: {north: -0.7, east: 0, yaw: 0}\n")),
             Contains("'b'"));
  CHECK_NOTHROW(loadWorldText(minimalWorld("structures:\n  - name: b\n    polygon: [[0, -5], [6, -5], [6, 5], [0, 5]]\n",
                                           "", "start: {north: -0.9, east: 0, yaw: 0}\n"),
                              "ok.yaml"));
}

TEST_CASE("SIM-02 polygons: simple, finite, not overlapping, either winding", "[sim][world][SIM-02]") {
  const std::string bowtie = "structures:\n  - name: x\n    polygon: [[0, 0], [4, 4], [4, 0], [0, 4]]\n";
  CHECK_THAT(failure(minimalWorld(bowtie)), Contains("structures[0].polygon") && Contains("simple"));
  CHECK_THAT(failure(minimalWorld("structures:\n  - name: x\n    polygon: [[0, 0], [4, 4]]\n")),
             Contains("at least 3"));
  CHECK_THAT(failure(minimalWorld("structures:\n  - name: x\n    polygon: [[0, 0], [4, .inf], [4, 0]]\n")),
             Contains("structures[0].polygon[1]") && Contains("finite"));
  CHECK_THAT(failure(minimalWorld("structures:\n  - name: x\n    polygon: [[0, 0], [4, .nan], [4, 0]]\n")),
             Contains("finite"));
  CHECK_THAT(failure(minimalWorld("structures:\n  - name: x\n    polygon: [[0, 0], [0, 0], [4, 0], [4, 4]]\n")),
             Contains("coincide"));
  const std::string overlap =
      "structures:\n  - name: a\n    polygon: [[0, 0], [4, 0], [4, 4], [0, 4]]\n"
      "  - name: b\n    polygon: [[2, 2], [6, 2], [6, 6], [2, 6]]\n";
  CHECK_THAT(failure(minimalWorld(overlap)), Contains("structures[1].polygon") && Contains("overlaps") && Contains("'a'"));
  const std::string nested =
      "structures:\n  - name: a\n    polygon: [[0, 0], [8, 0], [8, 8], [0, 8]]\n"
      "  - name: b\n    polygon: [[2, 2], [4, 2], [4, 4], [2, 4]]\n";
  CHECK_THAT(failure(minimalWorld(nested)), Contains("overlaps"));
  // Clockwise and counter-clockwise both load; a structure may reach outside the area.
  const World cw = loadWorldText(minimalWorld("structures:\n  - name: a\n    polygon: [[0, 0], [0, 4], [4, 4], [4, 0]]\n"), "cw");
  const World ccw = loadWorldText(minimalWorld("structures:\n  - name: a\n    polygon: [[0, 0], [4, 0], [4, 4], [0, 4]]\n"), "ccw");
  CHECK(cw.structures[0].polygon.signedArea() == Approx(-ccw.structures[0].polygon.signedArea()));
  CHECK_NOTHROW(loadWorldText(minimalWorld("structures:\n  - name: a\n    polygon: [[10, 10], [30, 10], [30, 30], [10, 30]]\n"), "out"));
}

TEST_CASE("SIM-02 optional sections are range-checked", "[sim][world][SIM-02]") {
  CHECK_THAT(failure(minimalWorld() + "sonar: {min_range: 5, max_range: 4}\n"), Contains("sonar.max_range"));
  CHECK_THAT(failure(minimalWorld() + "sonar: {step_deg: 0}\n"), Contains("sonar.step_deg"));
  CHECK_THAT(failure(minimalWorld() + "camera_model: {frame_hz: -1}\n"), Contains("camera_model.frame_hz"));
  CHECK_THAT(failure(minimalWorld() + "noise: {miss_rate: 1.5}\n"), Contains("noise.miss_rate"));
  CHECK_THAT(failure(minimalWorld() + "vehicle: {max_speed: 0}\n"), Contains("vehicle.max_speed"));
  const World w = loadWorldText(minimalWorld() + "sonar: {max_range: 10}\nvehicle: {radius: 0.5}\n", "ok");
  CHECK(w.sonar.max_range_m == 10.0);
  CHECK(w.sonar.min_range_m == 0.5);  // untouched keys keep their defaults
  CHECK(w.vehicle.radius_m == 0.5);
  CHECK(w.sonarParams().max_range_m == 10.0f);
}

TEST_CASE("SIM-03 noise presets and key-by-key override", "[sim][world][SIM-03]") {
  const NoiseModel none = presetNoise(NoisePreset::none);
  CHECK(none.range_sigma_m == 0.0);
  CHECK(none.outlier_rate == 0.0);
  CHECK(none.miss_rate == 0.0);
  CHECK(none.drift_per_m == 0.0);
  const NoiseModel def = presetNoise(NoisePreset::default_noise);
  CHECK(def.range_sigma_m == 0.05);
  CHECK(def.outlier_rate == 0.02);
  CHECK(def.miss_rate == 0.05);
  CHECK(def.drift_per_m == 0.005);
  const NoiseModel harsh = presetNoise(NoisePreset::harsh);
  CHECK(harsh.range_sigma_m == 0.15);
  CHECK(harsh.outlier_rate == 0.10);
  CHECK(harsh.miss_rate == 0.15);
  CHECK(harsh.drift_per_m == 0.02);

  const World w = loadWorldText(minimalWorld() + "noise: {miss_rate: 0.3}\n", "n");
  const NoiseModel n = w.noise(NoisePreset::none);
  CHECK(n.miss_rate == 0.3);
  CHECK(n.range_sigma_m == 0.0);
  const NoiseModel h = w.noise(NoisePreset::harsh);
  CHECK(h.miss_rate == 0.3);
  CHECK(h.drift_per_m == 0.02);

  NoisePreset p;
  CHECK(parseNoisePreset("harsh", p));
  CHECK(p == NoisePreset::harsh);
  CHECK_FALSE(parseNoisePreset("loud", p));
}

TEST_CASE("SIM-02 a missing file is reported by name", "[sim][world][SIM-02]") {
  CHECK_THROWS_WITH(loadWorldFile("/nonexistent/w.yaml"), Contains("/nonexistent/w.yaml"));
}
