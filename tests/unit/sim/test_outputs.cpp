// SIM-13 figures and files, SIM-14 CLI, SIM-15 campaigns.
#include <catch2/catch.hpp>
#include <cairo.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <set>
#include <unistd.h>
#include <sstream>

#include "host/sim/cli.hpp"
#include "host/sim/figures.hpp"
#include "host/sim/firmware_autonomy.hpp"
#include "host/sim/scripted_autonomy.hpp"
#include "sim_test_util.hpp"

using namespace uvp::sim;
namespace fs = std::filesystem;

namespace {
// An empty directory of its own for one test case, removed with everything in it when the
// case ends (passed or failed), so that repeated runs leave nothing behind in the temp directory.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("uvp_sim_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;  // a destructor must not throw; a leftover is only clutter
    fs::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};
std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}
// Pixel (r, g, b) of a PNG.
struct Px {
  int r, g, b;
};
Px pixel(cairo_surface_t* s, int x, int y) {
  const auto* row = cairo_image_surface_get_data(s) + y * cairo_image_surface_get_stride(s);
  const std::uint32_t v = reinterpret_cast<const std::uint32_t*>(row)[x];
  return {static_cast<int>((v >> 16) & 0xFF), static_cast<int>((v >> 8) & 0xFF), static_cast<int>(v & 0xFF)};
}
int run(std::vector<std::string> args) {
  std::vector<AutonomyFactory> f{{"scripted", true, [](const World& w, const CliOptions&) -> std::unique_ptr<Autonomy> {
                                    return std::make_unique<ScriptedCircuitAutonomy>(w);
                                  }, nullptr, nullptr}};
  args.insert(args.begin(), "uvp-sim");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return runCli(static_cast<int>(argv.size()), argv.data(), f);
}
}  // namespace

TEST_CASE("SIM-13 map figure: north up, east right, label colours", "[sim][figures][SIM-13]") {
  const World w = builtinWorld();
  uvp::GridGeometry g;
  REQUIRE(uvp::GridGeometry::make(uvp::Vec2f(-20, -20), uvp::Vec2f(40, 40), 0.5f, g) == uvp::GridConfigError::ok);
  auto grid = std::make_unique<uvp::Grid>();
  REQUIRE(grid->configure(g) == uvp::GridConfigError::ok);
  // North-east corner block occupied, south-west corner block occplane, the rest empty.
  for (int n = 0; n < g.cells_north; ++n) {
    for (int e = 0; e < g.cells_east; ++e) {
      uvp::CellLabel l = uvp::CellLabel::empty;
      if (n >= 70 && e >= 70) l = uvp::CellLabel::occupied;
      if (n < 10 && e < 10) l = uvp::CellLabel::occplane;
      grid->setLabel(uvp::CellCoord{n, e}, l);
    }
  }
  const ScratchDir scratch("map");
  const fs::path& d = scratch.path();
  MapFigureData data;
  data.grid = grid.get();
  data.selected.push_back(ViewpointMark{uvp::Vec2f(0, 0), 0.0f});
  data.discarded.push_back(ViewpointMark{uvp::Vec2f(5, 5), 1.0f});
  data.planned_path = {uvp::Vec2f(-10, 0), uvp::Vec2f(-10, 10)};
  writeMapFigure(w, data, (d / "map.png").string());
  writeMapFigure(w, data, (d / "map.svg").string());
  REQUIRE(fs::file_size(d / "map.svg") > 1000);
  CHECK(slurp(d / "map.svg").find("<svg") != std::string::npos);

  cairo_surface_t* img = cairo_image_surface_create_from_png((d / "map.png").c_str());
  REQUIRE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  // Area occupies [30, 30 + 40 m * ppm] x [56, ...] with ppm = 900 / 40 = 22.5.
  const double ppm = 22.5, x0 = 30, y0 = 56;
  auto at = [&](double north, double east) {
    return pixel(img, static_cast<int>(x0 + (east + 20) * ppm), static_cast<int>(y0 + (20 - north) * ppm));
  };
  const Rgb occ = labelColour(uvp::CellLabel::occupied), op = labelColour(uvp::CellLabel::occplane);
  const Px ne = at(18, 18), sw = at(-18, -18), mid = at(-15, 10);
  CHECK(ne.r == static_cast<int>(occ.r * 255));
  CHECK(sw.r == static_cast<int>(op.r * 255));
  CHECK(sw.g == static_cast<int>(op.g * 255));
  CHECK(mid.r == 255);
  CHECK(mid.g == 255);  // empty is white
  cairo_surface_destroy(img);
}

