#include "host/sim/cli.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "host/common/snapshot_files.hpp"
#include "host/sim/figures.hpp"

namespace uvp::sim {

namespace {

std::uint64_t parseU64(const std::string& flag, const std::string& v) {
  if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || v.size() > 19) {
    throw UsageError(flag + ": expected a non-negative integer, got '" + v + "'");
  }
  return std::stoull(v);
}

double parseDouble(const std::string& flag, const std::string& v) {
  std::size_t pos = 0;
  double d = 0;
  try {
    d = std::stod(v, &pos);
  } catch (const std::exception&) {
    throw UsageError(flag + ": expected a number, got '" + v + "'");
  }
  if (pos != v.size() || !std::isfinite(d)) throw UsageError(flag + ": expected a number, got '" + v + "'");
  return d;
}

}  // namespace

nlohmann::json tuningOverridesJson(const std::vector<std::pair<std::string, double>>& tune) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& t : tune) out[t.first] = t.second;
  return out;
}

std::string usageText() {
  return "usage: uvp-sim [WORLD.yaml] [--seed N] [--out DIR] [--noise none|default|harsh]\n"
         "               [--max-time S] [--seeds A..B] [--shard i/n] [--can IFACE [--time-scale K]]\n"
         "               [--autonomy NAME] [--current N,E] [--stop-on-collision] [--quiet]\n"
         "               [--write-fw-config FILE] [--tune KEY=VALUE ...]\n"
         "  WORLD.yaml  world file (../shared/worlds/FORMAT.md); default: built-in single-block\n"
         "  --seeds A..B  campaign over seeds A to B inclusive; --shard i/n runs every n-th (0 <= i < n)\n"
         "  --autonomy    'firmware' (default) or a test driver such as 'scripted'\n"
         "  --current N,E constant water current [m/s]\n"
         "  --can IFACE   play navigation, sonar head and commander on SocketCAN IFACE for a\n"
         "                separately running uvp-fw (same --time-scale K on both; K > 1 is a test aid)\n"
         "  --write-fw-config FILE  write the uvp-fw config for this world and seed, then exit\n"
         "  --tune KEY=VALUE  set one field of the in-process firmware's tuning (repeatable; an\n"
         "                unknown key is refused with the list of keys), for sensitivity campaigns\n";
}

CliOptions parseCli(const std::vector<std::string>& a) {
  CliOptions o;
  bool have_shard = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string& f = a[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= a.size()) throw UsageError(f + ": missing value");
      return a[++i];
    };
    if (f == "--help" || f == "-h") {
      o.help = true;
    } else if (f == "--seed") {
      o.seed = parseU64(f, value());
    } else if (f == "--out") {
      o.out_dir = value();
      if (o.out_dir.empty()) throw UsageError("--out: empty directory name");
    } else if (f == "--noise") {
      const std::string v = value();
      NoisePreset p;
      if (!parseNoisePreset(v, p)) throw UsageError("--noise: expected none, default or harsh, got '" + v + "'");
      o.noise = p;
    } else if (f == "--max-time") {
      o.max_time_s = parseDouble(f, value());
      if (!(o.max_time_s > 0)) throw UsageError("--max-time: must be > 0 seconds");
    } else if (f == "--seeds") {
      const std::string v = value();
      const auto dots = v.find("..");
      if (dots == std::string::npos) throw UsageError("--seeds: expected A..B, got '" + v + "'");
      o.seed_first = parseU64(f, v.substr(0, dots));
      o.seed_last = parseU64(f, v.substr(dots + 2));
      if (o.seed_last < o.seed_first) throw UsageError("--seeds: B must be >= A in A..B");
      if (o.seed_last - o.seed_first >= 1000000) throw UsageError("--seeds: at most 1000000 seeds");
      o.campaign = true;
    } else if (f == "--shard") {
      const std::string v = value();
      const auto slash = v.find('/');
      if (slash == std::string::npos) throw UsageError("--shard: expected i/n, got '" + v + "'");
      const std::uint64_t idx = parseU64(f, v.substr(0, slash));
      const std::uint64_t n = parseU64(f, v.substr(slash + 1));
      if (n == 0 || idx >= n || n > 100000) throw UsageError("--shard: need 0 <= i < n, got '" + v + "'");
      o.shard_index = static_cast<std::uint32_t>(idx);
      o.shard_count = static_cast<std::uint32_t>(n);
      have_shard = true;
    } else if (f == "--can") {
      o.can_iface = value();
      if (o.can_iface.empty() || o.can_iface.size() >= 16) {
        throw UsageError("--can: interface name must have 1 to 15 characters");
      }
    } else if (f == "--time-scale") {
      const std::uint64_t k = parseU64(f, value());
      if (k < 1 || k > 1000) throw UsageError("--time-scale: expected an integer 1..1000");
      o.time_scale = static_cast<std::int32_t>(k);
    } else if (f == "--write-fw-config") {
      o.write_fw_config = value();
      if (o.write_fw_config.empty()) throw UsageError("--write-fw-config: empty file name");
    } else if (f == "--autonomy") {
      o.autonomy = value();
    } else if (f == "--current") {
      const std::string v = value();
      const auto comma = v.find(',');
      if (comma == std::string::npos) throw UsageError("--current: expected N,E in m/s, got '" + v + "'");
      o.current_ne = V2(parseDouble(f, v.substr(0, comma)), parseDouble(f, v.substr(comma + 1)));
      if (o.current_ne.norm() > 2.0) throw UsageError("--current: more than 2 m/s is not a plausible current");
    } else if (f == "--tune") {
      const std::string v = value();
      const auto eq = v.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw UsageError("--tune: expected KEY=VALUE, got '" + v + "'");
      }
      o.tune.emplace_back(v.substr(0, eq), parseDouble("--tune " + v.substr(0, eq), v.substr(eq + 1)));
    } else if (f == "--stop-on-collision") {
      o.stop_on_collision = true;
    } else if (f == "--quiet" || f == "-q") {
      o.quiet = true;
    } else if (!f.empty() && f[0] == '-') {
      throw UsageError("unknown option '" + f + "' (try --help)");
    } else {
      if (!o.world_path.empty()) throw UsageError("more than one world file given ('" + o.world_path + "', '" + f + "')");
      o.world_path = f;
    }
  }
  if (have_shard && !o.campaign) throw UsageError("--shard needs --seeds A..B");
  if (o.time_scale != 1 && o.can_iface.empty()) throw UsageError("--time-scale needs --can IFACE");
  if (o.campaign && !o.can_iface.empty()) throw UsageError("--can runs one mission: no --seeds");
  return o;
}

