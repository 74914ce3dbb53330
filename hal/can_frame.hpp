// CAN frame, acceptance filter, status and counters shared by every CAN backend.
//
// A CanFrame is a plain value (72 bytes of payload storage inside it, never allocates). `len` is
// the payload length in bytes: 0..8 for classic frames, one of 0..8,12,16,20,24,32,48,64 for
// CAN FD frames. `timestamp_us` is the receive time on the firmware's monotonic clock
// (CLOCK_MONOTONIC for SocketCAN, the supplied Clock for the in-process backend); 0 on frames
// built for sending.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace uvp::hal {

inline constexpr std::uint32_t kCanStdIdMax = 0x7FFu;       // 11-bit identifier
inline constexpr std::uint32_t kCanExtIdMax = 0x1FFFFFFFu;  // 29-bit identifier
inline constexpr std::uint8_t kCanClassicMaxLen = 8;
inline constexpr std::uint8_t kCanFdMaxLen = 64;

struct CanFrame {
  std::uint32_t id = 0;       // 11 or 29 bits, without any flag bits
  bool extended = false;      // 29-bit identifier
  bool fd = false;            // CAN FD frame (else classic CAN 2.0)
  bool brs = false;           // FD only: bit-rate switch for the data phase
  std::uint8_t len = 0;       // payload bytes (see validLength)
  std::array<std::uint8_t, kCanFdMaxLen> data{};
  std::int64_t timestamp_us = 0;  // receive time, monotonic microseconds
};

// True when `len` is a length the frame kind can carry (classic 0..8; FD 0..8,12,16,20,24,32,48,64).
// O(1), cannot fail.
constexpr bool validLength(bool fd, std::uint8_t len) {
  if (len <= kCanClassicMaxLen) return true;
  if (!fd) return false;
  return len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

// True when id fits its format, the length is valid and brs is only set on FD frames. O(1).
constexpr bool validFrame(const CanFrame& f) {
  const std::uint32_t max_id = f.extended ? kCanExtIdMax : kCanStdIdMax;
  return f.id <= max_id && validLength(f.fd, f.len) && (f.fd || !f.brs);
}

// Acceptance filter: a received frame passes when (frame.id & mask) == (id & mask) and its
// format (standard/extended) equals `extended`. An empty filter list accepts everything.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

// Exact-match filter for one identifier. O(1).
constexpr CanFilter exactFilter(std::uint32_t id, bool extended) {
  return CanFilter{id, extended ? kCanExtIdMax : kCanStdIdMax, extended};
}

// True when `f` passes `filter`. O(1).
constexpr bool filterAccepts(const CanFilter& filter, const CanFrame& f) {
  return f.extended == filter.extended && (f.id & filter.mask) == (filter.id & filter.mask);
}

// Result of a bus operation. Errors are values; nothing here aborts.
enum class CanStatus : std::uint8_t {
  ok = 0,          // done (send: handed to the kernel / queue; receive: `frame` holds a frame)
  queued,          // send: the kernel was busy (EAGAIN/ENOBUFS); kept and retried by service()
  would_block,     // send: refused, no room (kernel busy and retry queue full / peer queue full)
  empty,           // receive: nothing to read right now
  bus_down,        // the interface is down or gone; service() keeps trying to reopen it
  invalid_frame,   // send: the frame fails validFrame() (or FD on a bus opened without FD)
  invalid_argument,// open: bad interface name, too many filters, ...
  not_supported,   // open: no CAN in this kernel (EAFNOSUPPORT) or no such interface kind
  not_open,        // the bus was never opened successfully
  io_error,        // any other system error (see the backend's last_errno)
};

// Human-readable name of a status, for logs. Never returns null.
const char* describe(CanStatus status);

// Link state as the backend last saw it.
enum class BusState : std::uint8_t {
  closed = 0,     // not opened (or opening failed)
  up,             // frames flow
  error_passive,  // controller reported error-passive (error frames)
  bus_off,        // controller reported bus-off (error frames); cleared by a restart report
  down,           // interface down or removed; reopen attempts run from service()
};
const char* describe(BusState state);

// Everything that can go right or wrong on one endpoint, readable at run time. All counters
// only ever increase (they wrap after 2^32 events).
struct CanCounters {
  std::uint32_t tx_frames = 0;        // frames handed to the bus
  std::uint32_t tx_retry_queued = 0;  // EAGAIN/ENOBUFS answers: frame kept for a retry
  std::uint32_t tx_retried_ok = 0;    // queued frames sent later by a retry
  std::uint32_t tx_refused = 0;       // frames refused (no room anywhere / peer queue full)
  std::uint32_t tx_dropped_down = 0;  // queued frames discarded because the bus went down
  std::uint32_t tx_errors = 0;        // other send errors
  std::uint32_t rx_frames = 0;        // data frames delivered to the caller
  std::uint32_t rx_filtered = 0;      // frames dropped by this endpoint's filters (in-process)
  std::uint32_t rx_overflow = 0;      // frames lost before we read them (kernel SO_RXQ_OVFL / full queue)
  std::uint32_t rx_invalid = 0;       // malformed datagrams, RTR frames (ignored)
  std::uint32_t rx_errors = 0;        // other receive errors
  std::uint32_t rx_no_timestamp = 0;  // frames without a kernel timestamp (stamped on read)
  std::uint32_t error_frames = 0;     // error frames received (decoded below)
  std::uint32_t err_tx_timeout = 0;
  std::uint32_t err_lost_arbitration = 0;
  std::uint32_t err_controller = 0;   // controller problems (warning/passive/overflow)
  std::uint32_t err_protocol = 0;     // protocol violations (bit, form, stuff errors)
  std::uint32_t err_transceiver = 0;
  std::uint32_t err_no_ack = 0;
  std::uint32_t err_bus_off = 0;
  std::uint32_t err_bus_error = 0;
  std::uint32_t err_restarted = 0;    // controller restarted after bus-off
  std::uint32_t bus_down_events = 0;  // transitions into BusState::down
  std::uint32_t reopen_attempts = 0;
  std::uint32_t reopen_ok = 0;
};

}  // namespace uvp::hal
