#include "hal/can_frame.hpp"

namespace uvp::hal {

const char* describe(CanStatus status) {
  switch (status) {
    case CanStatus::ok: return "ok";
    case CanStatus::queued: return "queued for retry (bus busy)";
    case CanStatus::would_block: return "refused: no room to send";
    case CanStatus::empty: return "no frame";
    case CanStatus::bus_down: return "bus down";
    case CanStatus::invalid_frame: return "invalid frame";
    case CanStatus::invalid_argument: return "invalid argument";
    case CanStatus::not_supported: return "CAN not supported here";
    case CanStatus::not_open: return "bus not open";
    case CanStatus::io_error: return "I/O error";
  }
  return "unknown status";
}

const char* describe(BusState state) {
  switch (state) {
    case BusState::closed: return "closed";
    case BusState::up: return "up";
    case BusState::error_passive: return "error passive";
    case BusState::bus_off: return "bus off";
    case BusState::down: return "down";
  }
  return "unknown state";
}

}  // namespace uvp::hal
