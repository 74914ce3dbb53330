// SocketCAN backend on real kernel CAN (vcan0/vcan1 inside user-mode Linux; see run_in_uml.sh).
// Run through CTest (label vcan); running it directly on a kernel without CAN fails in open().
#include <catch2/catch.hpp>

#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

#include "hal/candump_log.hpp"
#include "hal/clock.hpp"
#include "hal/socketcan/socketcan_bus.hpp"
#include "protocols/codec.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp::hal;

namespace {

CanFrame mk(std::uint32_t id, bool ext, bool fd, std::uint8_t len, std::uint8_t seed) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.fd = fd;
  f.brs = fd;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed * 31 + i);
  return f;
}

bool same(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.fd == b.fd && a.brs == b.brs &&
         a.len == b.len && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

// Waits (bounded, 1 s) for one frame.
CanStatus receiveWait(SocketCanBus& bus, CanFrame& f, MonotonicClock& clk) {
  const std::int64_t end = clk.nowUs() + 1000000;
  CanStatus s = CanStatus::empty;
  while (clk.nowUs() < end) {
    s = bus.receive(f);
    if (s != CanStatus::empty) return s;
    (void)clk.sleepUntil(clk.nowUs() + 200);
  }
  return s;
}

// Sends a frame through a plain raw socket (error frames cannot go through the backend).
bool rawSend(const char* ifname, canid_t id, const std::uint8_t* data) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
  sockaddr_can addr{};
  bool ok = ioctl(fd, SIOCGIFINDEX, &ifr) == 0;
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  ok = ok && bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  can_frame f{};
  f.can_id = id;
  f.can_dlc = 8;
  std::memcpy(f.data, data, 8);
  ok = ok && write(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  close(fd);
  return ok;
}

// Open file descriptors of this process.
int openDescriptors() {
  int n = 0;
  for (int fd = 0; fd < 1024; ++fd) {
    if (fcntl(fd, F_GETFD) != -1) ++n;
  }
  return n;
}

}  // namespace

TEST_CASE("HAL-09 SocketCAN open of a missing interface: bus_down, retried by service(), nothing leaks",
          "[HAL-15]") {
  const int before = openDescriptors();
  SocketCanOptions opt;
  opt.reopen_interval_us = 1000;
  SocketCanBus bus;
  REQUIRE(bus.open("vcan9", nullptr, 0, opt) == CanStatus::bus_down);
  CHECK(bus.state() == BusState::down);
  for (int i = 0; i < 50; ++i) bus.service(static_cast<std::int64_t>(i) * 2000);
  CHECK(bus.counters().reopen_attempts == 50);
  CHECK(bus.counters().reopen_ok == 0);
  CHECK(openDescriptors() == before);  // every failed attempt closed its socket
  CanFrame f;
  CHECK(bus.send(f) == CanStatus::bus_down);
}

