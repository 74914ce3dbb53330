// fuzz_config: the firmware's config-file parser and command-line parser over arbitrary bytes.
//
// The whole input is, at once,
//   - a config file: parseConfig(data, size) over exactly `size` bytes (no terminator, so any read
//     past the end is an ASan report);
//   - a command line: the input split at NUL and newline bytes into at most 64 arguments (each
//     copied into its own exactly-sized heap block, so any over-read of an argument is caught),
//     after a fixed argv[0].
// Invariants:
//   - parseConfig is deterministic, and ok implies validateConfig(result) == ok; an error names a
//     line within the file (or 0) and a NUL-terminated key;
//   - formatDiagnostic always NUL-terminates within the capacity it is given (0..80);
//   - parseCommandLine ok implies --can (or --self-check/--help), an interface name of 1..15
//     characters from [A-Za-z0-9_.-], a path within 255 characters; an error's argv index is in
//     range.
// fuzz-libs: uvp_exec_logic
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "firmware/exec/fw_config.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace uvp;
using namespace uvp::exec;

namespace {

bool sameConfig(const FwConfig& a, const FwConfig& b) {
  // Field by field through the bytes is wrong (padding); compare what parsing can write.
  return a.commander_id == b.commander_id && a.control_period_ms == b.control_period_ms &&
         a.nav_timeout_ms == b.nav_timeout_ms && a.sonar_timeout_ms == b.sonar_timeout_ms &&
         a.servo_status_timeout_ms == b.servo_status_timeout_ms &&
         a.servo_stall_timeout_ms == b.servo_stall_timeout_ms &&
         a.planner_iterations_per_tick == b.planner_iterations_per_tick &&
         a.rx_frames_per_tick == b.rx_frames_per_tick && a.beams_per_tick == b.beams_per_tick &&
         a.heartbeat_period_ms == b.heartbeat_period_ms && a.lock_memory == b.lock_memory &&
         std::memcmp(&a.max_speed_mps, &b.max_speed_mps, sizeof(float)) == 0 &&
         std::memcmp(&a.sonar_max_range_m, &b.sonar_max_range_m, sizeof(float)) == 0 &&
         a.seed == b.seed;
}

void checkDiagnosticText(const ConfigDiagnostic& diag) {
  char buf[81];
  for (std::size_t cap : {std::size_t{1}, std::size_t{2}, std::size_t{7}, std::size_t{20},
                          std::size_t{81}}) {
    std::memset(buf, 'x', sizeof buf);
    const char* s = formatDiagnostic(diag, buf, cap);
    UVP_FUZZ_CHECK(s == buf);
    UVP_FUZZ_CHECK(std::memchr(buf, '\0', cap) != nullptr);
    for (std::size_t i = cap; i < sizeof buf; ++i) UVP_FUZZ_CHECK(buf[i] == 'x');  // no overrun
  }
  char none = 'y';
  (void)formatDiagnostic(diag, &none, 0);
  UVP_FUZZ_CHECK(none == 'y');
}

void configFile(const std::uint8_t* data, std::size_t size) {
  // An exactly-sized copy: the parser must not read data[size].
  std::unique_ptr<char[]> text(new char[size == 0 ? 1 : size]);
  if (size > 0) std::memcpy(text.get(), data, size);
  FwConfig a{};
  ConfigDiagnostic da{};
  const ConfigError ea = parseConfig(text.get(), size, a, da);
  FwConfig b{};
  ConfigDiagnostic db{};
  const ConfigError eb = parseConfig(text.get(), size, b, db);
  UVP_FUZZ_CHECK(ea == eb);
  UVP_FUZZ_CHECK(da.error == ea && db.error == eb && da.line == db.line);
  UVP_FUZZ_CHECK(std::memchr(da.key, '\0', sizeof da.key) != nullptr);
  UVP_FUZZ_CHECK(std::strcmp(da.key, db.key) == 0);
  UVP_FUZZ_CHECK(describe(ea) != nullptr);
  if (ea == ConfigError::ok) {
    UVP_FUZZ_CHECK(sameConfig(a, b));
    ConfigDiagnostic dv{};
    UVP_FUZZ_CHECK(validateConfig(a, dv) == ConfigError::ok);
    UVP_FUZZ_CHECK(size <= kMaxConfigBytes);
  } else {
    // A line number never exceeds the number of lines in the file.
    std::size_t lines = 1;
    for (std::size_t i = 0; i < size; ++i) lines += data[i] == '\n' ? 1u : 0u;
    UVP_FUZZ_CHECK(da.line <= lines);
  }
  checkDiagnosticText(da);
}

void commandLine(const std::uint8_t* data, std::size_t size) {
  constexpr int kMaxArgs = 64;
  std::vector<std::unique_ptr<char[]>> owned;
  std::vector<const char*> argv;
  static const char kProg[] = "uvp-fw";
  argv.push_back(kProg);
  std::size_t start = 0;
  for (std::size_t i = 0; i <= size && argv.size() < kMaxArgs; ++i) {
    if (i == size || data[i] == '\0' || data[i] == '\n') {
      const std::size_t n = i - start;
      std::unique_ptr<char[]> arg(new char[n + 1]);
      if (n > 0) std::memcpy(arg.get(), data + start, n);
      arg[n] = '\0';
      argv.push_back(arg.get());
      owned.push_back(std::move(arg));
      start = i + 1;
    }
  }
  const int argc = static_cast<int>(argv.size());
  CommandLine cl{};
  CmdLineDiagnostic diag{};
  const CmdLineError e = parseCommandLine(argc, argv.data(), cl, diag);
  UVP_FUZZ_CHECK(diag.error == e);
  UVP_FUZZ_CHECK(describe(e) != nullptr);
  if (e == CmdLineError::ok) {
    UVP_FUZZ_CHECK(cl.can_iface[0] != '\0' || cl.self_check || cl.help);
    const std::size_t n = strnlen(cl.can_iface, sizeof cl.can_iface);
    UVP_FUZZ_CHECK(n <= kMaxIfaceChars);
    for (std::size_t k = 0; k < n; ++k) {
      const char c = cl.can_iface[k];
      UVP_FUZZ_CHECK((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                     c == '_' || c == '-' || c == '.');
    }
    UVP_FUZZ_CHECK(strnlen(cl.config_path, sizeof cl.config_path) <= kMaxPathChars);
    UVP_FUZZ_CHECK(!cl.has_config || cl.config_path[0] != '\0');
    UVP_FUZZ_CHECK(cl.max_ticks >= 0);
  } else {
    UVP_FUZZ_CHECK(diag.arg_index >= 0 && diag.arg_index < argc);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  configFile(data, size);
  commandLine(data, size);
  return 0;
}
