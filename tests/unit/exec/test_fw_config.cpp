// Unit tests of the uvp-fw config file and command-line parsers (firmware/exec/sdd.md, EXE-2x).
#include <catch2/catch.hpp>

#include <cstring>
#include <string>

#include "firmware/exec/fw_config.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp::exec;

namespace {

struct Parsed {
  ConfigError err;
  FwConfig cfg;
  ConfigDiagnostic diag;
};

Parsed parse(const std::string& text) {
  Parsed p{ConfigError::ok, FwConfig{}, ConfigDiagnostic{}};
  p.err = parseConfig(text.data(), text.size(), p.cfg, p.diag);
  return p;
}

std::string message(const ConfigDiagnostic& d) {
  char buf[160];
  return formatDiagnostic(d, buf, sizeof buf);
}

}  // namespace

TEST_CASE("EXE-20 a valid file sets the given keys and leaves the others at their defaults",
          "[config][EXE-20]") {
  const auto p = parse(
      "# vehicle settings\n"
      "commander_id = 7\n"
      "  control_period_ms=50   # 20 Hz\n"
      "nav_timeout_ms = 250\r\n"
      "\n"
      "max_speed_mps = 0.75\n"
      "lock_memory = false\n"
      "rt_priority = 80");  // no final newline
  REQUIRE(p.err == ConfigError::ok);
  REQUIRE(p.cfg.commander_id == 7);
  REQUIRE(p.cfg.control_period_ms == 50);
  REQUIRE(p.cfg.nav_timeout_ms == 250);
  REQUIRE(p.cfg.max_speed_mps == Approx(0.75f));
  REQUIRE_FALSE(p.cfg.lock_memory);
  REQUIRE(p.cfg.rt_priority == 80);
  REQUIRE(p.cfg.planner_iterations_per_tick == FwConfig{}.planner_iterations_per_tick);
  REQUIRE(parse("").err == ConfigError::ok);
  REQUIRE(parse("# only comments\n\n   \n").err == ConfigError::ok);
}

