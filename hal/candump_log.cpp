#include "hal/candump_log.hpp"

#include <cstring>

namespace uvp::hal {

const char* describe(LogStatus status) {
  switch (status) {
    case LogStatus::ok: return "ok";
    case LogStatus::end: return "end of log";
    case LogStatus::malformed: return "malformed line";
    case LogStatus::unsupported: return "unsupported frame kind (RTR or error frame)";
    case LogStatus::too_small: return "buffer too small";
    case LogStatus::io_error: return "I/O error";
  }
  return "unknown log status";
}

namespace {

constexpr char kHex[] = "0123456789ABCDEF";
constexpr std::uint32_t kErrFlag = 0x20000000u;  // CAN_ERR_FLAG in candump's id field

// Small bounded writer into a caller buffer.
struct Out {
  char* p;
  std::size_t cap;
  std::size_t n = 0;
  bool ok = true;
  void put(char c) {
    if (n + 1 >= cap) {
      ok = false;
      return;
    }
    p[n++] = c;
  }
  void hex(std::uint32_t v, int digits) {
    for (int i = digits - 1; i >= 0; --i) put(kHex[(v >> (4 * i)) & 0xFu]);
  }
  void dec(std::uint64_t v, int min_digits) {
    char tmp[24];
    int k = 0;
    do {
      tmp[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && k < 24);
    for (; k < min_digits && k < 24;) tmp[k++] = '0';
    while (k > 0) put(tmp[--k]);
  }
};

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::size_t formatCandump(const CanFrame& frame, const char* iface, char* out, std::size_t cap) {
  if (out == nullptr || cap == 0 || iface == nullptr || !validFrame(frame)) return 0;
  const std::size_t ilen = strnlen(iface, kCandumpMaxIface);
  if (ilen == 0 || ilen >= kCandumpMaxIface) return 0;
  Out o{out, cap};
  const std::int64_t t = frame.timestamp_us < 0 ? 0 : frame.timestamp_us;
  o.put('(');
  o.dec(static_cast<std::uint64_t>(t / 1000000), 1);
  o.put('.');
  o.dec(static_cast<std::uint64_t>(t % 1000000), 6);
  o.put(')');
  o.put(' ');
  for (std::size_t i = 0; i < ilen; ++i) o.put(iface[i]);
  o.put(' ');
  o.hex(frame.id, frame.extended ? 8 : 3);
  o.put('#');
  if (frame.fd) {
    o.put('#');
    o.put(kHex[frame.brs ? 1 : 0]);
  }
  for (std::size_t i = 0; i < frame.len; ++i) o.hex(frame.data[i], 2);
  o.put('\n');
  if (!o.ok) return 0;
  out[o.n] = '\0';
  return o.n;
}

LogStatus parseCandump(const char* line, std::size_t len, CanFrame& frame, char* iface,
                       std::size_t iface_cap) {
  if (line == nullptr) return LogStatus::malformed;
  len = strnlen(line, len);
  while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) --len;
  std::size_t i = 0;
  auto at = [&](std::size_t k) -> char { return k < len ? line[k] : '\0'; };
  if (at(i) != '(') return LogStatus::malformed;
  ++i;
  std::uint64_t sec = 0;
  std::size_t digits = 0;
  for (; at(i) >= '0' && at(i) <= '9' && digits < 19; ++i, ++digits) sec = sec * 10 + static_cast<std::uint64_t>(at(i) - '0');
  if (digits == 0 || at(i) != '.') return LogStatus::malformed;
  ++i;
  std::uint64_t usec = 0;
  digits = 0;
  for (; at(i) >= '0' && at(i) <= '9' && digits < 6; ++i, ++digits) usec = usec * 10 + static_cast<std::uint64_t>(at(i) - '0');
  if (digits != 6 || at(i) != ')' || at(i + 1) != ' ') return LogStatus::malformed;
  i += 2;
  const std::size_t name_start = i;
  for (; i < len && line[i] != ' '; ++i) {
  }
  const std::size_t name_len = i - name_start;
  if (name_len == 0 || name_len >= kCandumpMaxIface || at(i) != ' ') return LogStatus::malformed;
  ++i;
  std::uint32_t id = 0;
  digits = 0;
  for (; hexValue(at(i)) >= 0 && digits < 9; ++i, ++digits) id = (id << 4) | static_cast<std::uint32_t>(hexValue(at(i)));
  if (at(i) != '#' || (digits != 3 && digits != 8)) return LogStatus::malformed;
  ++i;
  CanFrame f{};
  f.extended = digits == 8;
  if (f.extended && (id & kErrFlag) != 0) return LogStatus::unsupported;
  if (f.extended ? id > kCanExtIdMax : id > kCanStdIdMax) return LogStatus::malformed;
  f.id = id;
  if (at(i) == 'R' || at(i) == 'r') return LogStatus::unsupported;
  if (at(i) == '#') {
    f.fd = true;
    ++i;
    const int flags = hexValue(at(i));
    if (flags < 0) return LogStatus::malformed;
    f.brs = (flags & 1) != 0;
    ++i;
  }
  std::size_t n = 0;
  while (i < len) {
    const int hi = hexValue(at(i));
    const int lo = hexValue(at(i + 1));
    if (hi < 0 || lo < 0 || n >= kCanFdMaxLen) return LogStatus::malformed;
    f.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  f.len = static_cast<std::uint8_t>(n);
  if (!validLength(f.fd, f.len)) return LogStatus::malformed;
  f.timestamp_us = static_cast<std::int64_t>(sec * 1000000u + usec);
  if (iface != nullptr) {
    if (iface_cap <= name_len) return LogStatus::too_small;
    std::memcpy(iface, line + name_start, name_len);
    iface[name_len] = '\0';
  }
  frame = f;
  return LogStatus::ok;
}

LogStatus CandumpWriter::open(const char* path) {
  close();
  file_ = std::fopen(path, "w");
  lines_ = 0;
  return file_ != nullptr ? LogStatus::ok : LogStatus::io_error;
}

LogStatus CandumpWriter::write(const CanFrame& frame, const char* iface) {
  if (file_ == nullptr) return LogStatus::io_error;
  char buf[kCandumpMaxLine];
  const std::size_t n = formatCandump(frame, iface, buf, sizeof buf);
  if (n == 0) return LogStatus::malformed;
  if (std::fwrite(buf, 1, n, file_) != n) return LogStatus::io_error;
  ++lines_;
  return LogStatus::ok;
}

void CandumpWriter::close() {
  if (file_ != nullptr) {
    (void)std::fclose(file_);  // nothing useful to do on a failing close of a log
    file_ = nullptr;
  }
}

LogStatus CandumpReader::open(const char* path) {
  close();
  file_ = std::fopen(path, "r");
  line_ = 0;
  return file_ != nullptr ? LogStatus::ok : LogStatus::io_error;
}

LogStatus CandumpReader::next(CanFrame& frame, char* iface, std::size_t iface_cap) {
  if (file_ == nullptr) return LogStatus::io_error;
  char buf[kCandumpMaxLine + 56];
  // Bounded: each iteration consumes one line; at most kMaxBlank blank lines are skipped.
  constexpr std::uint32_t kMaxBlank = 1000000;
  for (std::uint32_t blank = 0; blank < kMaxBlank; ++blank) {
    if (std::fgets(buf, sizeof buf, file_) == nullptr) return LogStatus::end;
    ++line_;
    const std::size_t n = strnlen(buf, sizeof buf);
    if (n > 0 && buf[n - 1] != '\n' && !std::feof(file_)) {
      // Over-long line: swallow the rest of it and report it.
      int c = 0;
      while ((c = std::fgetc(file_)) != EOF && c != '\n') {
      }
      return LogStatus::malformed;
    }
    if (n == 0 || buf[0] == '\n' || (buf[0] == '\r' && buf[1] == '\n')) continue;
    return parseCandump(buf, n, frame, iface, iface_cap);
  }
  return LogStatus::malformed;
}

void CandumpReader::close() {
  if (file_ != nullptr) {
    (void)std::fclose(file_);
    file_ = nullptr;
  }
}

}  // namespace uvp::hal
