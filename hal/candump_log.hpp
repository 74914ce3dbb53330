// candump log files (`candump -l` / `canplayer` format), one frame per line:
//   (1700000000.123456) vcan0 123#DEADBEEF         classic, standard id (3 hex digits)
//   (1700000000.123456) vcan0 12345678#0102        classic, extended id (8 hex digits)
//   (1700000000.123456) vcan0 123##3DEADBEEF       CAN FD: '##', one hex flags nibble
//                                                  (1 = BRS, 2 = ESI), then the data
// The time is the frame's timestamp_us printed as seconds.microseconds. The simulator writes
// bus.log with CandumpWriter; replay reads it back with CandumpReader.
//
// formatCandump/parseCandump are pure, bounded (O(line length)) and never allocate.
// CandumpWriter/Reader wrap a stdio FILE (opening one allocates: do it at set-up, or on the host).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "hal/can_frame.hpp"

namespace uvp::hal {

// Longest line formatCandump can produce, NUL included ("(" 20 "." 6 ") " ifname " " 8 "##" 1 128).
inline constexpr std::size_t kCandumpMaxLine = 200;
inline constexpr std::size_t kCandumpMaxIface = 16;  // IFNAMSIZ

enum class LogStatus : std::uint8_t {
  ok = 0,
  end,          // reader: no more lines
  malformed,    // the line is not a candump frame line
  unsupported,  // a valid line of a kind we do not carry (RTR, error frame)
  too_small,    // output buffer too small
  io_error,     // file could not be opened / written
};
const char* describe(LogStatus status);

// Writes `frame` as one line (with '\n', NUL-terminated) into out[0..cap). Returns the number
// of characters written without the NUL, or 0 when cap is too small or the frame is invalid
// (iface longer than kCandumpMaxIface - 1 counts as invalid).
std::size_t formatCandump(const CanFrame& frame, const char* iface, char* out, std::size_t cap);

// Parses one line (trailing '\n' or "\r\n" allowed; NUL-terminated or up to `len` chars).
// On ok, `frame` holds the frame (timestamp_us from the line) and `iface` the interface name
// (NUL-terminated, iface_cap >= kCandumpMaxIface recommended; may be nullptr).
LogStatus parseCandump(const char* line, std::size_t len, CanFrame& frame, char* iface,
                       std::size_t iface_cap);

class CandumpWriter {
 public:
  CandumpWriter() = default;
  ~CandumpWriter() { close(); }
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;
  LogStatus open(const char* path);  // truncates
  LogStatus write(const CanFrame& frame, const char* iface);
  void close();
  std::uint32_t lines() const { return lines_; }

 private:
  std::FILE* file_ = nullptr;
  std::uint32_t lines_ = 0;
};

class CandumpReader {
 public:
  CandumpReader() = default;
  ~CandumpReader() { close(); }
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;
  LogStatus open(const char* path);
  // Next frame line; blank lines are skipped, bad lines reported (the caller may go on).
  LogStatus next(CanFrame& frame, char* iface, std::size_t iface_cap);
  void close();
  std::uint32_t lineNumber() const { return line_; }

 private:
  std::FILE* file_ = nullptr;
  std::uint32_t line_ = 0;
};

}  // namespace uvp::hal
