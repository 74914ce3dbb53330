#include "firmware/exec/fw_config.hpp"

#include <cstdio>

namespace uvp::exec {

const char* describe(ConfigError e) {
  switch (e) {
    case ConfigError::ok: return "ok";
    case ConfigError::input_too_large: return "config file larger than 16384 bytes";
    case ConfigError::line_too_long: return "line longer than 256 bytes";
    case ConfigError::missing_equals: return "expected 'key = value'";
    case ConfigError::empty_key: return "empty key before '='";
    case ConfigError::unknown_key: return "unknown key";
    case ConfigError::duplicate_key: return "key given twice";
    case ConfigError::empty_value: return "missing value after '='";
    case ConfigError::not_a_number: return "value is not a number of the key's type";
    case ConfigError::not_a_bool: return "value is not true/false/1/0";
    case ConfigError::out_of_range: return "value out of the key's range";
    case ConfigError::inconsistent: return "value inconsistent with another key";
  }
  return "unknown config error";
}

const char* describe(CmdLineError e) {
  switch (e) {
    case CmdLineError::ok: return "ok";
    case CmdLineError::unknown_option: return "unknown option";
    case CmdLineError::missing_value: return "option needs a value";
    case CmdLineError::bad_value: return "bad value";
    case CmdLineError::value_too_long: return "value too long";
    case CmdLineError::duplicate_option: return "option given twice";
    case CmdLineError::missing_can: return "--can IFACE is required (or --self-check)";
  }
  return "unknown command-line error";
}

namespace {

enum class Kind : std::uint8_t { integer, real, boolean };

// One key of the file: its type, its range and where it lands. Exactly one member pointer is set.
struct KeyDef {
  const char* name;
  Kind kind;
  double min;
  double max;
  std::int32_t FwConfig::*int_field;
  float FwConfig::*real_field;
  bool FwConfig::*bool_field;
};

constexpr KeyDef I(const char* n, double lo, double hi, std::int32_t FwConfig::*f) {
  return KeyDef{n, Kind::integer, lo, hi, f, nullptr, nullptr};
}
constexpr KeyDef R(const char* n, double lo, double hi, float FwConfig::*f) {
  return KeyDef{n, Kind::real, lo, hi, nullptr, f, nullptr};
}
constexpr KeyDef B(const char* n, bool FwConfig::*f) {
  return KeyDef{n, Kind::boolean, 0, 1, nullptr, nullptr, f};
}

// Ranges: what the executive can honour (periods within the CAN schedule, limits of the
// vehicle class). Real ranges are inclusive; a real min of 1e-3 stands for "> 0".
constexpr KeyDef kKeys[] = {
    I("commander_id", 1, 254, &FwConfig::commander_id),
    I("control_period_ms", 10, 1000, &FwConfig::control_period_ms),
    I("nav_timeout_ms", 20, 10000, &FwConfig::nav_timeout_ms),
    I("sonar_timeout_ms", 100, 60000, &FwConfig::sonar_timeout_ms),
    I("servo_status_timeout_ms", 50, 10000, &FwConfig::servo_status_timeout_ms),
    I("servo_stall_timeout_ms", 100, 60000, &FwConfig::servo_stall_timeout_ms),
    I("servo_min_recommand_interval_ms", 100, 60000, &FwConfig::servo_min_recommand_interval_ms),
    R("servo_recommand_threshold_deg", 0.0, 60.0, &FwConfig::servo_recommand_threshold_deg),
    I("planner_iterations_per_tick", 1, 100000, &FwConfig::planner_iterations_per_tick),
    I("rx_frames_per_tick", 1, 1024, &FwConfig::rx_frames_per_tick),
    I("beams_per_tick", 1, 256, &FwConfig::beams_per_tick),
    I("heartbeat_period_ms", 10, 1000, &FwConfig::heartbeat_period_ms),
    I("telemetry_period_ms", 10, 10000, &FwConfig::telemetry_period_ms),
    I("rt_priority", 0, 99, &FwConfig::rt_priority),
    B("lock_memory", &FwConfig::lock_memory),
    R("max_speed_mps", 1e-3, 3.0, &FwConfig::max_speed_mps),
    R("max_yaw_rate_deg_s", 1e-3, 180.0, &FwConfig::max_yaw_rate_deg_s),
    R("vehicle_radius_m", 1e-3, 10.0, &FwConfig::vehicle_radius_m),
    R("max_depth_m", 1e-3, 1000.0, &FwConfig::max_depth_m),
    R("sonar_min_range_m", 0.0, 100.0, &FwConfig::sonar_min_range_m),
    R("sonar_max_range_m", 1e-3, 200.0, &FwConfig::sonar_max_range_m),
    R("sonar_step_deg", 0.05, 30.0, &FwConfig::sonar_step_deg),
    R("sonar_sector_deg", 1.0, 360.0, &FwConfig::sonar_sector_deg),
    R("camera_hfov_deg", 1.0, 179.0, &FwConfig::camera_hfov_deg),
    R("camera_min_range_m", 0.0, 100.0, &FwConfig::camera_min_range_m),
    R("camera_max_range_m", 1e-3, 100.0, &FwConfig::camera_max_range_m),
    I("seed", 0, 2147483647.0, &FwConfig::seed),
};
constexpr std::size_t kKeyCount = sizeof(kKeys) / sizeof(kKeys[0]);

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }
bool isDigit(char c) { return c >= '0' && c <= '9'; }

// [b, e) trimmed of spaces.
void trim(const char*& b, const char*& e) {
  while (b < e && isSpace(*b)) ++b;
  while (e > b && isSpace(*(e - 1))) --e;
}

bool equalsToken(const char* b, const char* e, const char* word) {
  std::size_t i = 0;
  const std::size_t n = static_cast<std::size_t>(e - b);
  for (; i < n; ++i) {
    if (word[i] == '\0' || word[i] != b[i]) return false;
  }
  return word[i] == '\0';
}

// Decimal number without exponent: [+-]digits[.digits] or [+-].digits. At most 30 characters,
// so the value is exact enough and the loop bounded. Locale-independent on purpose.
bool parseReal(const char* b, const char* e, double& out) {
  if (e - b > 30 || b == e) return false;
  bool neg = false;
  if (*b == '+' || *b == '-') {
    neg = (*b == '-');
    ++b;
  }
  double v = 0.0;
  int digits = 0;
  while (b < e && isDigit(*b)) {
    v = v * 10.0 + static_cast<double>(*b - '0');
    ++b;
    ++digits;
  }
  if (b < e && *b == '.') {
    ++b;
    double scale = 0.1;
    while (b < e && isDigit(*b)) {
      v += scale * static_cast<double>(*b - '0');
      scale *= 0.1;
      ++b;
      ++digits;
    }
  }
  if (b != e || digits == 0) return false;
  out = neg ? -v : v;
  return true;
}

bool parseInteger(const char* b, const char* e, std::int64_t& out) {
  if (e - b > 12 || b == e) return false;  // 12 chars: sign + 11 digits, no int64 overflow
  bool neg = false;
  if (*b == '+' || *b == '-') {
    neg = (*b == '-');
    ++b;
  }
  if (b == e) return false;
  std::int64_t v = 0;
  while (b < e) {
    if (!isDigit(*b)) return false;
    v = v * 10 + (*b - '0');
    ++b;
  }
  out = neg ? -v : v;
  return true;
}

void copyKey(ConfigDiagnostic& diag, const char* b, const char* e) {
  std::size_t n = static_cast<std::size_t>(e - b);
  if (n > kMaxKeyChars) n = kMaxKeyChars;
  for (std::size_t i = 0; i < n; ++i) diag.key[i] = b[i];
  diag.key[n] = '\0';
}

void copyKeyName(ConfigDiagnostic& diag, const char* name) {
  std::size_t i = 0;
  for (; i < kMaxKeyChars && name[i] != '\0'; ++i) diag.key[i] = name[i];
  diag.key[i] = '\0';
}

ConfigError fail(ConfigDiagnostic& diag, ConfigError e, std::uint32_t line) {
  diag.error = e;
  diag.line = line;
  return e;
}

bool inRange(const KeyDef& k, double v) { return v >= k.min && v <= k.max; }

ConfigError cross(ConfigDiagnostic& diag, const char* key) {
  copyKeyName(diag, key);
  return fail(diag, ConfigError::inconsistent, 0);
}

}  // namespace