std::vector<std::uint64_t> shardSeeds(std::uint64_t first, std::uint64_t last, std::uint32_t index,
                                      std::uint32_t count) {
  std::vector<std::uint64_t> out;
  if (count == 0) return out;
  for (std::uint64_t s = first + index; s <= last && s >= first; s += count) out.push_back(s);
  return out;
}

void writeRunOutputs(const World& world, const Autonomy& autonomy, const RunResult& run, const std::string& dir) {
  std::filesystem::create_directories(dir);
  writeMetricsJson(run.metrics, dir + "/metrics.json");
  MapFigureData d;
  d.grid = autonomy.labelGrid();
  d.selected = autonomy.selectedViewpoints();
  d.discarded = autonomy.discardedViewpoints();
  d.planned_path = autonomy.plannedPath();
  d.run = &run;
  writeMapFigure(world, d, dir + "/map.png");
  writeMapFigure(world, d, dir + "/map.svg");
  FloatLayer risk;
  if (autonomy.riskLayer(risk)) writeRiskFigure(world, risk, dir + "/risk.png");
  writeTrajectoryCsv(run, dir + "/trajectory.csv");
  writeCameraFramesCsv(run, dir + "/camera_frames.csv");
  writeStepTimesCsv(run, dir + "/cycle_us.csv");
  (void)autonomy.writeBusLog(dir + "/bus.log");  // only autonomies that speak CAN have one
  {
    std::ofstream diag(dir + "/autonomy.json");
    diag << autonomy.diagnosticsJson() << "\n";
  }
  if (d.grid && d.grid->configured() && !run.trajectory.empty()) {
    // Planning query: from where the mission ended back to where it started (the return leg).
    const auto& end = run.trajectory.back().nav_ne;
    const auto& start = run.trajectory.front().nav_ne;
    RiskParams planner_cost;
    if (!autonomy.plannerRiskParams(planner_cost)) {
      planner_cost.vehicle_radius_m = static_cast<float>(world.vehicle.radius_m);
      planner_cost.risk_gain = kSnapshotRiskGain;
      planner_cost.influence_m = kSnapshotRiskInfluence_m;
    }
    host::writeSnapshotFiles(*d.grid, dir, "snapshot_final",
                             host::planningQuery(Vec2f(static_cast<float>(end.x()), static_cast<float>(end.y())),
                                                 Vec2f(static_cast<float>(start.x()), static_cast<float>(start.y())),
                                                 planner_cost));
  }
}