TEST_CASE("SIM-13 run outputs: metrics, figures, trajectory, snapshot", "[sim][figures][SIM-13]") {
  const World w = builtinWorld();
  RunOptions o;
  MissionRunner r(w, o);
  ScriptedCircuitAutonomy a(w);
  const RunResult res = r.run(a);
  const ScratchDir scratch("outputs");
  const fs::path& d = scratch.path();
  writeRunOutputs(w, a, res, d.string());
  for (const char* f : {"metrics.json", "map.png", "map.svg", "risk.png", "trajectory.csv", "snapshot_final.pgm",
                        "snapshot_final.labels.pgm", "snapshot_final.yaml", "snapshot_final.query.yaml"}) {
    INFO(f);
    CHECK(fs::exists(d / f));
  }
  const auto j = nlohmann::json::parse(slurp(d / "metrics.json"));
  CHECK(j["world"] == "single-block");
  CHECK(j["coverage"].get<double>() == res.metrics.coverage);
  // trajectory.csv: header + one row per sample.
  std::ifstream csv(d / "trajectory.csv");
  std::string line;
  std::size_t rows = 0;
  std::getline(csv, line);
  CHECK(line.rfind("time_s,true_north_m,true_east_m", 0) == 0);
  while (std::getline(csv, line)) ++rows;
  CHECK(rows == res.trajectory.size());
  // Snapshot: P5, width = cells east, row 0 = northernmost row.
  const std::string pgm = slurp(d / "snapshot_final.labels.pgm");
  REQUIRE(pgm.rfind("P5\n80 80\n255\n", 0) == 0);
  const std::size_t header = std::string("P5\n80 80\n255\n").size();
  REQUIRE(pgm.size() == header + 80 * 80);
  const uvp::Grid& g = *a.labelGrid();
  for (int row = 0; row < 80; row += 7) {
    for (int e = 0; e < 80; e += 5) {
      REQUIRE(static_cast<int>(static_cast<unsigned char>(pgm[header + row * 80 + e])) ==
              static_cast<int>(g.cell(uvp::CellCoord{79 - row, e}).label));
    }
  }
  const std::string yaml = slurp(d / "snapshot_final.yaml");
  CHECK(yaml.find("origin: [-20, -20, 0.0]") != std::string::npos);
  CHECK(yaml.find("frame: ned_box_x_east_y_north") != std::string::npos);
  CHECK(slurp(d / "snapshot_final.query.yaml").find("map: snapshot_final.yaml") != std::string::npos);
}

