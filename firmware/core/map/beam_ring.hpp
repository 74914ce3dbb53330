// BeamRing: lock-free single-producer single-consumer ring of sonar beams (bus thread -> core).
//
// Policy when full: the producer never waits and never refuses. It overwrites the oldest unread
// beam; the consumer notices that it has been lapped, skips to the oldest beam still stored and
// counts every beam it never delivered (overwrittenCount()). For sonar data the newest beams are
// the valuable ones, so dropping the oldest is the right "full" policy (CONVENTIONS.md, ETL).
//
// How: every slot is a sequence lock. The producer marks the slot "being written" (odd sequence
// number), stores the beam as atomic 32-bit words, then publishes the even sequence number of
// the beam's global index. The consumer reads the words and accepts them only if the slot's
// sequence number is the expected one before and after the copy; otherwise the slot was
// overwritten under it and it retries (bounded). All shared state is std::atomic, so there is no
// data race in the C++ memory model (and ThreadSanitizer sees none: tests/unit/map/
// test_beam_ring.cpp runs a two-thread stress test under -fsanitize=thread). No fences are used
// (acquire/release on every access), which GCC's ThreadSanitizer does not support.
//
// Memory: kCapacity * (8 + sizeof(Beam)) bytes inside the object, nothing else. No allocation.
// Thread-safety: push() from exactly one producer thread, pop() from exactly one consumer
// thread; the const accessors from any thread.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/sensors.hpp"

namespace uvp {

class BeamRing {
 public:
  static constexpr std::size_t kCapacity = config::kBeamRingCapacity;
  static_assert(kCapacity >= 2 && (kCapacity & (kCapacity - 1)) == 0,
                "kBeamRingCapacity must be a power of two");
  static_assert(std::is_trivially_copyable<Beam>::value, "Beam is copied word by word");
  static_assert(sizeof(Beam) % sizeof(std::uint32_t) == 0, "Beam is copied in 32-bit words");

  // Producer. Stores `beam` (always). Returns true if no unread beam was lost, false if the ring
  // was full from the producer's view and the oldest unread beam was overwritten (the exact loss
  // is counted by the consumer, see overwrittenCount()). O(sizeof(Beam)/4). Never fails.
  bool push(const Beam& beam) {
    const std::uint64_t i = head_.load(std::memory_order_relaxed);  // only this thread writes it
    Slot& s = slots_[static_cast<std::size_t>(i & kMask)];
    std::uint32_t words[kWords];
    std::memcpy(words, &beam, sizeof(Beam));
    s.seq.store(2u * i + 1u, std::memory_order_relaxed);  // odd: being written
    // Release on each word keeps the odd mark ordered before the data (no fence needed).
    for (std::size_t w = 0; w < kWords; ++w) s.words[w].store(words[w], std::memory_order_release);
    s.seq.store(2u * i + 2u, std::memory_order_release);  // even: beam i complete
    head_.store(i + 1u, std::memory_order_release);
    pushed_.store(i + 1u, std::memory_order_relaxed);
    const std::uint64_t read = tail_.load(std::memory_order_acquire);
    return i - read < kCapacity;  // i - read >= capacity: slot i held an unread beam
  }

  // Consumer. Copies the oldest stored beam into `out` and returns true; false when no beam is
  // waiting (out untouched). Skips and counts beams overwritten before they were read.
  // O(sizeof(Beam)/4) normally; at most kMaxRetries copies when the producer laps it meanwhile.
  bool pop(Beam& out) {
    std::uint64_t r = read_;
    for (std::uint32_t attempt = 0; attempt < kMaxRetries; ++attempt) {
      const std::uint64_t h = head_.load(std::memory_order_acquire);
      if (h == r) return false;
      if (h - r > kCapacity) {  // lapped: beams r .. h-kCapacity-1 are gone
        lost_.fetch_add(h - kCapacity - r, std::memory_order_relaxed);
        r = h - kCapacity;
        read_ = r;
        tail_.store(r, std::memory_order_release);
      }
      const Slot& s = slots_[static_cast<std::size_t>(r & kMask)];
      const std::uint64_t expected = 2u * r + 2u;
      if (s.seq.load(std::memory_order_acquire) != expected) continue;  // overwritten: re-read head
      std::uint32_t words[kWords];
      for (std::size_t w = 0; w < kWords; ++w) words[w] = s.words[w].load(std::memory_order_acquire);
      if (s.seq.load(std::memory_order_relaxed) != expected) continue;  // torn copy: retry
      std::memcpy(&out, words, sizeof(Beam));
      read_ = r + 1u;
      tail_.store(r + 1u, std::memory_order_release);
      return true;
    }
    // The producer lapped us kMaxRetries times in a row: give up for now, caller retries later.
    retry_exhausted_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  // Beams the consumer will never get because the producer overwrote them before they were read.
  // Exact once the consumer has popped past them (pushed = popped + overwritten + waiting).
  std::uint64_t overwrittenCount() const { return lost_.load(std::memory_order_relaxed); }
  // Beams ever pushed.
  std::uint64_t pushedCount() const { return pushed_.load(std::memory_order_relaxed); }
  // pop() calls that gave up after kMaxRetries laps (expected 0 in practice).
  std::uint64_t retryExhaustedCount() const {
    return retry_exhausted_.load(std::memory_order_relaxed);
  }
  // Beams waiting, as seen by the caller (exact from the consumer thread when the producer is idle).
  std::size_t size() const {
    const std::uint64_t d = head_.load(std::memory_order_acquire) -
                            tail_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(d > kCapacity ? kCapacity : d);
  }
  static constexpr std::size_t capacity() { return kCapacity; }

 private:
  static constexpr std::uint64_t kMask = kCapacity - 1u;
  static constexpr std::size_t kWords = sizeof(Beam) / sizeof(std::uint32_t);
  static constexpr std::uint32_t kMaxRetries = 8;

  struct Slot {
    std::atomic<std::uint64_t> seq{0};  // 2i+1 while beam i is written, 2i+2 when complete
    std::array<std::atomic<std::uint32_t>, kWords> words{};
  };

  // Producer-owned (written by the producer only), on its own cache line.
  alignas(64) std::atomic<std::uint64_t> head_{0};
  std::atomic<std::uint64_t> pushed_{0};
  // Consumer-owned.
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // published copy of read_
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<std::uint64_t> retry_exhausted_{0};
  std::uint64_t read_ = 0;  // consumer-private read index
  alignas(64) std::array<Slot, kCapacity> slots_{};
};

}  // namespace uvp