TEST_CASE("HAL-13 SocketCAN round-trips classic/FD, std/ext frames between two sockets on vcan0 with kernel timestamps",
          "[HAL-13]") {
  MonotonicClock clk;
  SocketCanBus a, b, other;
  REQUIRE(a.open("vcan0", nullptr, 0) == CanStatus::ok);
  REQUIRE(b.open("vcan0", nullptr, 0) == CanStatus::ok);
  REQUIRE(other.open("vcan1", nullptr, 0) == CanStatus::ok);
  CHECK(a.state() == BusState::up);
  CanFrame got;
  CHECK(b.receive(got) == CanStatus::empty);  // non-blocking when idle

  const CanFrame frames[] = {mk(0x123, false, false, 8, 1), mk(0x1ABCDEF0, true, false, 3, 2),
                             mk(0x7FF, false, true, 64, 3), mk(0x1FFFFFFF, true, true, 12, 4),
                             mk(0x000, false, false, 0, 5), mk(0x050, false, true, 32, 6)};
  std::int64_t prev_ts = 0;
  for (int dir = 0; dir < 2; ++dir) {
    SocketCanBus& tx = dir == 0 ? a : b;
    SocketCanBus& rx = dir == 0 ? b : a;
    for (const CanFrame& f : frames) {
      const std::int64_t before = clk.nowUs();
      REQUIRE(tx.send(f) == CanStatus::ok);
      REQUIRE(receiveWait(rx, got, clk) == CanStatus::ok);
      const std::int64_t after = clk.nowUs();
      INFO("id " << f.id << " fd " << f.fd << " ts " << got.timestamp_us << " before " << before
                 << " after " << after);
      CHECK(same(got, f));
      // Kernel receive time: between the send and our read (1 ms slack for the clock mapping).
      CHECK(got.timestamp_us >= before - 1000);
      CHECK(got.timestamp_us <= after + 1000);
      CHECK(got.timestamp_us >= prev_ts);
      prev_ts = got.timestamp_us;
    }
  }
  CHECK(a.counters().rx_no_timestamp == 0);
  CHECK(b.counters().rx_frames == 6);
  CHECK(a.counters().tx_frames == 6);
  CHECK(other.receive(got) == CanStatus::empty);  // vcan1 saw nothing of vcan0

  // A burst: all frames arrive in order, timestamps never decrease, steady state allocates nothing.
  int received = 0;
  bool in_order = true;
  bool ts_monotonic = true;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 100; ++i) {
      CanFrame f = mk(0x200, false, (i & 1) != 0, 8, static_cast<std::uint8_t>(i));
      if (a.send(f) != CanStatus::ok) break;
    }
    CanFrame batch[16];
    std::int64_t last_ts = 0;
    for (int round = 0; round < 1000 && received < 100; ++round) {
      CanStatus last = CanStatus::ok;
      const std::size_t n = b.receiveSome(batch, 16, last);  // bounded reads per tick
      for (std::size_t k = 0; k < n; ++k) {
        in_order = in_order && batch[k].data[0] == static_cast<std::uint8_t>(received * 31);
        ts_monotonic = ts_monotonic && batch[k].timestamp_us >= last_ts;
        last_ts = batch[k].timestamp_us;
        ++received;
      }
      if (n == 0) (void)clk.sleepUntil(clk.nowUs() + 500);
    }
  });
  CHECK(received == 100);
  CHECK(in_order);
  CHECK(ts_monotonic);
}