TEST_CASE("SIM-20 camera_frames.csv says what the firmware was doing at each frame", "[sim][figures][SIM-20]") {
  const World w = builtinWorld();
  RunOptions o;
  o.seed = 1;
  MissionRunner r(w, o);
  FirmwareAutonomy fw;
  const RunResult res = r.run(fw);
  REQUIRE(res.metrics.end_reason == EndReason::complete);
  const ScratchDir scratch("activity");
  const fs::path& d = scratch.path();
  writeRunOutputs(w, fw, res, d.string());
  std::ifstream csv(d / "camera_frames.csv");
  std::string line;
  std::getline(csv, line);
  CHECK(line.size() > 9);
  CHECK(line.substr(line.size() - 9) == ",activity");
  const std::set<std::string> known{"initial_scan", "holding",  "searching", "range_flight",
                                    "camera_flight", "run_approach", "run_line", "run_exit",
                                    "dwelling", "complete"};
  std::map<std::string, int> on_structure;
  std::string first;
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    const std::string activity = line.substr(line.rfind(',') + 1);
    INFO(line);
    REQUIRE(known.count(activity) == 1);
    if (first.empty()) first = activity;
    // on_structure is the 7th column.
    std::stringstream ss(line);
    std::string field;
    for (int c = 0; c < 7; ++c) std::getline(ss, field, ',');
    if (field == "1") ++on_structure[activity];
  }
  CHECK(rows == res.frames_log.size());
  CHECK(first == "initial_scan");
  int total = 0;
  for (const auto& [activity, n] : on_structure) total += n;
  CAPTURE(on_structure["run_line"], total);
  CHECK(on_structure["run_line"] * 2 > total);  // the camera works on the runs' lines

  // A test driver does not say: the column is empty.
  ScriptedCircuitAutonomy scripted(w);
  MissionRunner r2(w, o);
  const RunResult res2 = r2.run(scripted);
  REQUIRE(!res2.frames_log.empty());
  for (const FrameSample& f : res2.frames_log) REQUIRE(f.activity.empty());
}

TEST_CASE("SIM-13 histogram and risk pictures", "[sim][figures][SIM-13]") {
  const ScratchDir scratch("hist");
  const fs::path& d = scratch.path();
  writeHistogramFigure({0.9, 0.95, 1.0}, "coverage", {0.5, 0.7}, "clearance", "t", (d / "h.png").string());
  cairo_surface_t* img = cairo_image_surface_create_from_png((d / "h.png").c_str());
  REQUIRE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  CHECK(cairo_image_surface_get_width(img) == 900);
  cairo_surface_destroy(img);
  FloatLayer l;
  REQUIRE(uvp::GridGeometry::make(uvp::Vec2f(-20, -20), uvp::Vec2f(40, 40), 0.5f, l.geometry) == uvp::GridConfigError::ok);
  l.values.assign(80 * 80, 0.0f);
  l.values[79 * 80 + 79] = 2.0f;  // north-east corner cell: the maximum, dark red
  writeRiskFigure(builtinWorld(), l, (d / "risk.png").string());
  img = cairo_image_surface_create_from_png((d / "risk.png").c_str());
  REQUIRE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  const Px hot = pixel(img, static_cast<int>(30 + 39.75 * 22.5), static_cast<int>(56 + 0.25 * 22.5));
  const Px cold = pixel(img, static_cast<int>(30 + 20 * 22.5), static_cast<int>(56 + 30 * 22.5));  // (-10, 0)
  CHECK(hot.r < 160);
  CHECK(hot.g < 30);
  CHECK(cold.r == 255);
  CHECK(cold.g == 255);
  cairo_surface_destroy(img);
  CHECK_THROWS(writeHistogramFigure({}, "a", {}, "b", "t", "/nonexistent-dir/h.png"));
}

