// E2E checker and channel tests: counter classification, lost-frame counting, staleness.
#include <catch2/catch.hpp>

#include "protocols/channel.hpp"
#include "protocols/e2e.hpp"

using namespace uvp::proto;

TEST_CASE("PROTO-09 counter classification: ok, repeated, jump (lost frames), wrap-around", "[protocols][PROTO-09]") {
  E2eChecker c(300000);
  CHECK(c.poll(0) == E2eStatus::no_data);
  CHECK(c.onFrame(14, 0) == E2eStatus::ok);      // first frame: learnt
  CHECK(c.onFrame(15, 100) == E2eStatus::ok);
  CHECK(c.onFrame(0, 200) == E2eStatus::ok);     // 15 -> 0 wraps
  CHECK(c.onFrame(0, 300) == E2eStatus::repeated);
  CHECK(c.onFrame(4, 400) == E2eStatus::jump);   // 1, 2, 3 lost
  CHECK(c.onFrame(5, 500) == E2eStatus::ok);
  CHECK(c.onBadCrc() == E2eStatus::bad_crc);
  const E2eCounters& k = c.counters();
  CHECK(k.ok == 4);
  CHECK(k.repeated == 1);
  CHECK(k.jumps == 1);
  CHECK(k.lost_frames == 3);
  CHECK(k.bad_crc == 1);
  CHECK(usable(E2eStatus::jump));
  CHECK_FALSE(usable(E2eStatus::repeated));
  CHECK_FALSE(usable(E2eStatus::bad_crc));
}

TEST_CASE("PROTO-10 stale after the timeout, counted once per outage, resync on the next frame", "[protocols][PROTO-10]") {
  E2eChecker c(300000);
  REQUIRE(c.onFrame(3, 1000000) == E2eStatus::ok);
  CHECK(c.poll(1300000) == E2eStatus::fresh);
  CHECK(c.poll(1300001) == E2eStatus::stale);
  CHECK(c.poll(1400000) == E2eStatus::stale);
  CHECK(c.counters().stale == 1);
  CHECK(c.isStale());
  // After an outage the sender's counter is unknown: any value is accepted as a new start.
  CHECK(c.onFrame(3, 1500000) == E2eStatus::ok);
  CHECK_FALSE(c.isStale());
  CHECK(c.poll(1600000) == E2eStatus::fresh);
  // A stuck sender repeating its counter does not keep the stream fresh.
  CHECK(c.onFrame(3, 1700000) == E2eStatus::repeated);
  CHECK(c.poll(1900000) == E2eStatus::stale);
  CHECK(c.counters().stale == 2);
  E2eChecker event(0);
  REQUIRE(event.onFrame(0, 0) == E2eStatus::ok);
  CHECK(event.poll(1000000000) == E2eStatus::fresh);
}

TEST_CASE("PROTO-11 channels: tx counter rolls mod 16, rx rejects replays and counts bad CRC", "[protocols][PROTO-11]") {
  TxChannel<SetpointsMsg> tx;
  RxChannel<SetpointsMsg> rx;
  CHECK(rx.e2e().counters().ok == 0);
  SetpointsMsg sp;
  sp.surge_mps = 0.25f;
  sp.heading_rad = -1.0f;
  sp.depth_m = 3.0f;
  uvp::hal::CanFrame f;
  for (int i = 0; i < 20; ++i) {
    REQUIRE(tx.encode(sp, f) == CodecStatus::ok);
    CHECK((f.data[1] & 0x0F) == i % 16);
    SetpointsMsg got;
    const RxResult r = rx.receive(f, got);
    CHECK(r.usable());
    CHECK(got.depth_m == Approx(3.0f).margin(0.005));
  }
  SetpointsMsg got;
  got.depth_m = -1.0f;
  RxResult r = rx.receive(f, got);  // replay of the last frame
  CHECK(r.e2e == E2eStatus::repeated);
  CHECK_FALSE(r.usable());
  CHECK(got.depth_m == -1.0f);  // not written
  f.data[4] ^= 0x01;
  r = rx.receive(f, got);
  CHECK(r.codec == CodecStatus::bad_crc);
  CHECK(rx.e2e().counters().bad_crc == 1);
  f.len = 7;
  r = rx.receive(f, got);
  CHECK(r.codec == CodecStatus::wrong_length);
  CHECK(rx.rejected() == 1);
  sp.surge_mps = 5.0f;
  CHECK(tx.encode(sp, f) == CodecStatus::out_of_range);
  CHECK(tx.refused() == 1);
  CHECK(tx.nextCounter() == 20 % 16);  // a refused encode does not consume a counter
}