TEST_CASE("HAL-14 SocketCAN acceptance filters from the message set, error frames decoded, kernel drops counted",
          "[HAL-14]") {
  MonotonicClock clk;
  CanFilter filters[uvp::config::kCanMaxFilters];
  std::size_t n = uvp::proto::rxFilters(uvp::proto::Node::fw, filters, uvp::config::kCanMaxFilters);
  REQUIRE(n == 5);
  filters[n++] = CanFilter{0x1ABCDE00, 0x1FFFFF00, true};  // an extended range
  SocketCanBus fw, peer;
  REQUIRE(fw.open("vcan0", filters, n) == CanStatus::ok);
  REQUIRE(peer.open("vcan0", nullptr, 0) == CanStatus::ok);

  struct Case {
    CanFrame f;
    bool pass;
  };
  const Case cases[] = {
      {mk(0x050, false, true, 32, 1), true},    // NavState
      {mk(0x020, false, false, 8, 2), false},   // Setpoints: fw sends these, never receives
      {mk(0x040, false, true, 16, 3), true},    // SonarBeam
      {mk(0x050, true, false, 8, 4), false},    // extended 0x50: other format
      {mk(0x060, false, true, 32, 5), false},   // Heartbeat
      {mk(0x1ABCDE42, true, false, 4, 6), true},
      {mk(0x1ABCDF42, true, false, 4, 7), false},
      {mk(0x011, false, true, 24, 8), true},    // MissionConfigure
      {mk(0x7FF, false, false, 1, 9), false},
  };
  for (const Case& c : cases) REQUIRE(peer.send(c.f) == CanStatus::ok);
  (void)clk.sleepUntil(clk.nowUs() + 20000);
  CanFrame got;
  for (const Case& c : cases) {
    if (!c.pass) continue;
    REQUIRE(receiveWait(fw, got, clk) == CanStatus::ok);
    INFO("expected id " << c.f.id);
    CHECK(same(got, c.f));
  }
  CHECK(fw.receive(got) == CanStatus::empty);
  CHECK(fw.counters().rx_frames == 4);

  // Error frames (injected: vcan has no controller) are consumed, decoded and counted.
  std::uint8_t data[8] = {};
  REQUIRE(rawSend("vcan0", CAN_ERR_FLAG | CAN_ERR_BUSOFF, data));
  data[1] = CAN_ERR_CRTL_RX_PASSIVE;
  REQUIRE(rawSend("vcan0", CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_PROT, data));
  (void)clk.sleepUntil(clk.nowUs() + 20000);
  CHECK(fw.receive(got) == CanStatus::empty);  // error frames never reach the caller
  CHECK(fw.counters().error_frames == 2);
  CHECK(fw.counters().err_bus_off == 1);
  CHECK(fw.counters().err_controller == 1);
  CHECK(fw.counters().err_protocol == 1);
  CHECK(fw.state() == BusState::error_passive);
  std::memset(data, 0, sizeof data);
  REQUIRE(rawSend("vcan0", CAN_ERR_FLAG | CAN_ERR_RESTARTED, data));
  (void)clk.sleepUntil(clk.nowUs() + 20000);
  CHECK(fw.receive(got) == CanStatus::empty);
  CHECK(fw.state() == BusState::up);

  // A receiver that does not read loses frames in the kernel: SO_RXQ_OVFL makes them visible.
  std::uint32_t sent = 0;
  for (int i = 0; i < 3000; ++i) {
    const CanStatus s = peer.send(mk(0x050, false, true, 32, static_cast<std::uint8_t>(i)));
    if (s == CanStatus::ok) ++sent;
    if (s == CanStatus::would_block || s == CanStatus::queued) (void)clk.sleepUntil(clk.nowUs() + 100);
    peer.service(clk.nowUs());
  }
  std::uint32_t read = 0;
  for (int i = 0; i < 5000 && fw.receive(got) == CanStatus::ok; ++i) ++read;
  // The kernel reports drops with the next frame queued after them: send one more.
  REQUIRE(peer.send(mk(0x050, false, true, 32, 0)) == CanStatus::ok);
  ++sent;
  REQUIRE(receiveWait(fw, got, clk) == CanStatus::ok);
  ++read;
  INFO("sent " << sent << " read " << read << " overflow " << fw.counters().rx_overflow
               << " tx queued " << peer.counters().tx_retry_queued << " refused " << peer.counters().tx_refused);
  CHECK(read < sent);
  CHECK(fw.counters().rx_overflow > 0);
  CHECK(read + fw.counters().rx_overflow == sent);
}

