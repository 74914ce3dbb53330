// uvp-replay: feeds a recorded candump log through the flight firmware offline and reproduces
// its map and figures (host/replay/sdd.md).
//
//   uvp-replay BUS.LOG --out DIR [--world W.yaml] [--config FILE] [--seed N] [--quiet]
//
// Firmware configuration: --config FILE (uvp-fw's key = value file), else fw.conf beside the log
// when it exists (uvp-sim writes one), else uvp-fw's defaults; --seed N overrides the planner
// seed. Outputs in DIR: map.png, map.svg, risk.png (when the risk map exists), the final map
// snapshot (snapshot_final.{pgm,labels.pgm,yaml,query.yaml}) and replay.json (counts). The true
// outline is drawn only with --world; a log carries no ground truth, so there are no metrics.
// Exit: 0 replayed and written; 2 bad input (one line on stderr); 1 anything else.
#include <cmath>
#include <filesystem>
#include <limits>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "firmware/exec/fw_config.hpp"
#include "host/common/snapshot_files.hpp"
#include "host/replay/replay.hpp"
#include "host/sim/camera.hpp"
#include "host/sim/cli.hpp"
#include "host/sim/figures.hpp"
#include "host/sim/world.hpp"

namespace {

using namespace uvp;

struct Options {
  std::string log_path, out_dir, world_path, config_path;
  bool has_seed = false;
  std::uint64_t seed = 0;
  bool quiet = false;
};

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* kUsage =
    "usage: uvp-replay BUS.LOG --out DIR [--world W.yaml] [--config FILE] [--seed N] [--quiet]\n";

Options parseArgs(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw BadInput(a + ": missing value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (a == "--out") {
      o.out_dir = value();
    } else if (a == "--world") {
      o.world_path = value();
    } else if (a == "--config") {
      o.config_path = value();
    } else if (a == "--seed") {
      const std::string v = value();
      if (v.empty() || v.size() > 10 || v.find_first_not_of("0123456789") != std::string::npos) {
        throw BadInput("--seed: expected a non-negative integer, got '" + v + "'");
      }
      o.seed = std::stoull(v);
      o.has_seed = true;
    } else if (a == "--quiet" || a == "-q") {
      o.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      throw BadInput("unknown option '" + a + "' (try --help)");
    } else {
      if (!o.log_path.empty()) throw BadInput("more than one log given ('" + o.log_path + "', '" + a + "')");
      o.log_path = a;
    }
  }
  if (o.log_path.empty()) throw BadInput("no log file given (usage: uvp-replay BUS.LOG --out DIR)");
  if (o.out_dir.empty()) throw BadInput("--out DIR is required");
  return o;
}

