#include "hal/socketcan/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace uvp::hal {

static_assert(IFNAMSIZ == 16, "ifname_ storage assumes IFNAMSIZ == 16");

namespace {

std::int64_t clockUs(clockid_t id) {
  timespec ts{};
  if (clock_gettime(id, &ts) != 0) return 0;
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

bool isDownErrno(int e) { return e == ENETDOWN || e == ENODEV || e == ENXIO; }
bool isBusyErrno(int e) { return e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS; }

}  // namespace

BusState decodeCanErrorFrame(std::uint32_t can_id, const std::uint8_t* data, std::size_t len,
                             BusState current, CanCounters& c) {
  ++c.error_frames;
  BusState s = current;
  const std::uint8_t ctrl = (data != nullptr && len > 1) ? data[1] : 0;
  if ((can_id & CAN_ERR_TX_TIMEOUT) != 0) ++c.err_tx_timeout;
  if ((can_id & CAN_ERR_LOSTARB) != 0) ++c.err_lost_arbitration;
  if ((can_id & CAN_ERR_CRTL) != 0) {
    ++c.err_controller;
    if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) s = BusState::error_passive;
    if ((ctrl & CAN_ERR_CRTL_ACTIVE) != 0) s = BusState::up;
  }
  if ((can_id & CAN_ERR_PROT) != 0) ++c.err_protocol;
  if ((can_id & CAN_ERR_TRX) != 0) ++c.err_transceiver;
  if ((can_id & CAN_ERR_ACK) != 0) ++c.err_no_ack;
  if ((can_id & CAN_ERR_BUSERROR) != 0) ++c.err_bus_error;
  if ((can_id & CAN_ERR_BUSOFF) != 0) {
    ++c.err_bus_off;
    s = BusState::bus_off;
  }
  if ((can_id & CAN_ERR_RESTARTED) != 0) {
    ++c.err_restarted;
    s = BusState::up;
  }
  return s;
}

CanStatus SocketCanBus::open(const char* ifname, const CanFilter* filters, std::size_t n,
                             const SocketCanOptions& options) {
  close();
  configured_ = false;
  if (ifname == nullptr) return CanStatus::invalid_argument;
  const std::size_t len = strnlen(ifname, IFNAMSIZ);
  // IFNAMSIZ includes the terminating NUL: at most 15 characters.
  if (len == 0 || len >= IFNAMSIZ) return CanStatus::invalid_argument;
  if (n > filters_.capacity() || (n > 0 && filters == nullptr)) return CanStatus::invalid_argument;
  if (options.reopen_interval_us <= 0) return CanStatus::invalid_argument;
  ifname_.fill('\0');
  std::memcpy(ifname_.data(), ifname, len);
  filters_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const CanFilter& f = filters[i];
    if (f.id > (f.extended ? kCanExtIdMax : kCanStdIdMax)) return CanStatus::invalid_argument;
    (void)filters_.push_back(f);  // capacity checked above
  }
  options_ = options;
  const CanStatus s = openSocket();
  if (s == CanStatus::ok || s == CanStatus::bus_down) {
    configured_ = true;  // a missing or down interface may come later: service() retries
    if (s == CanStatus::bus_down) {
      state_ = BusState::down;
      ++counters_.bus_down_events;
    }
  }
  return s;
}

CanStatus SocketCanBus::openSocket() {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    last_errno_ = errno;
    return (last_errno_ == EAFNOSUPPORT || last_errno_ == EPROTONOSUPPORT) ? CanStatus::not_supported
                                                                          : CanStatus::io_error;
  }
  // From here on every failure closes the socket before returning.
  auto fail = [&](CanStatus s) {
    last_errno_ = errno;
    (void)::close(fd);  // nothing to do if closing a half-opened socket fails
    return s;
  };
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname_.data(), IFNAMSIZ);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    return fail(errno == ENODEV ? CanStatus::bus_down : CanStatus::io_error);
  }
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) != 0) return fail(CanStatus::io_error);
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    errno = ENETDOWN;
    return fail(CanStatus::bus_down);
  }
  const int on = 1;
  if (options_.enable_fd &&
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) {
    return fail(CanStatus::not_supported);
  }
  if (!filters_.empty()) {
    can_filter kf[config::kCanMaxFilters];
    for (std::size_t i = 0; i < filters_.size(); ++i) {
      const CanFilter& f = filters_[i];
      // Match the frame format too (EFF flag in the mask) and never pass remote frames.
      kf[i].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
      kf[i].can_mask = (f.mask & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf,
                     static_cast<socklen_t>(sizeof(can_filter) * filters_.size())) != 0) {
      return fail(CanStatus::io_error);
    }
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;  // every error class
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) {
    return fail(CanStatus::io_error);
  }
  const int own = options_.receive_own ? 1 : 0;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) != 0) {
    return fail(CanStatus::io_error);
  }
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) return fail(CanStatus::io_error);
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0) return fail(CanStatus::io_error);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    return fail(isDownErrno(errno) ? CanStatus::bus_down : CanStatus::io_error);
  }
  fd_ = fd;
  state_ = BusState::up;
  measureClockOffset();
  last_kernel_drops_ = 0;
  last_errno_ = 0;
  return CanStatus::ok;
}