ConfigError validateConfig(const FwConfig& c, ConfigDiagnostic& diag) {
  for (std::size_t i = 0; i < kKeyCount; ++i) {
    const KeyDef& k = kKeys[i];
    double v = 0.0;
    if (k.kind == Kind::integer) v = static_cast<double>(c.*(k.int_field));
    if (k.kind == Kind::real) v = static_cast<double>(c.*(k.real_field));
    if (k.kind == Kind::boolean) continue;
    if (!(v == v) || !inRange(k, v)) {  // v != v: NaN
      copyKeyName(diag, k.name);
      return fail(diag, ConfigError::out_of_range, 0);
    }
  }
  // A timeout shorter than two control periods would trip on normal jitter.
  if (c.nav_timeout_ms < 2 * c.control_period_ms) return cross(diag, "nav_timeout_ms");
  if (c.sonar_timeout_ms < 2 * c.control_period_ms) return cross(diag, "sonar_timeout_ms");
  if (c.servo_status_timeout_ms < 2 * c.control_period_ms) {
    return cross(diag, "servo_status_timeout_ms");
  }
  if (c.servo_stall_timeout_ms <= c.servo_status_timeout_ms) {
    return cross(diag, "servo_stall_timeout_ms");
  }
  if (c.heartbeat_period_ms < c.control_period_ms) return cross(diag, "heartbeat_period_ms");
  if (c.telemetry_period_ms < c.control_period_ms) return cross(diag, "telemetry_period_ms");
  if (c.sonar_min_range_m >= c.sonar_max_range_m) return cross(diag, "sonar_min_range_m");
  if (c.camera_min_range_m >= c.camera_max_range_m) return cross(diag, "camera_min_range_m");
  if (c.sonar_step_deg > 0.5f * c.sonar_sector_deg) return cross(diag, "sonar_step_deg");
  diag.error = ConfigError::ok;
  return ConfigError::ok;
}

