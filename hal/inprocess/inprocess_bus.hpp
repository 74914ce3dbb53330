// In-process CAN: a hub connecting up to kCanInProcessMaxEndpoints endpoints in one process, for
// unit tests and the fast simulator. Behaves like one shared bus: a frame sent by one endpoint
// reaches every other endpoint whose filters accept it (never the sender itself), stamped with
// the hub's Clock at the moment of sending.
//
// Queues: each endpoint has a fixed queue of kCanInProcessQueueDepth frames. Policy when full:
// the newest frame is REFUSED for the whole bus (send() returns would_block, the sender counts
// tx_refused, the full endpoint counts rx_overflow), so a frame is either seen by all accepting
// endpoints or by none, like an arbitration lost and retried later.
// Faults: setDown(true) makes every endpoint report bus_down (counted) until setDown(false).
// Memory: everything lives inside the hub object (about 180 KB); nothing allocates.
// Thread-safety: none; one thread drives the hub and all its endpoints.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/static_vector.hpp"
#include "hal/can_bus.hpp"
#include "hal/clock.hpp"

namespace uvp::hal {

class InProcessHub;

class InProcessEndpoint final : public CanBus {
 public:
  InProcessEndpoint() = default;
  ~InProcessEndpoint() = default;

  // Delivers to the other endpoints. ok, would_block (some accepting queue full: nobody gets
  // it), bus_down, invalid_frame, not_open (endpoint not attached). O(endpoints).
  CanStatus send(const CanFrame& frame) override;
  // Oldest queued frame. ok, empty, bus_down, not_open. O(1).
  CanStatus receive(CanFrame& frame) override;
  void service(std::int64_t /*now_us*/) override {}
  BusState state() const override;
  const CanCounters& counters() const override { return counters_; }

  // Replaces the acceptance filters (empty list: accept all). invalid_argument when more than
  // kCanMaxFilters are given (filters unchanged then). O(n).
  CanStatus setFilters(const CanFilter* filters, std::size_t n);
  std::size_t queued() const { return count_; }
  static constexpr std::size_t queueCapacity() { return config::kCanInProcessQueueDepth; }

 private:
  friend class InProcessHub;
  bool accepts(const CanFrame& f) const;
  bool push(const CanFrame& f);

  InProcessHub* hub_ = nullptr;
  std::array<CanFrame, config::kCanInProcessQueueDepth> queue_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  StaticVector<CanFilter, config::kCanMaxFilters> filters_{};
  CanCounters counters_{};
};

class InProcessHub {
 public:
  // `clock` stamps every delivered frame; it must outlive the hub.
  explicit InProcessHub(Clock& clock) : clock_(clock) {}
  InProcessHub(const InProcessHub&) = delete;
  InProcessHub& operator=(const InProcessHub&) = delete;

  // Hands out the next free endpoint, or nullptr when all kCanInProcessMaxEndpoints are taken.
  // The endpoint lives as long as the hub. O(1).
  InProcessEndpoint* attach();
  // Simulates the interface going down (true) or coming back (false). O(endpoints).
  void setDown(bool down);
  bool down() const { return down_; }
  std::size_t attached() const { return attached_; }

 private:
  friend class InProcessEndpoint;
  CanStatus deliver(InProcessEndpoint& from, const CanFrame& frame);

  Clock& clock_;
  std::array<InProcessEndpoint, config::kCanInProcessMaxEndpoints> endpoints_{};
  std::size_t attached_ = 0;
  bool down_ = false;
};

}  // namespace uvp::hal
