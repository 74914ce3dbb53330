// MAP-01: the beam ring. Run this binary under ThreadSanitizer too (tsan preset).
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdint>
#include <thread>

#include "firmware/core/map/beam_ring.hpp"
#include "tests/support/alloc_guard.hpp"

using uvp::Beam;
using uvp::BeamRing;

namespace {
BeamRing g_ring;  // static storage, as on the vehicle

// Every field derived from the sequence number, so a torn copy is detected.
Beam beamOf(std::uint64_t seq) {
  Beam b;
  b.ping_time_us = static_cast<std::int64_t>(seq);
  b.pose.time_us = static_cast<std::int64_t>(seq) * 3;
  b.pose.north_m = static_cast<float>(seq % 100000u);
  b.pose.east_m = -static_cast<float>(seq % 100000u);
  b.pose.depth_m = static_cast<float>(seq % 7u);
  b.pose.yaw_rad = static_cast<float>(seq % 13u);
  b.pose.roll_rad = static_cast<float>(seq % 17u);
  b.pose.pitch_rad = static_cast<float>(seq % 19u);
  b.pose.surge_mps = static_cast<float>(seq % 23u);
  b.head_bearing_rad = static_cast<float>(seq % 29u);
  b.range_m = static_cast<float>(seq % 31u);
  b.detected = (seq & 1u) != 0;
  b.intensity = static_cast<std::uint8_t>(seq & 0xffu);
  return b;
}

bool intact(const Beam& b) {
  const Beam e = beamOf(static_cast<std::uint64_t>(b.ping_time_us));
  return e.pose.time_us == b.pose.time_us && e.pose.north_m == b.pose.north_m &&
         e.pose.east_m == b.pose.east_m && e.pose.depth_m == b.pose.depth_m &&
         e.pose.yaw_rad == b.pose.yaw_rad && e.pose.roll_rad == b.pose.roll_rad &&
         e.pose.pitch_rad == b.pose.pitch_rad && e.pose.surge_mps == b.pose.surge_mps &&
         e.head_bearing_rad == b.head_bearing_rad && e.range_m == b.range_m &&
         e.detected == b.detected && e.intensity == b.intensity;
}
}  // namespace

TEST_CASE("MAP-01 ring is FIFO and pop on empty returns false", "[map][ring][MAP-01]") {
  static BeamRing ring;
  Beam out = beamOf(999);
  REQUIRE_FALSE(ring.pop(out));
  REQUIRE(out.ping_time_us == 999);  // untouched
  for (std::uint64_t i = 0; i < 10; ++i) REQUIRE(ring.push(beamOf(i)));
  REQUIRE(ring.size() == 10);
  for (std::uint64_t i = 0; i < 10; ++i) {
    REQUIRE(ring.pop(out));
    REQUIRE(out.ping_time_us == static_cast<std::int64_t>(i));
    REQUIRE(intact(out));
  }
  REQUIRE_FALSE(ring.pop(out));
  REQUIRE(ring.overwrittenCount() == 0);
}

TEST_CASE("MAP-01 a full ring overwrites the oldest beams and counts each loss",
          "[map][ring][MAP-01]") {
  static BeamRing ring;
  const std::uint64_t cap = BeamRing::capacity();
  const std::uint64_t extra = 37;
  std::uint64_t refused_view = 0;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (std::uint64_t i = 0; i < cap + extra; ++i) {
      if (!ring.push(beamOf(i))) ++refused_view;
    }
  });
  REQUIRE(refused_view == extra);  // the producer saw every overwrite
  REQUIRE(ring.size() == cap);
  Beam out;
  std::uint64_t expected = extra;  // the oldest `extra` beams are gone
  std::uint64_t popped = 0;
  UVP_REQUIRE_NO_ALLOCATIONS({
    while (ring.pop(out)) {
      REQUIRE(out.ping_time_us == static_cast<std::int64_t>(expected));
      ++expected;
      ++popped;
    }
  });
  REQUIRE(popped == cap);
  REQUIRE(ring.overwrittenCount() == extra);
  REQUIRE(ring.pushedCount() == cap + extra);
  // Wrapping many times keeps the accounting exact.
  for (std::uint64_t i = 0; i < 5 * cap + 3; ++i) (void)ring.push(beamOf(cap + extra + i));
  popped = 0;
  while (ring.pop(out)) ++popped;
  REQUIRE(popped == cap);
  REQUIRE(ring.overwrittenCount() == extra + 4 * cap + 3);
}

TEST_CASE("MAP-01 concurrent producer and consumer: no torn beams, order kept, losses exact",
          "[map][ring][MAP-01][tsan]") {
  BeamRing& ring = g_ring;
  constexpr std::uint64_t kBeams = 200000;
  std::atomic<bool> done{false};
  std::uint64_t popped = 0, torn = 0, out_of_order = 0;
  std::int64_t last = -1;

  std::thread consumer([&] {
    Beam b;
    std::uint32_t spin = 0;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      bool got = false;
      while (ring.pop(b)) {
        got = true;
        ++popped;
        if (!intact(b)) ++torn;
        if (b.ping_time_us <= last) ++out_of_order;
        last = b.ping_time_us;
        // Now and then be slow, so that the producer laps the consumer.
        if ((popped & 0x3ffu) == 0) std::this_thread::yield();
      }
      if (finished && !got) break;
      if (++spin % 64u == 0) std::this_thread::yield();
    }
  });
  for (std::uint64_t i = 0; i < kBeams; ++i) {
    (void)ring.push(beamOf(i));
    if ((i & 0xfffu) == 0) std::this_thread::yield();
  }
  done.store(true, std::memory_order_release);
  consumer.join();

  INFO("popped " << popped << " lost " << ring.overwrittenCount());
  REQUIRE(torn == 0);
  REQUIRE(out_of_order == 0);
  REQUIRE(popped + ring.overwrittenCount() == kBeams);
  REQUIRE(last == static_cast<std::int64_t>(kBeams - 1));  // the newest beam always arrives
}