TEST_CASE("HAL-15 SocketCAN detects vcan0 going down, reopens when it is back, traffic resumes", "[HAL-15]") {
  MonotonicClock clk;
  SocketCanOptions opt;
  opt.reopen_interval_us = 100000;
  SocketCanBus a, b;
  REQUIRE(a.open("vcan0", nullptr, 0, opt) == CanStatus::ok);
  REQUIRE(b.open("vcan0", nullptr, 0, opt) == CanStatus::ok);
  CanFrame got;
  REQUIRE(a.send(mk(0x100, false, false, 8, 1)) == CanStatus::ok);
  REQUIRE(receiveWait(b, got, clk) == CanStatus::ok);

  REQUIRE(std::system("ip link set vcan0 down") == 0);
  CHECK(a.receive(got) == CanStatus::bus_down);  // the kernel reports ENETDOWN on the socket
  CHECK(a.state() == BusState::down);
  CHECK(a.counters().bus_down_events == 1);
  CHECK(a.send(mk(0x100, false, false, 8, 2)) == CanStatus::bus_down);
  CHECK(b.send(mk(0x100, false, false, 8, 3)) == CanStatus::bus_down);
  CHECK(b.state() == BusState::down);
  // While down, reopen attempts fail (interface not up) and are counted; nothing blocks.
  for (int i = 0; i < 3; ++i) {
    a.service(clk.nowUs());
    (void)clk.sleepUntil(clk.nowUs() + 110000);
  }
  CHECK(a.state() == BusState::down);
  CHECK(a.counters().reopen_attempts >= 3);
  CHECK(a.counters().reopen_ok == 0);

  REQUIRE(std::system("ip link set vcan0 up") == 0);
  const std::int64_t end = clk.nowUs() + 2000000;
  while (clk.nowUs() < end && (a.state() != BusState::up || b.state() != BusState::up)) {
    a.service(clk.nowUs());
    b.service(clk.nowUs());
    (void)clk.sleepUntil(clk.nowUs() + 10000);
  }
  REQUIRE(a.state() == BusState::up);
  REQUIRE(b.state() == BusState::up);
  CHECK(a.counters().reopen_ok == 1);
  CHECK(b.counters().reopen_ok == 1);
  const CanFrame f = mk(0x1234567, true, true, 48, 9);
  REQUIRE(a.send(f) == CanStatus::ok);
  REQUIRE(receiveWait(b, got, clk) == CanStatus::ok);
  CHECK(same(got, f));
  REQUIRE(b.send(mk(0x101, false, false, 2, 4)) == CanStatus::ok);
  REQUIRE(receiveWait(a, got, clk) == CanStatus::ok);
  CHECK(got.id == 0x101);
}

TEST_CASE("HAL-17 candump log format agrees with can-utils: candump -L reads what we send, canplayer replays what we write",
          "[HAL-17]") {
  MonotonicClock clk;
  SocketCanBus bus;
  REQUIRE(bus.open("vcan0", nullptr, 0) == CanStatus::ok);
  const CanFrame frames[] = {mk(0x123, false, false, 4, 1), mk(0x1ABCDEF0, true, false, 8, 2),
                             mk(0x050, false, true, 32, 3), mk(0x1FFFFFFF, true, true, 12, 4)};
  // 1. can-utils' candump logs frames sent through the backend; our parser reads its lines.
  REQUIRE(std::system("candump -L -n 4 -T 5000 vcan0 > /tmp/hal17_candump.log 2>&1 &") == 0);
  (void)clk.sleepUntil(clk.nowUs() + 300000);  // let candump bind
  for (const CanFrame& f : frames) REQUIRE(bus.send(f) == CanStatus::ok);
  const std::int64_t end = clk.nowUs() + 3000000;
  CandumpReader reader;
  int parsed = 0;
  while (clk.nowUs() < end && parsed < 4) {
    (void)clk.sleepUntil(clk.nowUs() + 100000);
    if (reader.open("/tmp/hal17_candump.log") != LogStatus::ok) continue;
    parsed = 0;
    CanFrame g;
    char iface[kCandumpMaxIface];
    LogStatus s;
    while ((s = reader.next(g, iface, sizeof iface)) == LogStatus::ok && parsed < 4) {
      INFO("line " << reader.lineNumber());
      CHECK(same(g, frames[parsed]));
      CHECK(std::string(iface) == "vcan0");
      ++parsed;
    }
    reader.close();
  }
  CHECK(parsed == 4);
  // 2. A log we write is replayed by canplayer onto vcan0 and received by the backend.
  {
    CandumpWriter w;
    REQUIRE(w.open("/tmp/hal17_ours.log") == LogStatus::ok);
    std::int64_t t = 1700000000000000;
    for (const CanFrame& f : frames) {
      CanFrame stamped = f;
      stamped.timestamp_us = t;
      t += 1000;
      REQUIRE(w.write(stamped, "vcan0") == LogStatus::ok);
    }
  }
  CanFrame got;
  while (bus.receive(got) == CanStatus::ok) {
  }
  REQUIRE(std::system("canplayer -t -I /tmp/hal17_ours.log") == 0);
  for (const CanFrame& f : frames) {
    REQUIRE(receiveWait(bus, got, clk) == CanStatus::ok);
    CHECK(same(got, f));
  }
}