CanStatus SocketCanBus::adoptDescriptor(int fd, const SocketCanOptions& options) {
  close();
  configured_ = false;
  if (fd < 0) return CanStatus::invalid_argument;
  options_ = options;
  fd_ = fd;
  state_ = BusState::up;
  last_kernel_drops_ = 0;
  measureClockOffset();
  return CanStatus::ok;
}

void SocketCanBus::measureClockOffset() {
  // Bracket the realtime read by two monotonic reads; the midpoint pairs them within ~1 us.
  const std::int64_t m1 = clockUs(CLOCK_MONOTONIC);
  const std::int64_t r = clockUs(CLOCK_REALTIME);
  const std::int64_t m2 = clockUs(CLOCK_MONOTONIC);
  mono_minus_real_us_ = (m1 + (m2 - m1) / 2) - r;
  next_offset_update_us_ = m2 + 1000000;
}

void SocketCanBus::close() {
  if (fd_ >= 0) {
    (void)::close(fd_);  // the descriptor is gone either way
    fd_ = -1;
  }
  state_ = BusState::closed;
  retry_count_ = 0;
  retry_head_ = 0;
}

void SocketCanBus::markDown(int err) {
  last_errno_ = err;
  if (fd_ >= 0) {
    (void)::close(fd_);
    fd_ = -1;
  }
  if (state_ != BusState::down) ++counters_.bus_down_events;
  state_ = BusState::down;
  counters_.tx_dropped_down += static_cast<std::uint32_t>(retry_count_);
  retry_count_ = 0;
  retry_head_ = 0;
  next_reopen_us_ = 0;  // first reopen attempt at the next service()
}

CanStatus SocketCanBus::writeFrame(const CanFrame& frame) {
  ssize_t n = 0;
  std::size_t want = 0;
  const canid_t id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u);
  if (frame.fd) {
    canfd_frame kf{};
    kf.can_id = id;
    kf.len = frame.len;
    kf.flags = static_cast<std::uint8_t>(frame.brs ? CANFD_BRS : 0);
    std::memcpy(kf.data, frame.data.data(), frame.len);
    want = CANFD_MTU;
    n = ::send(fd_, &kf, want, MSG_DONTWAIT | MSG_NOSIGNAL);  // never block, never SIGPIPE
  } else {
    can_frame kf{};
    kf.can_id = id;
    kf.can_dlc = frame.len;
    std::memcpy(kf.data, frame.data.data(), frame.len);
    want = CAN_MTU;
    n = ::send(fd_, &kf, want, MSG_DONTWAIT | MSG_NOSIGNAL);  // never block, never SIGPIPE
  }
  if (n == static_cast<ssize_t>(want)) return CanStatus::ok;
  if (n >= 0) return CanStatus::io_error;  // short write: not expected from a raw CAN socket
  const int e = errno;
  last_errno_ = e;
  if (isBusyErrno(e)) return CanStatus::would_block;
  if (isDownErrno(e)) return CanStatus::bus_down;
  if (e == EINVAL) return CanStatus::invalid_frame;
  return CanStatus::io_error;
}

void SocketCanBus::flushRetries() {
  // Bounded by the queue depth; stops at the first frame the kernel still refuses.
  while (retry_count_ > 0 && fd_ >= 0) {
    const CanStatus s = writeFrame(retry_[retry_head_]);
    if (s == CanStatus::would_block) return;
    if (s == CanStatus::bus_down) {
      markDown(last_errno_);
      return;
    }
    if (s == CanStatus::ok) {
      ++counters_.tx_frames;
      ++counters_.tx_retried_ok;
    } else {
      ++counters_.tx_errors;
    }
    retry_head_ = (retry_head_ + 1) % retry_.size();
    --retry_count_;
  }
}

