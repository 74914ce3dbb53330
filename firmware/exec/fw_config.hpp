// Firmware configuration: the `key = value` file of `uvp-fw --config FILE` and the command line.
//
// Both parsers are pure functions over bytes: no allocation, no I/O, no locale, no exceptions,
// so they can be fuzzed directly (tests/fuzz). Work is O(length of the input); every loop is
// bounded by the input length or a fixed limit. On error the output struct may be partly
// written and must not be used; the diagnostic names the key (or option) and the line.
//
// File syntax, one setting per line:
//   # comment                 (also after a value: `rt_priority = 80  # FIFO`)
//   key = value               (spaces around '=' and at the ends are ignored)
// Values: decimal integers, decimal numbers without exponent (`0.25`, `-3`), booleans
// `true`/`false`/`1`/`0`. Unknown keys, duplicates, values out of range and cross-field
// inconsistencies are errors (a typo must not silently leave a default in force).
// Thread-safety: reentrant (no shared state).
#pragma once

#include <cstddef>
#include <cstdint>

namespace uvp::exec {

// Every tunable of the executive. Defaults are the vehicle's nominal settings.
struct FwConfig {
  std::int32_t commander_id = 1;             // only mission commands from this sender are obeyed
  std::int32_t control_period_ms = 100;      // control tick (setpoints at 10 Hz)
  std::int32_t nav_timeout_ms = 300;         // navigation silent after this -> safe stop
  std::int32_t sonar_timeout_ms = 2000;      // sonar silent after this -> safe stop
  std::int32_t servo_status_timeout_ms = 500;
  std::int32_t servo_stall_timeout_ms = 1500;
  std::int32_t servo_min_recommand_interval_ms = 2000;
  float servo_recommand_threshold_deg = 10.0f;
  std::int32_t planner_iterations_per_tick = 200;  // RRT* iterations per control tick
  std::int32_t rx_frames_per_tick = 256;     // bus frames read per tick at most
  std::int32_t beams_per_tick = 32;          // beams integrated into the map per tick at most
  std::int32_t heartbeat_period_ms = 500;    // must be <= 1000 (>= 1 Hz)
  std::int32_t telemetry_period_ms = 1000;
  std::int32_t rt_priority = 0;              // SCHED_FIFO priority 1..99; 0 = normal scheduling
  bool lock_memory = true;                   // mlockall(MCL_CURRENT | MCL_FUTURE)
  float max_speed_mps = 0.4f;                // surge setpoints never exceed this
  float max_yaw_rate_deg_s = 20.0f;
  float vehicle_radius_m = 0.8f;
  float max_depth_m = 30.0f;                 // a mission deeper than this is refused
  float sonar_min_range_m = 0.5f;
  float sonar_max_range_m = 20.0f;
  float sonar_step_deg = 1.8f;
  float sonar_sector_deg = 120.0f;
  float camera_hfov_deg = 60.0f;
  float camera_min_range_m = 0.5f;
  float camera_max_range_m = 5.0f;
  std::int32_t seed = 1;                     // planner PRNG seed (>= 0)
};

enum class ConfigError : std::uint8_t {
  ok = 0,
  input_too_large,   // more than kMaxConfigBytes
  line_too_long,     // more than kMaxConfigLineBytes on one line
  missing_equals,    // a non-comment line without '='
  empty_key,
  unknown_key,
  duplicate_key,
  empty_value,
  not_a_number,      // not a decimal integer / number of the key's type
  not_a_bool,
  out_of_range,      // outside the key's documented range
  inconsistent,      // violates a rule between keys (e.g. stall timeout <= status timeout)
};
const char* describe(ConfigError e);

inline constexpr std::size_t kMaxConfigBytes = 16384;
inline constexpr std::size_t kMaxConfigLineBytes = 256;
inline constexpr std::size_t kMaxKeyChars = 40;

// Where and why parsing stopped.
struct ConfigDiagnostic {
  ConfigError error = ConfigError::ok;
  std::uint32_t line = 0;              // 1-based; 0 for whole-file/cross-field errors
  char key[kMaxKeyChars + 1] = {};     // offending key (truncated), "" if none
};

// Parses `len` bytes (need not be NUL-terminated) on top of `out` (callers start from FwConfig{}
// so that keys not given keep their defaults), then checks the cross-field rules.
// Returns ConfigError::ok or the first error, also recorded in `diag`. O(len).
ConfigError parseConfig(const char* data, std::size_t len, FwConfig& out, ConfigDiagnostic& diag);

// Checks ranges and cross-field rules of a whole config (parseConfig calls it). O(keys).
ConfigError validateConfig(const FwConfig& cfg, ConfigDiagnostic& diag);

// Writes "line N: key 'k': <describe>" (or without line/key when absent) into buf (always
// NUL-terminated when cap > 0). Returns buf.
const char* formatDiagnostic(const ConfigDiagnostic& diag, char* buf, std::size_t cap);

// --- Command line ---------------------------------------------------------------------------
inline constexpr std::size_t kMaxIfaceChars = 15;   // IFNAMSIZ - 1
inline constexpr std::size_t kMaxPathChars = 255;
inline constexpr std::int32_t kMaxTimeScale = 1000;  // --time-scale upper bound (hal::kMaxTimeScale)

struct CommandLine {
  char can_iface[kMaxIfaceChars + 1] = {};
  char config_path[kMaxPathChars + 1] = {};
  bool has_config = false;
  bool self_check = false;
  bool help = false;
  std::int64_t max_ticks = 0;  // --ticks N: stop after N ticks (tests); 0 = run until signalled
  // --time-scale K (TEST AID, integer 1..1000): mission time = CLOCK_MONOTONIC * K, so a
  // simulator using the same K runs the mission K times faster than real time (hal/time_scaled.hpp).
  // 1 on the vehicle.
  std::int32_t time_scale = 1;
};

enum class CmdLineError : std::uint8_t {
  ok = 0,
  unknown_option,
  missing_value,     // option given as the last argument without its value
  bad_value,         // e.g. an interface name with characters outside [A-Za-z0-9_.-]
  value_too_long,    // interface name over 15 characters or path over 255
  duplicate_option,
  missing_can,       // neither --can nor --self-check/--help
};
const char* describe(CmdLineError e);

struct CmdLineDiagnostic {
  CmdLineError error = CmdLineError::ok;
  int arg_index = 0;            // argv index of the offending argument (0 if none)
};

// Parses argv[1..argc-1]. O(total argument length). argv entries must be NUL-terminated.
CmdLineError parseCommandLine(int argc, const char* const* argv, CommandLine& out,
                              CmdLineDiagnostic& diag);

}  // namespace uvp::exec
