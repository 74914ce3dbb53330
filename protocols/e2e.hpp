// Receiver-side end-to-end check of one message stream (AUTOSAR E2E style).
//
// The codec has already verified the CRC (or reported bad_crc: pass that in with onBadCrc()).
// The checker then classifies the 4-bit rolling counter against the last accepted one:
//   delta == 1 (mod 16) ............ ok
//   delta == 0 ..................... repeated   (a replay or a stuck sender: data NOT usable)
//   delta 2..15 .................... jump       (delta-1 frames lost: data usable, counted)
//   first frame, or first after stale: ok (the counter is re-learnt)
// and, through poll(now), stale: no accepted frame within the message's receive timeout.
// Every class is counted. O(1), never allocates, not thread-safe.
#pragma once

#include <cstdint>

namespace uvp::proto {

enum class E2eStatus : std::uint8_t {
  ok = 0,
  jump,       // frames were lost (see lost_frames); data usable
  repeated,   // same counter as the last accepted frame; data must be dropped
  bad_crc,    // CRC mismatch reported by the codec; data must be dropped
  stale,      // poll(): no frame within the timeout
  no_data,    // poll(): nothing received yet (not counted as a fault before the first frame)
  fresh,      // poll(): data is within its timeout
};
const char* describe(E2eStatus status);

// True when a frame with this classification may be used.
constexpr bool usable(E2eStatus s) { return s == E2eStatus::ok || s == E2eStatus::jump; }

struct E2eCounters {
  std::uint32_t ok = 0;
  std::uint32_t jumps = 0;        // frames classified `jump`
  std::uint32_t lost_frames = 0;  // sum of (delta - 1) over jumps
  std::uint32_t repeated = 0;
  std::uint32_t bad_crc = 0;
  std::uint32_t stale = 0;        // transitions into stale
};

class E2eChecker {
 public:
  // timeout_us <= 0: the stream has no receive timeout (event messages); poll() never says stale.
  explicit E2eChecker(std::int64_t timeout_us = 0) : timeout_us_(timeout_us) {}

  // A CRC-valid frame with `counter` received at `rx_time_us`.
  E2eStatus onFrame(std::uint8_t counter, std::int64_t rx_time_us);
  // A frame of this stream failed its CRC.
  E2eStatus onBadCrc();
  // Timeout supervision at `now_us`: stale (counted once per outage), fresh or no_data.
  E2eStatus poll(std::int64_t now_us);

  bool isStale() const { return stale_; }
  bool everReceived() const { return have_last_; }
  std::int64_t lastRxUs() const { return last_rx_us_; }
  const E2eCounters& counters() const { return counters_; }
  // Forgets the counter (the next frame is accepted as first). Counters are kept.
  void resync() { have_last_ = false; }

 private:
  std::int64_t timeout_us_;
  std::int64_t last_rx_us_ = 0;
  std::uint8_t last_counter_ = 0;
  bool have_last_ = false;
  bool stale_ = false;
  bool synced_ = false;  // false at start and after stale: next frame re-learns the counter
  E2eCounters counters_{};
};

}  // namespace uvp::proto