CanStatus SocketCanBus::send(const CanFrame& frame) {
  if (fd_ < 0) return configured_ ? CanStatus::bus_down : CanStatus::not_open;
  if (!validFrame(frame) || (frame.fd && !options_.enable_fd)) {
    ++counters_.tx_errors;
    return CanStatus::invalid_frame;
  }
  flushRetries();  // keep the order: older frames first
  if (fd_ < 0) return CanStatus::bus_down;
  CanStatus s = CanStatus::would_block;
  if (retry_count_ == 0) s = writeFrame(frame);
  switch (s) {
    case CanStatus::ok:
      ++counters_.tx_frames;
      return CanStatus::ok;
    case CanStatus::would_block:
      if (retry_count_ < retry_.size()) {
        retry_[(retry_head_ + retry_count_) % retry_.size()] = frame;
        ++retry_count_;
        ++counters_.tx_retry_queued;
        return CanStatus::queued;
      }
      ++counters_.tx_refused;
      return CanStatus::would_block;
    case CanStatus::bus_down:
      markDown(last_errno_);
      return CanStatus::bus_down;
    default:
      ++counters_.tx_errors;
      return s;
  }
}

CanStatus SocketCanBus::receive(CanFrame& frame) {
  if (fd_ < 0) return configured_ ? CanStatus::bus_down : CanStatus::not_open;
  for (std::size_t k = 0; k < config::kCanMaxReadsPerReceive; ++k) {
    canfd_frame kf{};
    iovec iov{&kf, sizeof kf};
    alignas(cmsghdr) std::uint8_t control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EAGAIN || e == EWOULDBLOCK) return CanStatus::empty;
      if (e == EINTR) continue;
      if (isDownErrno(e)) {
        markDown(e);
        return CanStatus::bus_down;
      }
      last_errno_ = e;
      ++counters_.rx_errors;
      return CanStatus::io_error;
    }
    if (n != static_cast<ssize_t>(CAN_MTU) && n != static_cast<ssize_t>(CANFD_MTU)) {
      ++counters_.rx_invalid;
      continue;
    }
    bool have_ts = false;
    timespec ts{};
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS && c->cmsg_len >= CMSG_LEN(sizeof ts)) {
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        have_ts = true;
      } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        counters_.rx_overflow += drops - last_kernel_drops_;  // kernel total; wraps like ours
        last_kernel_drops_ = drops;
      }
    }
    if ((kf.can_id & CAN_ERR_FLAG) != 0) {
      state_ = decodeCanErrorFrame(kf.can_id & CAN_ERR_MASK, kf.data, kf.len, state_, counters_);
      continue;
    }
    if ((kf.can_id & CAN_RTR_FLAG) != 0) {
      ++counters_.rx_invalid;
      continue;
    }
    CanFrame f{};
    f.extended = (kf.can_id & CAN_EFF_FLAG) != 0;
    f.id = kf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.fd = n == static_cast<ssize_t>(CANFD_MTU);
    f.brs = f.fd && (kf.flags & CANFD_BRS) != 0;
    f.len = kf.len;
    if (!validLength(f.fd, f.len)) {
      ++counters_.rx_invalid;
      continue;
    }
    std::memcpy(f.data.data(), kf.data, f.len);
    const std::int64_t mono_now = clockUs(CLOCK_MONOTONIC);
    std::int64_t t = mono_now;
    if (have_ts) {
      // The kernel stamps with CLOCK_REALTIME; map it onto the monotonic clock.
      t = static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000 + mono_minus_real_us_;
      if (t > mono_now) t = mono_now;  // not in the future (offset error or a wall-clock step)
    } else {
      ++counters_.rx_no_timestamp;
    }
    if (t < last_rx_ts_us_) t = last_rx_ts_us_;  // keep arrival order monotonic
    last_rx_ts_us_ = t;
    f.timestamp_us = t;
    frame = f;
    ++counters_.rx_frames;
    return CanStatus::ok;
  }
  return CanStatus::empty;  // read budget used up by error frames / invalid datagrams
}

void SocketCanBus::service(std::int64_t now_us) {
  if (fd_ >= 0) {
    flushRetries();
    if (clockUs(CLOCK_MONOTONIC) >= next_offset_update_us_) measureClockOffset();
    return;
  }
  if (!configured_ || now_us < next_reopen_us_) return;
  ++counters_.reopen_attempts;
  const CanStatus s = openSocket();
  if (s == CanStatus::ok) {
    ++counters_.reopen_ok;
  } else {
    state_ = BusState::down;
    next_reopen_us_ = now_us + options_.reopen_interval_us;
  }
}

}  // namespace uvp::hal
