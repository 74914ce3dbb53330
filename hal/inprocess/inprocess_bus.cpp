#include "hal/inprocess/inprocess_bus.hpp"

namespace uvp::hal {

bool InProcessEndpoint::accepts(const CanFrame& f) const {
  if (filters_.empty()) return true;
  for (const CanFilter& flt : filters_) {
    if (filterAccepts(flt, f)) return true;
  }
  return false;
}

bool InProcessEndpoint::push(const CanFrame& f) {
  if (count_ >= queue_.size()) return false;
  queue_[(head_ + count_) % queue_.size()] = f;
  ++count_;
  return true;
}

CanStatus InProcessEndpoint::send(const CanFrame& frame) {
  if (hub_ == nullptr) return CanStatus::not_open;
  if (!validFrame(frame)) {
    ++counters_.tx_errors;
    return CanStatus::invalid_frame;
  }
  return hub_->deliver(*this, frame);
}

CanStatus InProcessEndpoint::receive(CanFrame& frame) {
  if (hub_ == nullptr) return CanStatus::not_open;
  if (hub_->down()) return CanStatus::bus_down;
  if (count_ == 0) return CanStatus::empty;
  frame = queue_[head_];
  head_ = (head_ + 1) % queue_.size();
  --count_;
  ++counters_.rx_frames;
  return CanStatus::ok;
}

BusState InProcessEndpoint::state() const {
  if (hub_ == nullptr) return BusState::closed;
  return hub_->down() ? BusState::down : BusState::up;
}

CanStatus InProcessEndpoint::setFilters(const CanFilter* filters, std::size_t n) {
  if (n > filters_.capacity() || (n > 0 && filters == nullptr)) return CanStatus::invalid_argument;
  filters_.clear();
  for (std::size_t i = 0; i < n; ++i) (void)filters_.push_back(filters[i]);  // fits: checked above
  return CanStatus::ok;
}

InProcessEndpoint* InProcessHub::attach() {
  if (attached_ >= endpoints_.size()) return nullptr;
  InProcessEndpoint* ep = &endpoints_[attached_++];
  ep->hub_ = this;
  return ep;
}

void InProcessHub::setDown(bool down) {
  if (down == down_) return;
  down_ = down;
  for (std::size_t i = 0; i < attached_; ++i) {
    if (down) {
      ++endpoints_[i].counters_.bus_down_events;
    } else {
      ++endpoints_[i].counters_.reopen_ok;
    }
  }
}

CanStatus InProcessHub::deliver(InProcessEndpoint& from, const CanFrame& frame) {
  if (down_) {
    ++from.counters_.tx_errors;
    return CanStatus::bus_down;
  }
  // First pass: all or nothing. A full accepting queue refuses the frame for everybody.
  bool refused = false;
  for (std::size_t i = 0; i < attached_; ++i) {
    InProcessEndpoint& ep = endpoints_[i];
    if (&ep == &from || !ep.accepts(frame)) continue;
    if (ep.count_ >= ep.queue_.size()) {
      ++ep.counters_.rx_overflow;
      refused = true;
    }
  }
  if (refused) {
    ++from.counters_.tx_refused;
    return CanStatus::would_block;
  }
  CanFrame stamped = frame;
  stamped.timestamp_us = clock_.nowUs();
  for (std::size_t i = 0; i < attached_; ++i) {
    InProcessEndpoint& ep = endpoints_[i];
    if (&ep == &from) continue;
    if (!ep.accepts(frame)) {
      ++ep.counters_.rx_filtered;
      continue;
    }
    (void)ep.push(stamped);  // room checked in the first pass
  }
  ++from.counters_.tx_frames;
  return CanStatus::ok;
}

}  // namespace uvp::hal