exec::FwConfig loadConfig(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw BadInput("--config " + path + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  exec::FwConfig cfg;
  exec::ConfigDiagnostic diag;
  if (exec::parseConfig(text.data(), text.size(), cfg, diag) != exec::ConfigError::ok) {
    char msg[160];
    throw BadInput(path + ": " + exec::formatDiagnostic(diag, msg, sizeof msg));
  }
  return cfg;
}

// A world with no structures over the firmware's mission box: the figures' frame when no world
// file is given (nothing of any ground truth is drawn then).
sim::World boxWorld(const Grid& grid, const std::string& name) {
  sim::World w;
  w.source = "<log>";
  w.name = name;
  if (grid.configured()) {
    const GridGeometry& g = grid.geometry();
    w.area_origin_ne = sim::V2(g.origin_ne.x(), g.origin_ne.y());
    w.area_size_ne = sim::V2(g.cells_north * g.resolution_m, g.cells_east * g.resolution_m);
    w.resolution_m = g.resolution_m;
  } else {
    w.area_size_ne = sim::V2(10.0, 10.0);
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  exec::FwConfig cfg;
  std::string config_source = "uvp-fw defaults";
  sim::World world;
  bool have_world = false;
  try {
    opt = parseArgs(argc, argv);
    if (!std::filesystem::is_regular_file(opt.log_path)) throw BadInput(opt.log_path + ": no such log file");
    if (!opt.config_path.empty()) {
      cfg = loadConfig(opt.config_path);
      config_source = opt.config_path;
    } else {
      const std::filesystem::path beside = std::filesystem::path(opt.log_path).parent_path() / "fw.conf";
      if (std::filesystem::is_regular_file(beside)) {
        cfg = loadConfig(beside.string());
        config_source = beside.string() + " (beside the log)";
      }
    }
    cfg.lock_memory = false;
    if (opt.has_seed) cfg.seed = static_cast<std::int32_t>(opt.seed & 0x7fffffff);
    if (!opt.world_path.empty()) {
      world = sim::loadWorldFile(opt.world_path);
      have_world = true;
    }
  } catch (const BadInput& e) {
    std::cerr << "uvp-replay: " << e.what() << "\n";
    return 2;
  } catch (const sim::WorldError& e) {
    std::cerr << "uvp-replay: " << e.what() << "\n";
    return 2;
  }

  try {
    replay::Replayer r;
    std::string err;
    if (!r.setConfig(cfg, err)) {
      std::cerr << "uvp-replay: " << config_source << ": " << err << "\n";
      return 2;
    }
    if (!r.replayFile(opt.log_path, err)) {
      std::cerr << "uvp-replay: " << err << "\n";
      return 2;
    }
    const replay::ReplayStats& s = r.stats();
    if (s.frames == 0) {
      std::cerr << "uvp-replay: " << opt.log_path << ": no CAN frame in the log (" << s.bad_lines
                << " bad lines)\n";
      return 2;
    }
    if (!have_world) world = boxWorld(r.grid(), "replay of " + std::filesystem::path(opt.log_path).filename().string());

    std::filesystem::create_directories(opt.out_dir);
    sim::MapFigureData d;
    d.grid = r.configured() ? &r.grid() : nullptr;
    d.selected = r.selectedViewpoints();
    d.discarded = r.discardedViewpoints();
    d.planned_path = r.plannedPath();
    sim::writeMapFigure(world, d, opt.out_dir + "/map.png");
    sim::writeMapFigure(world, d, opt.out_dir + "/map.svg");
    sim::FloatLayer risk;
    const bool have_risk = r.riskLayer(risk);
    if (have_risk) sim::writeRiskFigure(world, risk, opt.out_dir + "/risk.png");
    const auto& track = r.navTrack();
    if (r.configured() && !track.empty()) {
      const Vec2f end(track.back().north_m, track.back().east_m);
      const Vec2f start(track.front().north_m, track.front().east_m);
      host::writeSnapshotFiles(r.grid(), opt.out_dir, "snapshot_final",
                               host::planningQuery(end, start, r.plannerRiskParams()));
    }

    nlohmann::json j;
    j["log"] = opt.log_path;
    j["config"] = config_source;
    j["world"] = have_world ? opt.world_path : "";
    j["lines"] = s.lines;
    j["bad_lines"] = s.bad_lines;
    j["first_bad_line"] = s.first_bad_line;
    j["frames"] = s.frames;
    j["injected"] = s.injected;
    j["inject_refused"] = s.inject_refused;
    j["unknown_ids"] = s.unknown_ids;
    j["time_went_back"] = s.time_went_back;
    j["firmware_frames_recorded"] = s.firmware_frames;
    j["firmware_frames_replayed"] = s.replayed_frames;
    j["firmware_frames_matching"] = s.matching_frames;
    nlohmann::json per = nlohmann::json::object();
    for (std::size_t k = 0; k < proto::kMessageCount; ++k) {
      if (s.recorded_by_msg[k] == 0) continue;
      per[proto::kMessages[k].name] = {{"recorded", s.recorded_by_msg[k]}, {"matching", s.matching_by_msg[k]}};
    }
    j["firmware_frames_by_message"] = per;
    if (s.diverged) {
      j["first_mismatch"] = {{"time_s", static_cast<double>(s.first_mismatch_us) * 1e-6},
                             {"id", s.first_mismatch_id}};
    }
    j["ticks"] = s.ticks;
    j["log_span_s"] = static_cast<double>(s.last_us - s.first_us) * 1e-6;
    j["final_state"] = exec::describe(r.state());
    j["camera_frames"] = r.cameraFrames();
    j["nav_samples"] = track.size();
    if (r.configured()) {
      std::int64_t by[kCellLabelCount] = {};
      const Grid& g = r.grid();
      for (std::int32_t i = 0; i < g.geometry().cellCount(); ++i) {
        by[static_cast<int>(g.label(g.geometry().coordOf(i)))]++;
      }
      nlohmann::json labels = nlohmann::json::object();
      for (int l = 0; l < kCellLabelCount; ++l) labels[labelName(static_cast<CellLabel>(l))] = by[l];
      j["cell_labels"] = labels;
    }
    if (have_world && track.size() >= 2) {
      // The log carries no ground truth: these come from the REPORTED (drifting) navigation
      // against the world's true structures, an estimate of the simulator's own metrics.
      const sim::Scene scene(world.polygons());
      sim::CameraCoverage camera(world, scene);
      const std::int64_t frame_period_us = static_cast<std::int64_t>(1e6 / world.camera.frame_hz);
      std::int64_t next_frame = track.front().time_us + frame_period_us;
      double path_m = 0.0, min_clear = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < track.size(); ++i) {
        const NavState& n = track[i];
        const sim::V2 p(n.north_m, n.east_m);
        if (i > 0) path_m += (p - sim::V2(track[i - 1].north_m, track[i - 1].east_m)).norm();
        min_clear = std::min(min_clear, scene.clearance(p, world.vehicle.radius_m));
        for (int guard = 0; guard < 1000 && n.time_us >= next_frame; ++guard) {
          camera.frame(p, n.yaw_rad, n.depth_m);
          next_frame += frame_period_us;
        }
      }
      nlohmann::json t;
      t["note"] = "from the reported navigation in the log, not ground truth";
      t["coverage"] = camera.coverage();
      t["views_within_5deg"] = camera.framesOnStructure() > 0
                                   ? static_cast<double>(camera.framesSquare()) / camera.framesOnStructure()
                                   : 0.0;
      t["path_length_m"] = path_m;
      t["min_clearance_m"] = std::isfinite(min_clear) ? nlohmann::json(min_clear) : nlohmann::json(nullptr);
      t["camera_frames"] = camera.frames();
      j["track_metrics"] = t;
    }
    {
      std::ofstream f(opt.out_dir + "/replay.json");
      f << j.dump(2) << "\n";
      if (!f) throw std::runtime_error(opt.out_dir + "/replay.json: write failed");
    }
    if (!opt.quiet) {
      std::cerr << "[uvp-replay] " << s.frames << " frames (" << s.bad_lines << " bad lines skipped), "
                << s.injected << " injected, " << s.ticks << " ticks; firmware frames "
                << s.matching_frames << "/" << s.firmware_frames << " identical to the recording; final state "
                << exec::describe(r.state()) << "\n";
    }
    std::cout << "map:    " << opt.out_dir << "/map.png\nreplay: " << opt.out_dir << "/replay.json\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "uvp-replay: " << e.what() << "\n";
    return 1;
  }
}
