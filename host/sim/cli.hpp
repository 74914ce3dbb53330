// uvp-sim command line, single missions and campaigns, as a library so that the firmware's
// autonomy can be registered by whoever links it (the executable's main() only registers).
//
//   uvp-sim [WORLD.yaml] [--seed N] [--out DIR] [--noise none|default|harsh] [--max-time S]
//           [--seeds A..B] [--shard i/n] [--can IFACE [--time-scale K]] [--autonomy NAME]
//           [--current N,E] [--stop-on-collision] [--quiet] [--write-fw-config FILE]
//
// Exit codes: 0 the mission(s) ran to an end and metrics were written; 2 bad input (one line on
// stderr); 1 anything else (output not writable, autonomy refused the mission).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "host/sim/autonomy.hpp"
#include "host/sim/runner.hpp"
#include "host/sim/world.hpp"

namespace uvp::sim {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CliOptions {
  std::string world_path;           // empty: built-in world
  std::uint64_t seed = 1;
  std::string out_dir = "uvp-sim-out";
  std::optional<NoisePreset> noise; // empty: default
  double max_time_s = 0.0;          // 0: scaled to the area
  bool campaign = false;            // --seeds given
  std::uint64_t seed_first = 0, seed_last = 0;
  std::uint32_t shard_index = 0, shard_count = 1;  // 0 <= index < count
  std::string can_iface;            // empty: in-process
  std::int32_t time_scale = 1;      // --can only, TEST AID: mission time = CLOCK_MONOTONIC * K
  std::string write_fw_config;      // write the firmware config for this world/seed and exit
  std::string autonomy = "firmware";
  V2 current_ne{0, 0};
  bool stop_on_collision = false;
  // --tune KEY=VALUE, in the order given: fields of the firmware's tuning (firmware_tuning.hpp).
  std::vector<std::pair<std::string, double>> tune;
  bool quiet = false;
  bool help = false;
};

// The --tune settings as a JSON object (key: value; the last setting of a key wins), as the
// campaign summary and autonomy.json record them under "tuning_overrides".
nlohmann::json tuningOverridesJson(const std::vector<std::pair<std::string, double>>& tune);

// Parses argv (argv[0] skipped). Throws UsageError with a one-line message.
CliOptions parseCli(const std::vector<std::string>& args);
std::string usageText();

// The seeds a shard runs: every shard_count-th seed of [first, last], starting at index shard_index.
std::vector<std::uint64_t> shardSeeds(std::uint64_t first, std::uint64_t last, std::uint32_t index,
                                      std::uint32_t count);

// How to make an autonomy by name. test_driver = true marks drivers that are not the firmware
// (the CLI prints that in its output so nobody mistakes their results).
struct AutonomyFactory {
  std::string name;
  bool test_driver = false;
  std::function<std::unique_ptr<Autonomy>(const World&, const CliOptions&)> make;
  // For the firmware: its uvp-fw config file text for a mission setup. When set, a single run
  // writes it to DIR/fw.conf (uvp-replay reads it) and --write-fw-config uses it.
  std::function<std::string(const MissionSetup&)> fw_config;
  // For an autonomy that takes --tune: "" when every setting is one it knows, else the message.
  // Unset: --tune is refused for this autonomy.
  std::function<std::string(const CliOptions&)> check_tune;
};
// In --can mode runCli uses the factory named kCanAutonomyName (the real protocol on SocketCAN).
inline constexpr const char* kCanAutonomyName = "can";

// Writes metrics.json, map.png, map.svg, risk.png (when the autonomy gives a risk layer),
// trajectory.csv and a map snapshot with a planning query (when it gives a grid) into dir.
void writeRunOutputs(const World& world, const Autonomy& autonomy, const RunResult& run, const std::string& dir);

struct CampaignSummary {
  nlohmann::json json;
  std::vector<Metrics> runs;
};
// Runs every seed of `seeds` (fresh autonomy per run), writes dir/seed-N/metrics.json, the
// summary JSON and the histogram picture; returns the summary. `summary_stem` e.g.
// "summary" or "summary-shard-0-of-4".
CampaignSummary runCampaign(const World& world, const CliOptions& opt, const AutonomyFactory& factory,
                            const std::vector<std::uint64_t>& seeds, const std::string& summary_stem);
// Aggregate statistics over runs (counts by end reason, coverage/clearance/views min-mean-p50...).
nlohmann::json aggregate(const std::vector<Metrics>& runs);

// The whole CLI: parse, load the world, pick the autonomy, run, write. Returns the exit code.
int runCli(int argc, char** argv, const std::vector<AutonomyFactory>& factories);

}  // namespace uvp::sim

namespace uvp::sim {
// Risk parameters written into the planning query of the final map snapshot when the autonomy
// does not tell its planner's (Autonomy::plannerRiskParams; the in-process firmware does): the
// values DESIGN.md's examples suggest, with no camera term.
inline constexpr float kSnapshotRiskGain = 1.0f;
inline constexpr float kSnapshotRiskInfluence_m = 3.0f;
}  // namespace uvp::sim