TEST_CASE("EXE-21 every kind of error names its key and line", "[config][EXE-21]") {
  struct Case {
    const char* text;
    ConfigError err;
    std::uint32_t line;
    const char* key;
  };
  const Case cases[] = {
      {"commander_id = 2\nfoo_bar = 1\n", ConfigError::unknown_key, 2, "foo_bar"},
      {"\n\nrt_priority 5\n", ConfigError::missing_equals, 3, "rt_priority 5"},
      {" = 5\n", ConfigError::empty_key, 1, ""},
      {"seed = 3\nseed = 4\n", ConfigError::duplicate_key, 2, "seed"},
      {"max_speed_mps =   # nothing\n", ConfigError::empty_value, 1, "max_speed_mps"},
      {"control_period_ms = 1e2\n", ConfigError::not_a_number, 1, "control_period_ms"},
      {"control_period_ms = 100.0\n", ConfigError::not_a_number, 1, "control_period_ms"},
      {"max_speed_mps = fast\n", ConfigError::not_a_number, 1, "max_speed_mps"},
      {"max_speed_mps = nan\n", ConfigError::not_a_number, 1, "max_speed_mps"},
      {"max_speed_mps = .\n", ConfigError::not_a_number, 1, "max_speed_mps"},
      {"lock_memory = yes\n", ConfigError::not_a_bool, 1, "lock_memory"},
      {"rt_priority = 100\n", ConfigError::out_of_range, 1, "rt_priority"},
      {"commander_id = 0\n", ConfigError::out_of_range, 1, "commander_id"},
      {"max_speed_mps = -0.1\n", ConfigError::out_of_range, 1, "max_speed_mps"},
      {"seed = 99999999999\n", ConfigError::out_of_range, 1, "seed"},
      {"seed = 999999999999999999999\n", ConfigError::not_a_number, 1, "seed"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    const auto p = parse(c.text);
    REQUIRE(p.err == c.err);
    REQUIRE(p.diag.error == c.err);
    REQUIRE(p.diag.line == c.line);
    REQUIRE(std::string(p.diag.key) == c.key);
    const std::string m = message(p.diag);
    REQUIRE(m.find("line " + std::to_string(c.line)) != std::string::npos);
    REQUIRE(m.find(c.key) != std::string::npos);
    REQUIRE(m.find(describe(c.err)) != std::string::npos);
  }
}

TEST_CASE("EXE-22 cross-key rules are checked and name the key at fault", "[config][EXE-22]") {
  auto p = parse("control_period_ms = 200\nnav_timeout_ms = 300\n");
  REQUIRE(p.err == ConfigError::inconsistent);
  REQUIRE(std::string(p.diag.key) == "nav_timeout_ms");
  p = parse("servo_status_timeout_ms = 800\nservo_stall_timeout_ms = 800\n");
  REQUIRE(p.err == ConfigError::inconsistent);
  REQUIRE(std::string(p.diag.key) == "servo_stall_timeout_ms");
  p = parse("sonar_min_range_m = 25\n");
  REQUIRE(p.err == ConfigError::inconsistent);
  REQUIRE(std::string(p.diag.key) == "sonar_min_range_m");
  REQUIRE(message(p.diag).find("sonar_min_range_m") != std::string::npos);
  FwConfig bad;
  bad.heartbeat_period_ms = 2000;  // slower than 1 Hz
  ConfigDiagnostic d;
  REQUIRE(validateConfig(bad, d) == ConfigError::out_of_range);
  REQUIRE(std::string(d.key) == "heartbeat_period_ms");
  REQUIRE(validateConfig(FwConfig{}, d) == ConfigError::ok);  // defaults are consistent
}

TEST_CASE("EXE-23 oversized input and lines are refused, not truncated", "[config][EXE-23]") {
  std::string big(kMaxConfigBytes + 1, '#');
  REQUIRE(parse(big).err == ConfigError::input_too_large);
  std::string longline = "seed = 1 #" + std::string(300, 'x') + "\n";
  const auto p = parse("seed = 2\n" + longline);
  REQUIRE(p.err == ConfigError::line_too_long);
  REQUIRE(p.diag.line == 2u);
  // Embedded NUL bytes are just bad characters, not the end of the input.
  const char nul_text[] = "seed = 1\0\nrt_priority = 5\n";
  FwConfig cfg;
  ConfigDiagnostic d;
  REQUIRE(parseConfig(nul_text, sizeof nul_text - 1, cfg, d) == ConfigError::not_a_number);
  REQUIRE(d.line == 1u);
}

TEST_CASE("EXE-24 parsing does not allocate", "[config][EXE-24]") {
  const std::string text = "commander_id = 9\nmax_speed_mps = 1.25\nbogus = 1\n";
  FwConfig cfg;
  ConfigDiagnostic d;
  char buf[128];
  UVP_REQUIRE_NO_ALLOCATIONS({
    (void)parseConfig(text.data(), text.size(), cfg, d);
    (void)formatDiagnostic(d, buf, sizeof buf);
  });
  REQUIRE(d.error == ConfigError::unknown_key);
}

TEST_CASE("EXE-25 the command line: --can, --config, --self-check and their errors",
          "[config][EXE-25]") {
  {
    const char* argv[] = {"uvp-fw", "--can", "vcan0", "--config", "/etc/uvp/fw.conf"};
    CommandLine cl;
    CmdLineDiagnostic d;
    REQUIRE(parseCommandLine(5, argv, cl, d) == CmdLineError::ok);
    REQUIRE(std::string(cl.can_iface) == "vcan0");
    REQUIRE(cl.has_config);
    REQUIRE(std::string(cl.config_path) == "/etc/uvp/fw.conf");
  }
  {
    const char* argv[] = {"uvp-fw", "--self-check"};
    CommandLine cl;
    CmdLineDiagnostic d;
    REQUIRE(parseCommandLine(2, argv, cl, d) == CmdLineError::ok);
    REQUIRE(cl.self_check);
  }
  struct Case {
    std::initializer_list<const char*> args;
    CmdLineError err;
    int idx;
  };
  const Case cases[] = {
      {{"uvp-fw"}, CmdLineError::missing_can, 0},
      {{"uvp-fw", "--can"}, CmdLineError::missing_value, 1},
      {{"uvp-fw", "--can", "averyveryverylongname0"}, CmdLineError::value_too_long, 2},
      {{"uvp-fw", "--can", "vcan 0"}, CmdLineError::bad_value, 2},
      {{"uvp-fw", "--can", ""}, CmdLineError::bad_value, 2},
      {{"uvp-fw", "--can", "can0", "--can", "can1"}, CmdLineError::duplicate_option, 3},
      {{"uvp-fw", "--can", "can0", "--bitrate", "500000"}, CmdLineError::unknown_option, 3},
      {{"uvp-fw", "--can", "can0", "--ticks", "-3"}, CmdLineError::bad_value, 4},
      {{"uvp-fw", "--can", "can0", "--ticks", "12x"}, CmdLineError::bad_value, 4},
  };
  for (const Case& c : cases) {
    const char* argv[8];
    int argc = 0;
    for (const char* a : c.args) argv[argc++] = a;
    CommandLine cl;
    CmdLineDiagnostic d;
    INFO(argc);
    REQUIRE(parseCommandLine(argc, argv, cl, d) == c.err);
    REQUIRE(d.arg_index == c.idx);
    REQUIRE(std::strlen(describe(c.err)) > 0);
  }
}
