// The CAN bus interface the firmware talks to. Backends: SocketCAN (hal/socketcan/, vehicle and
// vcan) and in-process (hal/inprocess/, unit tests and the fast simulator). Which one runs is
// decided where the program is wired up; the code using a CanBus never knows.
//
// Contract for every backend:
//  - send() and receive() never block and never allocate.
//  - receive() returns at most one data frame per call and does a bounded amount of work; the
//    caller bounds its reads per tick by calling it at most N times (see receiveSome()).
//  - service(now_us) is called once per control tick: it retries queued sends and, while the
//    bus is down, tries to reopen it at the backend's reopen interval.
//  - Not thread-safe: one thread owns a CanBus object.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/can_frame.hpp"

namespace uvp::hal {

class CanBus {
 public:
  CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  // Sends one frame. ok: handed on; queued: kernel busy, retried by service(); would_block:
  // refused (counted); bus_down; invalid_frame; not_open. O(1) plus one system call.
  virtual CanStatus send(const CanFrame& frame) = 0;

  // Reads one data frame into `frame` (with its receive timestamp). ok, empty, bus_down or
  // not_open. Error frames and malformed datagrams are consumed and counted, never returned.
  virtual CanStatus receive(CanFrame& frame) = 0;

  // Periodic housekeeping (retries, reopen). `now_us` is the caller's monotonic time.
  virtual void service(std::int64_t now_us) = 0;

  virtual BusState state() const = 0;
  virtual const CanCounters& counters() const = 0;

  // Reads up to `max_frames` frames into `out`; returns how many, and the status that ended
  // the loop in `last` (ok when max_frames were read). O(max_frames). Never blocks.
  std::size_t receiveSome(CanFrame* out, std::size_t max_frames, CanStatus& last) {
    last = CanStatus::ok;
    std::size_t n = 0;
    for (; n < max_frames; ++n) {
      last = receive(out[n]);
      if (last != CanStatus::ok) break;
    }
    return n;
  }

 protected:
  ~CanBus() = default;  // not owned through the interface
};

}  // namespace uvp::hal
