#include "protocols/e2e.hpp"

namespace uvp::proto {

const char* describe(E2eStatus status) {
  switch (status) {
    case E2eStatus::ok: return "ok";
    case E2eStatus::jump: return "counter jump (frames lost)";
    case E2eStatus::repeated: return "repeated counter";
    case E2eStatus::bad_crc: return "bad CRC";
    case E2eStatus::stale: return "stale (timeout)";
    case E2eStatus::no_data: return "no data yet";
    case E2eStatus::fresh: return "fresh";
  }
  return "unknown e2e status";
}

E2eStatus E2eChecker::onFrame(std::uint8_t counter, std::int64_t rx_time_us) {
  counter = static_cast<std::uint8_t>(counter & 0x0Fu);
  if (!have_last_ || !synced_) {
    have_last_ = true;
    synced_ = true;
    stale_ = false;
    last_counter_ = counter;
    last_rx_us_ = rx_time_us;
    ++counters_.ok;
    return E2eStatus::ok;
  }
  const auto delta = static_cast<std::uint8_t>((counter - last_counter_) & 0x0Fu);
  if (delta == 0) {
    ++counters_.repeated;
    return E2eStatus::repeated;  // last_rx_us_ not refreshed: a stuck sender goes stale
  }
  last_counter_ = counter;
  last_rx_us_ = rx_time_us;
  stale_ = false;
  if (delta == 1) {
    ++counters_.ok;
    return E2eStatus::ok;
  }
  ++counters_.jumps;
  counters_.lost_frames += static_cast<std::uint32_t>(delta - 1u);
  return E2eStatus::jump;
}

E2eStatus E2eChecker::onBadCrc() {
  ++counters_.bad_crc;
  return E2eStatus::bad_crc;
}

E2eStatus E2eChecker::poll(std::int64_t now_us) {
  if (!have_last_) return E2eStatus::no_data;
  if (timeout_us_ <= 0) return E2eStatus::fresh;
  if (now_us - last_rx_us_ > timeout_us_) {
    if (!stale_) {
      stale_ = true;
      synced_ = false;  // after an outage any counter is accepted as a new start
      ++counters_.stale;
    }
    return E2eStatus::stale;
  }
  return E2eStatus::fresh;
}

}  // namespace uvp::proto
