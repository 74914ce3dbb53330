// Mission state machine of the executive: idle, configured, exploring, paused, complete, aborted,
// fault. Pure logic (no I/O, no clock, no allocation); O(1) per call.
//
//   idle/configured/complete/aborted --configure--> configured   (the spec was accepted by the core)
//   configured --start--> exploring
//   exploring --pause--> paused --resume--> exploring
//   exploring --supervisor fault--> fault --healthy again--> exploring (by itself)
//   fault --pause--> paused (a paused mission stays paused when the fault clears)
//   configured/exploring/paused/fault --abort--> aborted
//   exploring --core reports complete--> complete
// Every command gets an answer: accepted, or refused with a reason; nothing is silently ignored.
// Thread-safety: not thread-safe; the control thread owns it.
#pragma once

#include <cstdint>

namespace uvp::exec {

enum class MissionState : std::uint8_t {
  idle = 0,
  configured,
  exploring,
  paused,
  complete,
  aborted,
  fault,
};
const char* describe(MissionState s);

enum class MissionCommand : std::uint8_t { configure = 0, start, pause, resume, abort };
const char* describe(MissionCommand c);

// Why a command was refused. The first reasons come from the authentication in FlightApp, the
// configure reasons from the core's verdict on the spec. Mapped onto protocols' RefusalReason
// in fw_wire.cpp (bad_crc has no wire value of its own yet: sent as bad_value).
enum class RefusalReason : std::uint8_t {
  none = 0,
  bad_crc,             // E2E CRC wrong
  stale_counter,       // counter repeated (replay) or frame not E2E protected
  wrong_commander,     // sender is not the configured commander
  wrong_state,         // not allowed in the current state
  box_too_large,       // configure: the box does not fit the compiled grid capacity
  bad_resolution,      // configure: resolution not finite and > 0
  bad_depth,           // configure: depth not > 0 or beyond the vehicle's max depth
  bad_value,           // configure: any other field the core refused; or undecodable command
};
const char* describe(RefusalReason r);

struct CommandAnswer {
  bool accepted = false;
  RefusalReason reason = RefusalReason::none;
};

class MissionStateMachine {
 public:
  MissionState state() const { return state_; }

  // May a command be obeyed now? (For configure, the caller then asks the core and reports
  // the result through onConfigureResult.) O(1).
  CommandAnswer check(MissionCommand c) const;

  // Applies an authenticated command. For configure, `core_reason` is the core's verdict on the
  // spec (none = accepted); any other value refuses it with that reason. Returns the answer. O(1).
  CommandAnswer apply(MissionCommand c, RefusalReason core_reason = RefusalReason::none);

  // Supervisor verdict for this tick: exploring <-> fault. O(1).
  void onHealth(bool healthy);
  // The core reports no work left. O(1).
  void onComplete();

  // True in the states where the core is stepped with its own setpoints (exploring only).
  bool driving() const { return state_ == MissionState::exploring; }

 private:
  MissionState state_ = MissionState::idle;
};

}  // namespace uvp::exec
