// Linux SocketCAN backend (the vehicle's CAN interface, or vcan in tests).
//
// open(): interface name checked against IFNAMSIZ, socket(PF_CAN, SOCK_RAW, CAN_RAW), non-blocking,
// SIOCGIFINDEX, CAN FD frames enabled (CAN_RAW_FD_FRAMES), acceptance filters (CAN_RAW_FILTER,
// from the list passed in: typically protocols' rx filters of this node), error frames enabled
// (CAN_RAW_ERR_FILTER = all classes), kernel receive timestamps (SO_TIMESTAMPNS) and kernel drop
// counts (SO_RXQ_OVFL), bind. Every failure closes what was opened and returns a status.
//
// Running: send() writes one frame (EAGAIN/ENOBUFS: the frame goes to a fixed retry queue of
// kCanTxRetryDepth frames, retried by the next send()/service(), never blocking; queue full:
// refused). receive() reads with recvmsg() at most kCanMaxReadsPerReceive datagrams, decoding
// error frames into counters on the way, and returns the first data frame with its kernel receive
// time converted to CLOCK_MONOTONIC microseconds (never earlier than the previous frame's, never
// later than the moment of reading). Kernel drops (SO_RXQ_OVFL) are reported by the kernel with
// the next frame queued after them, and added to rx_overflow then. ENETDOWN/ENODEV (on either path) mark the bus
// down: the socket is closed and service() reopens it every reopen_interval_us until the interface
// is up again (IFF_UP checked before declaring it up).
//
// Memory: all state inside the object; nothing allocates. Not thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/static_vector.hpp"
#include "hal/can_bus.hpp"

namespace uvp::hal {

struct SocketCanOptions {
  bool enable_fd = true;                  // accept and send CAN FD frames
  bool receive_own = false;               // CAN_RAW_RECV_OWN_MSGS (tests only)
  std::int64_t reopen_interval_us = 500000;  // while down: one reopen attempt per interval
};

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() = default;
  ~SocketCanBus() { close(); }

  // Opens `ifname` with `filters` (n <= kCanMaxFilters; n == 0 accepts everything). ok,
  // invalid_argument (name empty/too long, too many filters), not_supported (no CAN in this
  // kernel), bus_down (no such interface or interface down: open() failed but service() will
  // keep trying), io_error. The name and filters are kept for reopening.
  CanStatus open(const char* ifname, const CanFilter* filters, std::size_t n,
                 const SocketCanOptions& options = SocketCanOptions{});
  void close();

  // Runs on an already opened, non-blocking datagram socket `fd` (ownership passes to this
  // object): a descriptor handed over by a supervisor process, or a socketpair in unit tests of
  // the send/retry path. No filters or options are set and a bus-down is not followed by reopen
  // attempts (there is no interface name). invalid_argument for fd < 0.
  CanStatus adoptDescriptor(int fd, const SocketCanOptions& options = SocketCanOptions{});

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& frame) override;
  void service(std::int64_t now_us) override;
  BusState state() const override { return state_; }
  const CanCounters& counters() const override { return counters_; }

  int lastErrno() const { return last_errno_; }
  std::size_t retryQueued() const { return retry_count_; }
  bool isOpen() const { return fd_ >= 0; }

 private:
  CanStatus openSocket();
  CanStatus writeFrame(const CanFrame& frame);  // one write; ok, queued-worthy (would_block), ...
  void flushRetries();
  void markDown(int err);
  void measureClockOffset();

  int fd_ = -1;
  std::array<char, 16> ifname_{};  // IFNAMSIZ
  StaticVector<CanFilter, config::kCanMaxFilters> filters_{};
  SocketCanOptions options_{};
  bool configured_ = false;  // open() got valid arguments: reopen may run
  BusState state_ = BusState::closed;
  std::int64_t next_reopen_us_ = 0;
  std::uint32_t last_kernel_drops_ = 0;
  // CLOCK_MONOTONIC - CLOCK_REALTIME in us, measured at open and refreshed by service() once per
  // second; one offset for many frames keeps their order (per-frame offsets jitter by a few us).
  std::int64_t mono_minus_real_us_ = 0;
  std::int64_t next_offset_update_us_ = 0;
  std::int64_t last_rx_ts_us_ = 0;
  int last_errno_ = 0;
  std::array<CanFrame, config::kCanTxRetryDepth> retry_{};
  std::size_t retry_head_ = 0;
  std::size_t retry_count_ = 0;
  CanCounters counters_{};
};

// Decodes one SocketCAN error frame (can_id with CAN_ERR_FLAG, 8 data bytes as in
// <linux/can/error.h>) into `counters` and returns the bus state it implies (`current` when
// it implies no change). Pure; exposed for unit tests since vcan never produces error frames.
BusState decodeCanErrorFrame(std::uint32_t can_id, const std::uint8_t* data, std::size_t len,
                             BusState current, CanCounters& counters);

}  // namespace uvp::hal