TEST_CASE("SIM-14 command line parsing", "[sim][cli][SIM-14]") {
  const CliOptions o = parseCli({"w.yaml", "--seed", "7", "--out", "d", "--noise", "harsh", "--max-time", "99",
                                 "--current", "0.1,-0.05", "--autonomy", "scripted", "--stop-on-collision"});
  CHECK(o.world_path == "w.yaml");
  CHECK(o.seed == 7);
  CHECK(o.out_dir == "d");
  CHECK(*o.noise == NoisePreset::harsh);
  CHECK(o.max_time_s == 99.0);
  CHECK(o.current_ne == V2(0.1, -0.05));
  CHECK(o.autonomy == "scripted");
  CHECK(o.stop_on_collision);
  const CliOptions c = parseCli({"--seeds", "1..10", "--shard", "2/3"});
  CHECK(c.campaign);
  CHECK(c.seed_first == 1);
  CHECK(c.seed_last == 10);
  CHECK(c.shard_index == 2);
  CHECK(c.shard_count == 3);
  CHECK(parseCli({}).autonomy == "firmware");  // the default is never a test driver
  const CliOptions t = parseCli({"--tune", "los.lookahead_m=1.5", "--tune", "max_face_flights=0"});
  REQUIRE(t.tune.size() == 2);
  CHECK(t.tune[0] == std::make_pair(std::string("los.lookahead_m"), 1.5));
  CHECK(t.tune[1] == std::make_pair(std::string("max_face_flights"), 0.0));
  for (const std::vector<std::string>& bad :
       std::vector<std::vector<std::string>>{{"--bogus"}, {"--seed"}, {"--seed", "-1"}, {"--noise", "loud"},
                                             {"--max-time", "0"}, {"--seeds", "5..1"}, {"--seeds", "3"},
                                             {"--shard", "1/2"}, {"--seeds", "1..2", "--shard", "2/2"},
                                             {"a.yaml", "b.yaml"}, {"--current", "9,9"}, {"--can", ""},
                                             {"--tune"}, {"--tune", "k"}, {"--tune", "=1"},
                                             {"--tune", "k=abc"}, {"--tune", "k=inf"}}) {
    INFO(bad[0]);
    CHECK_THROWS_AS(parseCli(bad), UsageError);
  }
}

TEST_CASE("SIM-15 shards partition the seeds", "[sim][cli][SIM-15]") {
  std::multiset<std::uint64_t> all;
  for (std::uint32_t i = 0; i < 4; ++i) {
    for (auto s : shardSeeds(3, 20, i, 4)) all.insert(s);
  }
  CHECK(all.size() == 18);
  for (std::uint64_t s = 3; s <= 20; ++s) CHECK(all.count(s) == 1);
  CHECK(shardSeeds(1, 10, 0, 1).size() == 10);
  CHECK(shardSeeds(1, 2, 3, 4).empty());
}

TEST_CASE("SIM-14 exit codes", "[sim][cli][SIM-14]") {
  const ScratchDir scratch("cli");
  const fs::path& d = scratch.path();
  CHECK(run({"--bogus"}) == 2);
  CHECK(run({"--out", d.string()}) == 2);  // no firmware autonomy linked: refused, never a silent fallback
  CHECK(run({"--autonomy", "scripted", "--can", "vcan0"}) == 2);
  // SIM-19: a test driver takes no tuning; refused, not ignored.
  CHECK(run({"--autonomy", "scripted", "--tune", "los.lookahead_m=1.5", "--quiet"}) == 2);
  std::ofstream(d / "bad.yaml") << "version: 1\nname: x\n";
  CHECK(run({(d / "bad.yaml").string(), "--autonomy", "scripted", "--quiet"}) == 2);
  CHECK(run({(d / "missing.yaml").string(), "--autonomy", "scripted", "--quiet"}) == 2);
  CHECK(run({"--autonomy", "scripted", "--quiet", "--out", (d / "one").string(), "--seed", "3"}) == 0);
  const auto j = nlohmann::json::parse(slurp(d / "one" / "metrics.json"));
  CHECK(j["seed"] == 3);
  CHECK(j["end_reason"] == "complete");
  CHECK(fs::exists(d / "one" / "map.png"));
}