ConfigError parseConfig(const char* data, std::size_t len, FwConfig& out, ConfigDiagnostic& diag) {
  diag = ConfigDiagnostic{};
  if (len > kMaxConfigBytes) return fail(diag, ConfigError::input_too_large, 0);
  if (data == nullptr && len > 0) return fail(diag, ConfigError::input_too_large, 0);
  bool seen[kKeyCount] = {};
  std::uint32_t line_no = 0;
  std::size_t pos = 0;
  // Bound: each iteration consumes at least one byte or ends the loop.
  while (pos < len) {
    ++line_no;
    const char* line_b = data + pos;
    std::size_t n = 0;
    while (pos + n < len && data[pos + n] != '\n') ++n;
    pos += n + 1;  // past the '\n' (or past the end)
    if (n > kMaxConfigLineBytes) return fail(diag, ConfigError::line_too_long, line_no);
    const char* e = line_b + n;
    // Strip the comment.
    for (const char* p = line_b; p < e; ++p) {
      if (*p == '#') {
        e = p;
        break;
      }
    }
    const char* b = line_b;
    trim(b, e);
    if (b == e) continue;
    const char* eq = b;
    while (eq < e && *eq != '=') ++eq;
    if (eq == e) {
      copyKey(diag, b, e);
      return fail(diag, ConfigError::missing_equals, line_no);
    }
    const char* kb = b;
    const char* ke = eq;
    trim(kb, ke);
    const char* vb = eq + 1;
    const char* ve = e;
    trim(vb, ve);
    if (kb == ke) return fail(diag, ConfigError::empty_key, line_no);
    copyKey(diag, kb, ke);
    std::size_t idx = kKeyCount;
    for (std::size_t i = 0; i < kKeyCount; ++i) {
      if (equalsToken(kb, ke, kKeys[i].name)) {
        idx = i;
        break;
      }
    }
    if (idx == kKeyCount) return fail(diag, ConfigError::unknown_key, line_no);
    if (seen[idx]) return fail(diag, ConfigError::duplicate_key, line_no);
    seen[idx] = true;
    if (vb == ve) return fail(diag, ConfigError::empty_value, line_no);
    const KeyDef& k = kKeys[idx];
    switch (k.kind) {
      case Kind::boolean: {
        if (equalsToken(vb, ve, "true") || equalsToken(vb, ve, "1")) {
          out.*(k.bool_field) = true;
        } else if (equalsToken(vb, ve, "false") || equalsToken(vb, ve, "0")) {
          out.*(k.bool_field) = false;
        } else {
          return fail(diag, ConfigError::not_a_bool, line_no);
        }
        break;
      }
      case Kind::integer: {
        std::int64_t v = 0;
        if (!parseInteger(vb, ve, v)) return fail(diag, ConfigError::not_a_number, line_no);
        if (!inRange(k, static_cast<double>(v))) {
          return fail(diag, ConfigError::out_of_range, line_no);
        }
        out.*(k.int_field) = static_cast<std::int32_t>(v);
        break;
      }
      case Kind::real: {
        double v = 0.0;
        if (!parseReal(vb, ve, v)) return fail(diag, ConfigError::not_a_number, line_no);
        if (!inRange(k, v)) return fail(diag, ConfigError::out_of_range, line_no);
        out.*(k.real_field) = static_cast<float>(v);
        break;
      }
    }
  }
  diag = ConfigDiagnostic{};
  return validateConfig(out, diag);
}

