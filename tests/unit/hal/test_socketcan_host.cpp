// SocketCAN backend checks that need no CAN in the kernel (the vcan tests cover real traffic):
// argument checks, behaviour without CAN, error-frame decoding (vcan never makes error frames).
#include <catch2/catch.hpp>

#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include "hal/socketcan/socketcan_bus.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp::hal;

TEST_CASE("HAL-09 SocketCAN open checks the interface name and filter count", "[hal][HAL-09]") {
  SocketCanBus bus;
  CHECK(bus.open("", nullptr, 0) == CanStatus::invalid_argument);
  CHECK(bus.open("sixteen_chars_xx", nullptr, 0) == CanStatus::invalid_argument);  // IFNAMSIZ = 16 incl. NUL
  CHECK(bus.open(nullptr, nullptr, 0) == CanStatus::invalid_argument);
  CanFilter many[uvp::config::kCanMaxFilters + 1] = {};
  CHECK(bus.open("vcan0", many, uvp::config::kCanMaxFilters + 1) == CanStatus::invalid_argument);
  const CanFilter bad{0x800, 0x7FF, false};
  CHECK(bus.open("vcan0", &bad, 1) == CanStatus::invalid_argument);
  CHECK_FALSE(bus.isOpen());
  CanFrame f;
  CHECK(bus.send(f) == CanStatus::not_open);
  CHECK(bus.receive(f) == CanStatus::not_open);
  CHECK(bus.state() == BusState::closed);
}

TEST_CASE("HAL-09 SocketCAN open fails cleanly where the kernel has no CAN or no such interface", "[hal][HAL-09]") {
  SocketCanBus bus;
  const CanStatus s = bus.open("nocan_if0", nullptr, 0);
  // No CAN in this kernel: not_supported. With CAN but no such interface: bus_down (retried).
  CHECK((s == CanStatus::not_supported || s == CanStatus::bus_down));
  CHECK_FALSE(bus.isOpen());
  CanFrame f;
  UVP_REQUIRE_NO_ALLOCATIONS({
    (void)bus.send(f);
    (void)bus.receive(f);
    bus.service(0);
  });
}

TEST_CASE("HAL-10 error frames are decoded into counters and bus state", "[hal][HAL-10]") {
  CanCounters c;
  std::uint8_t data[8] = {};
  BusState s = decodeCanErrorFrame(CAN_ERR_BUSOFF, data, 8, BusState::up, c);
  CHECK(s == BusState::bus_off);
  CHECK(c.err_bus_off == 1);
  s = decodeCanErrorFrame(CAN_ERR_RESTARTED, data, 8, s, c);
  CHECK(s == BusState::up);
  CHECK(c.err_restarted == 1);
  data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  s = decodeCanErrorFrame(CAN_ERR_CRTL, data, 8, s, c);
  CHECK(s == BusState::error_passive);
  CHECK(c.err_controller == 1);
  data[1] = CAN_ERR_CRTL_ACTIVE;
  s = decodeCanErrorFrame(CAN_ERR_CRTL, data, 8, s, c);
  CHECK(s == BusState::up);
  s = decodeCanErrorFrame(CAN_ERR_PROT | CAN_ERR_ACK | CAN_ERR_LOSTARB | CAN_ERR_TX_TIMEOUT |
                              CAN_ERR_TRX | CAN_ERR_BUSERROR,
                          data, 8, s, c);
  CHECK(s == BusState::up);
  CHECK(c.err_protocol == 1);
  CHECK(c.err_no_ack == 1);
  CHECK(c.err_lost_arbitration == 1);
  CHECK(c.err_tx_timeout == 1);
  CHECK(c.err_transceiver == 1);
  CHECK(c.err_bus_error == 1);
  CHECK(c.error_frames == 5);
}

namespace {
// Reads one datagram from the far end of the socketpair; false when none is waiting.
bool drainOne(int fd, canfd_frame& out) {
  return recv(fd, &out, sizeof out, MSG_DONTWAIT) > 0;
}
}  // namespace

TEST_CASE("HAL-16 EAGAIN on send: frame kept in the retry queue, sent in order later, never blocking",
          "[hal][HAL-16]") {
  int sv[2];
  REQUIRE(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, sv) == 0);
  // A small send buffer so the pair fills after a few frames.
  const int small = 4096;
  REQUIRE(setsockopt(sv[0], SOL_SOCKET, SO_SNDBUF, &small, sizeof small) == 0);
  SocketCanBus bus;
  REQUIRE(bus.adoptDescriptor(sv[0]) == CanStatus::ok);
  CanFrame f;
  f.id = 0x123;
  f.len = 8;
  std::uint32_t ok = 0, queued = 0, refused = 0;
  std::uint8_t seq = 0;
  UVP_REQUIRE_NO_ALLOCATIONS({
    for (int i = 0; i < 2000 && refused == 0; ++i) {
      f.data[0] = seq++;
      const CanStatus s = bus.send(f);
      if (s == CanStatus::ok) ++ok;
      if (s == CanStatus::queued) ++queued;
      if (s == CanStatus::would_block) ++refused;
    }
  });
  INFO("ok " << ok << " queued " << queued << " refused " << refused);
  REQUIRE(ok > 0);
  CHECK(queued == uvp::config::kCanTxRetryDepth);
  CHECK(refused == 1);
  CHECK(bus.retryQueued() == uvp::config::kCanTxRetryDepth);
  CHECK(bus.counters().tx_retry_queued == uvp::config::kCanTxRetryDepth);
  CHECK(bus.counters().tx_refused == 1);
  // The peer drains; service() flushes the retry queue, in order, with no frame lost or duplicated.
  canfd_frame got{};
  std::uint8_t expect = 0;
  std::uint32_t received = 0;
  bool in_order = true;
  for (int round = 0; round < 100 && received < ok + queued; ++round) {
    while (drainOne(sv[1], got)) {
      in_order = in_order && got.data[0] == expect;
      ++expect;
      ++received;
    }
    bus.service(0);
  }
  CHECK(in_order);
  CHECK(received == ok + queued);
  CHECK(bus.retryQueued() == 0);
  CHECK(bus.counters().tx_retried_ok == uvp::config::kCanTxRetryDepth);
  CHECK(bus.counters().tx_frames == ok + queued);
  // The peer going away looks like an I/O error, not a crash; the bus stays usable afterwards.
  close(sv[1]);
  f.data[0] = 0xEE;
  CHECK(bus.send(f) != CanStatus::ok);
}