TEST_CASE("SIM-15 campaign writes a summary and a histogram", "[sim][cli][SIM-15]") {
  const ScratchDir scratch("campaign");
  const fs::path& d = scratch.path();
  REQUIRE(run({"--autonomy", "scripted", "--quiet", "--out", d.string(), "--seeds", "1..5", "--shard", "1/2"}) == 0);
  const auto j = nlohmann::json::parse(slurp(d / "summary-shard-1-of-2.json"));
  REQUIRE(j["runs"].size() == 2);  // seeds 2 and 4
  CHECK(j["runs"][0]["seed"] == 2);
  CHECK(j["runs"][1]["seed"] == 4);
  CHECK(j["aggregate"]["runs"] == 2);
  CHECK(j["aggregate"]["end_reason"]["complete"] == 2);
  CHECK(j["aggregate"]["coverage"]["min"].get<double>() <= j["aggregate"]["coverage"]["max"].get<double>());
  CHECK_THAT(j["autonomy"].get<std::string>(), Catch::Matchers::Contains("test driver"));
  CHECK(fs::exists(d / "summary-shard-1-of-2_hist.png"));
  CHECK(fs::exists(d / "seed-2" / "metrics.json"));
  CHECK(fs::exists(d / "seed-4" / "metrics.json"));
}

TEST_CASE("MIS-28 harbor: turns in place go the way the camera sweeps less of the quays obliquely",
          "[sim][mission][MIS-28]") {
  // The reflex corner of harbor seed 1: each pass from one quay's run to the next turns in place
  // there. Oblique frames on structure taken turning in place (below 0.1 m/s, turning faster
  // than 5 deg/s): off (the default), on (up to kLongTurnMaxRad), and on without weighing the
  // glances at cells not yet viewed. Flown as when the rule was measured, before MIS-31: the
  // faces at the transit speed, without MIS-29's square corners or VIEW-27's fragments (with
  // them the same seed turns at the corner the same way either setting).
  const World w = loadWorldFile(test::worldsDir() + "/harbor.yaml");
  struct Flight {
    int oblique_turning = 0;
    std::uint64_t long_way_turns = 0;
  };
  auto fly = [&](float long_turn_max_rad, bool keeps_new_views) {
    uvp::ExplorerTuning t;
    t.inspection_speed_mps = 0.0f;
    t.face_run.square_corner_max_rad = 0.0f;
    t.view.fragment_reach_m = 0.0f;
    t.long_turn_max_rad = long_turn_max_rad;
    t.long_turn_keeps_new_views = keeps_new_views;
    FirmwareAutonomy fw(t, {});
    RunOptions o;
    o.seed = 1;
    MissionRunner r(w, o);
    const RunResult res = r.run(fw);
    REQUIRE(res.metrics.end_reason == EndReason::complete);
    CHECK(res.metrics.collisions == 0);
    CHECK(res.metrics.coverage >= 0.98);
    Flight f;
    for (const FrameSample& s : res.frames_log) {
      if (s.on_structure && s.axis_angle_deg > 5.0 && s.surge_mps < 0.1 &&
          std::fabs(s.yaw_rate_rad_s) > 5.0 * M_PI / 180.0) {
        ++f.oblique_turning;
      }
    }
    f.long_way_turns =
        nlohmann::json::parse(fw.diagnosticsJson())["explorer"]["long_way_turns"].get<std::uint64_t>();
    return f;
  };
  CHECK(uvp::ExplorerTuning{}.long_turn_max_rad == 0.0f);  // off by default
  const Flight off = fly(uvp::ExplorerTuning{}.long_turn_max_rad, true);
  const Flight on = fly(uvp::ExplorerTuning::kLongTurnMaxRad, true);
  const Flight unweighed = fly(uvp::ExplorerTuning::kLongTurnMaxRad, false);
  CAPTURE(off.oblique_turning, on.oblique_turning, unweighed.oblique_turning, on.long_way_turns,
          unweighed.long_way_turns);
  CHECK(off.long_way_turns == 0);
  CHECK(on.long_way_turns > 0);
  CHECK(on.oblique_turning < off.oblique_turning);
  // Unweighed, the turns that glance at what is not yet viewed go the longer way too.
  CHECK(unweighed.long_way_turns > on.long_way_turns);
  CHECK(unweighed.oblique_turning < on.oblique_turning);
}