const char* formatDiagnostic(const ConfigDiagnostic& diag, char* buf, std::size_t cap) {
  if (cap == 0) return buf;
  int n = 0;
  if (diag.line > 0 && diag.key[0] != '\0') {
    n = std::snprintf(buf, cap, "line %u: key '%s': %s", static_cast<unsigned>(diag.line),
                      diag.key, describe(diag.error));
  } else if (diag.line > 0) {
    n = std::snprintf(buf, cap, "line %u: %s", static_cast<unsigned>(diag.line),
                      describe(diag.error));
  } else if (diag.key[0] != '\0') {
    n = std::snprintf(buf, cap, "key '%s': %s", diag.key, describe(diag.error));
  } else {
    n = std::snprintf(buf, cap, "%s", describe(diag.error));
  }
  if (n < 0) buf[0] = '\0';
  return buf;
}

namespace {

std::size_t boundedLen(const char* s, std::size_t limit) {
  std::size_t n = 0;
  while (n <= limit && s[n] != '\0') ++n;
  return n;
}

bool sameString(const char* a, const char* b) {
  std::size_t i = 0;
  for (; i < 64 && a[i] != '\0' && a[i] == b[i]; ++i) {
  }
  return i < 64 && a[i] == b[i];
}

CmdLineError failCmd(CmdLineDiagnostic& diag, CmdLineError e, int idx) {
  diag.error = e;
  diag.arg_index = idx;
  return e;
}

}  // namespace

CmdLineError parseCommandLine(int argc, const char* const* argv, CommandLine& out,
                              CmdLineDiagnostic& diag) {
  diag = CmdLineDiagnostic{};
  bool have_can = false;
  bool have_ticks = false;
  bool have_scale = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (sameString(a, "--self-check")) {
      out.self_check = true;
    } else if (sameString(a, "--help") || sameString(a, "-h")) {
      out.help = true;
    } else if (sameString(a, "--can") || sameString(a, "--config") || sameString(a, "--ticks") ||
               sameString(a, "--time-scale")) {
      if (i + 1 >= argc) return failCmd(diag, CmdLineError::missing_value, i);
      const char* v = argv[i + 1];
      if (sameString(a, "--can")) {
        if (have_can) return failCmd(diag, CmdLineError::duplicate_option, i);
        const std::size_t n = boundedLen(v, kMaxIfaceChars);
        if (n > kMaxIfaceChars) return failCmd(diag, CmdLineError::value_too_long, i + 1);
        if (n == 0) return failCmd(diag, CmdLineError::bad_value, i + 1);
        for (std::size_t k = 0; k < n; ++k) {
          const char c = v[k];
          const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || isDigit(c) ||
                          c == '_' || c == '-' || c == '.';
          if (!ok) return failCmd(diag, CmdLineError::bad_value, i + 1);
          out.can_iface[k] = c;
        }
        out.can_iface[n] = '\0';
        have_can = true;
      } else if (sameString(a, "--config")) {
        if (out.has_config) return failCmd(diag, CmdLineError::duplicate_option, i);
        const std::size_t n = boundedLen(v, kMaxPathChars);
        if (n > kMaxPathChars) return failCmd(diag, CmdLineError::value_too_long, i + 1);
        if (n == 0) return failCmd(diag, CmdLineError::bad_value, i + 1);
        for (std::size_t k = 0; k < n; ++k) out.config_path[k] = v[k];
        out.config_path[n] = '\0';
        out.has_config = true;
      } else if (sameString(a, "--time-scale")) {
        if (have_scale) return failCmd(diag, CmdLineError::duplicate_option, i);
        std::int64_t k = 0;
        const std::size_t n = boundedLen(v, 5);
        if (n > 4 || !parseInteger(v, v + n, k) || k < 1 || k > kMaxTimeScale) {
          return failCmd(diag, CmdLineError::bad_value, i + 1);
        }
        out.time_scale = static_cast<std::int32_t>(k);
        have_scale = true;
      } else {
        if (have_ticks) return failCmd(diag, CmdLineError::duplicate_option, i);
        std::int64_t t = 0;
        const std::size_t n = boundedLen(v, 12);
        if (!parseInteger(v, v + n, t) || n > 12 || t <= 0) {
          return failCmd(diag, CmdLineError::bad_value, i + 1);
        }
        out.max_ticks = t;
        have_ticks = true;
      }
      ++i;
    } else {
      return failCmd(diag, CmdLineError::unknown_option, i);
    }
  }
  if (!have_can && !out.self_check && !out.help) return failCmd(diag, CmdLineError::missing_can, 0);
  return CmdLineError::ok;
}

}  // namespace uvp::exec
