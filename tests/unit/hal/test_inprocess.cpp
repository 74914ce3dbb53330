// In-process bus: delivery, timestamps, filters, full-queue refusal, bus down, no allocation.
#include <catch2/catch.hpp>

#include <memory>

#include "hal/inprocess/inprocess_bus.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp::hal;

namespace {
CanFrame frame(std::uint32_t id, bool ext, bool fd, std::uint8_t len, std::uint8_t seed = 0) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.fd = fd;
  f.brs = fd;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + i * 7);
  return f;
}
bool sameFrame(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.extended != b.extended || a.fd != b.fd || a.brs != b.brs || a.len != b.len) return false;
  for (std::uint8_t i = 0; i < a.len; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("HAL-01 in-process hub delivers classic/FD, std/ext frames to the others, stamped by the clock",
          "[hal][HAL-01]") {
  ManualClock clock(5000);
  auto hub = std::make_unique<InProcessHub>(clock);
  InProcessEndpoint* a = hub->attach();
  InProcessEndpoint* b = hub->attach();
  InProcessEndpoint* c = hub->attach();
  REQUIRE(a != nullptr);
  REQUIRE(b != nullptr);
  REQUIRE(c != nullptr);
  const CanFrame frames[] = {frame(0x123, false, false, 8), frame(0x1ABCDEF0, true, false, 3),
                             frame(0x7FF, false, true, 64), frame(0x1FFFFFFF, true, true, 12),
                             frame(0x000, false, false, 0)};
  for (const CanFrame& f : frames) {
    clock.advance(100);
    REQUIRE(a->send(f) == CanStatus::ok);
    for (InProcessEndpoint* rx : {b, c}) {
      CanFrame got;
      REQUIRE(rx->receive(got) == CanStatus::ok);
      CHECK(sameFrame(got, f));
      CHECK(got.timestamp_us == clock.nowUs());
    }
  }
  CanFrame got;
  CHECK(a->receive(got) == CanStatus::empty);  // never its own frames
  CHECK(a->counters().tx_frames == 5);
  CHECK(b->counters().rx_frames == 5);
  CHECK(a->state() == BusState::up);
}

TEST_CASE("HAL-02 in-process: a full queue refuses the frame for everybody and counts it", "[hal][HAL-02]") {
  ManualClock clock;
  auto hub = std::make_unique<InProcessHub>(clock);
  InProcessEndpoint* a = hub->attach();
  InProcessEndpoint* b = hub->attach();
  InProcessEndpoint* c = hub->attach();
  // c only wants 0x200, so it never fills up.
  const CanFilter only200 = exactFilter(0x200, false);
  REQUIRE(c->setFilters(&only200, 1) == CanStatus::ok);
  for (std::size_t i = 0; i < InProcessEndpoint::queueCapacity(); ++i) {
    REQUIRE(a->send(frame(0x100, false, false, 1, static_cast<std::uint8_t>(i))) == CanStatus::ok);
  }
  CHECK(b->queued() == InProcessEndpoint::queueCapacity());
  CHECK(a->send(frame(0x100, false, false, 1)) == CanStatus::would_block);
  CHECK(a->counters().tx_refused == 1);
  CHECK(b->counters().rx_overflow == 1);
  // 0x200 is accepted by c but b is full too: refused for everybody (all or nothing).
  CHECK(a->send(frame(0x200, false, false, 1)) == CanStatus::would_block);
  CHECK(c->queued() == 0);
  CanFrame got;
  REQUIRE(b->receive(got) == CanStatus::ok);
  CHECK(got.data[0] == 0);  // FIFO order
  CHECK(a->send(frame(0x200, false, false, 1)) == CanStatus::ok);
  CHECK(c->queued() == 1);
  CHECK(c->counters().rx_filtered == InProcessEndpoint::queueCapacity());
}

TEST_CASE("HAL-03 in-process filters, invalid frames, capacity of the hub", "[hal][HAL-03]") {
  ManualClock clock;
  auto hub = std::make_unique<InProcessHub>(clock);
  InProcessEndpoint* a = hub->attach();
  InProcessEndpoint* b = hub->attach();
  const CanFilter filters[] = {exactFilter(0x050, false), CanFilter{0x1ABCDE00, 0x1FFFFF00, true}};
  REQUIRE(b->setFilters(filters, 2) == CanStatus::ok);
  REQUIRE(a->send(frame(0x050, false, true, 32)) == CanStatus::ok);
  REQUIRE(a->send(frame(0x051, false, false, 8)) == CanStatus::ok);
  REQUIRE(a->send(frame(0x050, true, false, 8)) == CanStatus::ok);  // extended 0x50: other format
  REQUIRE(a->send(frame(0x1ABCDE7F, true, false, 2)) == CanStatus::ok);
  REQUIRE(a->send(frame(0x1ABCDF00, true, false, 2)) == CanStatus::ok);
  CanFrame got;
  REQUIRE(b->receive(got) == CanStatus::ok);
  CHECK((got.id == 0x050 && !got.extended));
  REQUIRE(b->receive(got) == CanStatus::ok);
  CHECK((got.id == 0x1ABCDE7F && got.extended));
  CHECK(b->receive(got) == CanStatus::empty);
  CHECK(b->counters().rx_filtered == 3);
  CHECK(a->send(frame(0x800, false, false, 1)) == CanStatus::invalid_frame);
  CHECK(a->send(frame(0x100, false, false, 9)) == CanStatus::invalid_frame);
  CHECK(a->send(frame(0x100, false, true, 13)) == CanStatus::invalid_frame);
  CanFilter many[uvp::config::kCanMaxFilters + 1] = {};
  CHECK(b->setFilters(many, uvp::config::kCanMaxFilters + 1) == CanStatus::invalid_argument);
  while (hub->attach() != nullptr) {
  }
  CHECK(hub->attached() == uvp::config::kCanInProcessMaxEndpoints);
  InProcessEndpoint lone;
  CHECK(lone.send(frame(1, false, false, 0)) == CanStatus::not_open);
  CHECK(lone.state() == BusState::closed);
}

TEST_CASE("HAL-04 in-process bus down and up: reported, counted, traffic resumes", "[hal][HAL-04]") {
  ManualClock clock;
  auto hub = std::make_unique<InProcessHub>(clock);
  InProcessEndpoint* a = hub->attach();
  InProcessEndpoint* b = hub->attach();
  hub->setDown(true);
  CHECK(a->state() == BusState::down);
  CHECK(a->send(frame(0x10, false, false, 1)) == CanStatus::bus_down);
  CanFrame got;
  CHECK(b->receive(got) == CanStatus::bus_down);
  CHECK(a->counters().bus_down_events == 1);
  hub->setDown(false);
  CHECK(a->state() == BusState::up);
  REQUIRE(a->send(frame(0x10, false, false, 1)) == CanStatus::ok);
  CHECK(b->receive(got) == CanStatus::ok);
  CHECK(b->counters().reopen_ok == 1);
}

TEST_CASE("HAL-05 in-process send/receive never allocate", "[hal][HAL-05]") {
  ManualClock clock;
  auto hub = std::make_unique<InProcessHub>(clock);
  InProcessEndpoint* a = hub->attach();
  InProcessEndpoint* b = hub->attach();
  CanFrame f = frame(0x321, false, true, 64);
  CanFrame batch[8];
  std::size_t total = 0;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 1000; ++i) {
      clock.advance(1000);
      if (a->send(f) != CanStatus::ok) break;
      CanStatus last = CanStatus::ok;
      total += b->receiveSome(batch, 8, last);
    }
  });
  CHECK(total == 1000);
}
