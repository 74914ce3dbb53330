// Channels: the per-message state a node keeps around the codec.
//
//   TxChannel<SetpointsMsg> tx;                 // owns the rolling counter
//   if (tx.encode(sp, frame) == CodecStatus::ok) bus.send(frame);
//
//   RxChannel<NavStateMsg> rx;                  // timeout from the message table
//   RxResult r = rx.receive(frame, nav);        // decode + E2E classification
//   if (r.usable()) ...;  rx.poll(now_us)       // stale detection once per tick
//
// Both are plain values (a few bytes), never allocate, O(signal bits) per call, not thread-safe.
#pragma once

#include <cstdint>

#include "hal/can_frame.hpp"
#include "protocols/codec.hpp"
#include "protocols/e2e.hpp"

namespace uvp::proto {

template <typename Msg>
class TxChannel {
 public:
  // Encodes with the current counter; the counter advances (mod 16) only on success.
  CodecStatus encode(const Msg& msg, hal::CanFrame& frame) {
    const CodecStatus s = proto::encode(msg, counter_, frame);
    if (s == CodecStatus::ok) {
      counter_ = static_cast<std::uint8_t>((counter_ + 1u) & kCounterMask);
      ++sent_;
    } else {
      ++refused_;
    }
    return s;
  }
  std::uint8_t nextCounter() const { return counter_; }
  std::uint32_t encoded() const { return sent_; }
  std::uint32_t refused() const { return refused_; }

 private:
  std::uint8_t counter_ = 0;
  std::uint32_t sent_ = 0;
  std::uint32_t refused_ = 0;
};

struct RxResult {
  CodecStatus codec = CodecStatus::ok;  // decode outcome
  E2eStatus e2e = E2eStatus::ok;        // counter classification (meaningful when codec ok or bad_crc)
  std::uint8_t counter = 0;
  bool usable() const { return codec == CodecStatus::ok && proto::usable(e2e); }
};

template <typename Msg>
class RxChannel {
 public:
  RxChannel() : checker_(static_cast<std::int64_t>(messageDef<Msg>().timeout_ms) * 1000) {}
  explicit RxChannel(std::int64_t timeout_us) : checker_(timeout_us) {}

  // Decodes `frame` (stamped with its receive time) and classifies it. `msg` is written only
  // when the result is usable(). Every non-usable outcome is counted (codec rejects here, E2E
  // classes in e2e()).
  RxResult receive(const hal::CanFrame& frame, Msg& msg) {
    RxResult r;
    Msg tmp{};
    r.codec = proto::decode(frame, tmp, r.counter);
    if (r.codec == CodecStatus::bad_crc) {
      r.e2e = checker_.onBadCrc();
      return r;
    }
    if (r.codec != CodecStatus::ok) {
      ++rejected_;
      return r;
    }
    r.e2e = checker_.onFrame(r.counter, frame.timestamp_us);
    if (proto::usable(r.e2e)) msg = tmp;
    return r;
  }
  E2eStatus poll(std::int64_t now_us) { return checker_.poll(now_us); }
  const E2eChecker& e2e() const { return checker_; }
  std::uint32_t rejected() const { return rejected_; }  // wrong id/format/length, out of range

 private:
  E2eChecker checker_;
  std::uint32_t rejected_ = 0;
};

}  // namespace uvp::proto