namespace {
nlohmann::json stats(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return nullptr;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  return {{"min", v.front()}, {"mean", sum / static_cast<double>(v.size())}, {"p50", v[(v.size() - 1) / 2]}, {"max", v.back()}};
}
}  // namespace

nlohmann::json aggregate(const std::vector<Metrics>& runs) {
  nlohmann::json j;
  j["runs"] = runs.size();
  int by[4] = {0, 0, 0, 0};
  int collisions = 0;
  std::int64_t heap_max = 0;
  std::vector<double> cov, views, clear, path, time, p99;
  for (const auto& m : runs) {
    by[static_cast<int>(m.end_reason)]++;
    collisions += m.collisions;
    heap_max = std::max(heap_max, m.heap_allocs_after_init);
    cov.push_back(m.coverage);
    views.push_back(m.views_within_5deg);
    clear.push_back(m.min_clearance_m);
    path.push_back(m.path_length_m);
    time.push_back(m.mission_time_s);
    p99.push_back(m.cycle_us.p99);
  }
  j["end_reason"] = {{"complete", by[0]}, {"timeout", by[1]}, {"fault", by[2]}, {"collision", by[3]}};
  j["collisions_total"] = collisions;
  j["coverage"] = stats(cov);
  j["views_within_5deg"] = stats(views);
  j["min_clearance_m"] = stats(clear);
  j["path_length_m"] = stats(path);
  j["mission_time_s"] = stats(time);
  j["cycle_us_p99"] = stats(p99);
  j["heap_allocs_after_init_max"] = heap_max;
  return j;
}

CampaignSummary runCampaign(const World& world, const CliOptions& opt, const AutonomyFactory& factory,
                            const std::vector<std::uint64_t>& seeds, const std::string& summary_stem) {
  CampaignSummary out;
  std::filesystem::create_directories(opt.out_dir);
  nlohmann::json runs = nlohmann::json::array();
  const auto wall0 = std::chrono::steady_clock::now();
  double sim_total = 0;
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    RunOptions ro;
    ro.seed = seeds[k];
    ro.noise = opt.noise.value_or(NoisePreset::default_noise);
    ro.max_time_s = opt.max_time_s;
    ro.current_ne = opt.current_ne;
    ro.stop_on_collision = opt.stop_on_collision;
    std::unique_ptr<Autonomy> a = factory.make(world, opt);
    MissionRunner runner(world, ro);
    const RunResult r = runner.run(*a);
    const std::string dir = opt.out_dir + "/seed-" + std::to_string(seeds[k]);
    std::filesystem::create_directories(dir);
    writeMetricsJson(r.metrics, dir + "/metrics.json");
    sim_total += r.metrics.mission_time_s;
    runs.push_back(toJson(r.metrics));
    out.runs.push_back(r.metrics);
    if (!opt.quiet) {
      std::cerr << "[uvp-sim] campaign " << (k + 1) << "/" << seeds.size() << " seed " << seeds[k] << ": "
                << endReasonName(r.metrics.end_reason) << " coverage " << r.metrics.coverage << " collisions "
                << r.metrics.collisions << " (" << r.wall_time_s << " s wall)\n";
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  nlohmann::json& j = out.json;
  j["world"] = world.name;
  j["world_source"] = world.source;
  j["autonomy"] = factory.name + (factory.test_driver ? " (test driver, not the firmware)" : "");
  j["noise"] = noisePresetName(opt.noise.value_or(NoisePreset::default_noise));
  j["seeds"] = {opt.seed_first, opt.seed_last};
  j["shard"] = std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count);
  if (!opt.tune.empty()) j["tuning_overrides"] = tuningOverridesJson(opt.tune);
  j["runs"] = runs;
  j["aggregate"] = aggregate(out.runs);
  j["wall_time_s"] = wall;
  j["sim_time_s"] = sim_total;
  const std::string path = opt.out_dir + "/" + summary_stem + ".json";
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error(path + ": write failed");
  std::vector<double> cov, clear;
  for (const auto& m : out.runs) {
    cov.push_back(m.coverage);
    clear.push_back(m.min_clearance_m);
  }
  writeHistogramFigure(cov, "coverage", clear, "min clearance [m]",
                       world.name + " campaign, " + std::to_string(out.runs.size()) + " runs (" + j["autonomy"].get<std::string>() + ")",
                       opt.out_dir + "/" + summary_stem + "_hist.png");
  return out;
}

int runCli(int argc, char** argv, const std::vector<AutonomyFactory>& factories) {
  CliOptions opt;
  World world;
  const AutonomyFactory* factory = nullptr;
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    opt = parseCli(args);
    if (opt.help) {
      std::cout << usageText();
      return 0;
    }
    const std::string wanted = opt.can_iface.empty() ? opt.autonomy : std::string(kCanAutonomyName);
    for (const auto& f : factories) {
      if (f.name == wanted) factory = &f;
    }
    if (!factory && !opt.can_iface.empty()) {
      throw UsageError("--can: the SocketCAN mode is not linked into this build");
    }
    if (!factory) {
      std::string names;
      for (const auto& f : factories) names += (names.empty() ? "" : ", ") + f.name;
      throw UsageError("--autonomy: '" + opt.autonomy + "' is not linked into this build (available: " +
                       (names.empty() ? "none" : names) + ")");
    }
    if (!opt.tune.empty()) {
      if (!factory->check_tune) {
        throw UsageError("--tune: autonomy '" + factory->name +
                         "' takes no tuning (only the in-process firmware does)");
      }
      const std::string why = factory->check_tune(opt);
      if (!why.empty()) throw UsageError(why);
    }
    world = opt.world_path.empty() ? builtinWorld() : loadWorldFile(opt.world_path);
  } catch (const UsageError& e) {
    std::cerr << "uvp-sim: " << e.what() << "\n";
    return 2;
  } catch (const WorldError& e) {
    std::cerr << "uvp-sim: " << e.what() << "\n";
    return 2;
  }

  try {
    if (factory->test_driver && !opt.quiet) {
      std::cerr << "[uvp-sim] autonomy: " << factory->name << " -- a TEST DRIVER, not the firmware\n";
    }
    if (opt.campaign) {
      const auto seeds = shardSeeds(opt.seed_first, opt.seed_last, opt.shard_index, opt.shard_count);
      const std::string stem = opt.shard_count > 1 ? "summary-shard-" + std::to_string(opt.shard_index) + "-of-" +
                                                         std::to_string(opt.shard_count)
                                                   : "summary";
      const CampaignSummary s = runCampaign(world, opt, *factory, seeds, stem);
      std::cout << opt.out_dir << "/" << stem << ".json\n";
      return 0;
    }
    RunOptions ro;
    ro.seed = opt.seed;
    ro.noise = opt.noise.value_or(NoisePreset::default_noise);
    ro.max_time_s = opt.max_time_s;
    ro.current_ne = opt.current_ne;
    ro.stop_on_collision = opt.stop_on_collision;
    if (!opt.write_fw_config.empty()) {
      if (!factory->fw_config) throw UsageError("--write-fw-config: autonomy '" + factory->name + "' has no firmware config");
      std::ofstream f(opt.write_fw_config);
      f << factory->fw_config(MissionRunner(world, ro).setup());
      if (!f) throw std::runtime_error(opt.write_fw_config + ": cannot write");
      return 0;
    }
    auto last_print = std::chrono::steady_clock::now();
    if (!opt.quiet) {
      ro.progress_interval_s = 10.0;
      ro.progress = [&last_print](double t, double cov, double path) {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_print < std::chrono::seconds(1)) return;
        last_print = now;
        std::cerr << "[uvp-sim] t=" << static_cast<long>(t) << " s coverage " << static_cast<int>(100 * cov)
                  << "% path " << static_cast<long>(path) << " m\n";
      };
    }
    std::unique_ptr<Autonomy> a = factory->make(world, opt);
    MissionRunner runner(world, ro);
    const RunResult r = runner.run(*a);
    writeRunOutputs(world, *a, r, opt.out_dir);
    if (factory->fw_config) {
      // The firmware's configuration beside bus.log, so that uvp-replay can reproduce the run.
      std::ofstream f(opt.out_dir + "/fw.conf");
      f << factory->fw_config(runner.setup());
      if (!f) throw std::runtime_error(opt.out_dir + "/fw.conf: cannot write");
    }
    const Metrics& m = r.metrics;
    std::cerr << "[uvp-sim] " << world.name << " seed " << m.seed << ": " << endReasonName(m.end_reason) << " ("
              << r.message << ") after " << m.mission_time_s << " s simulated in " << r.wall_time_s
              << " s wall; coverage " << m.coverage << ", collisions " << m.collisions << "\n";
    std::cout << "metrics: " << opt.out_dir << "/metrics.json\nfigure:  " << opt.out_dir << "/map.png\n";
    return r.started ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "uvp-sim: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace uvp::sim
