#include "firmware/exec/mission_fsm.hpp"

namespace uvp::exec {

const char* describe(MissionState s) {
  switch (s) {
    case MissionState::idle: return "idle";
    case MissionState::configured: return "configured";
    case MissionState::exploring: return "exploring";
    case MissionState::paused: return "paused";
    case MissionState::complete: return "complete";
    case MissionState::aborted: return "aborted";
    case MissionState::fault: return "fault";
  }
  return "unknown";
}

const char* describe(MissionCommand c) {
  switch (c) {
    case MissionCommand::configure: return "configure";
    case MissionCommand::start: return "start";
    case MissionCommand::pause: return "pause";
    case MissionCommand::resume: return "resume";
    case MissionCommand::abort: return "abort";
  }
  return "unknown";
}

const char* describe(RefusalReason r) {
  switch (r) {
    case RefusalReason::none: return "none";
    case RefusalReason::bad_crc: return "bad CRC";
    case RefusalReason::stale_counter: return "stale or repeated counter";
    case RefusalReason::wrong_commander: return "sender is not the configured commander";
    case RefusalReason::wrong_state: return "not allowed in the current state";
    case RefusalReason::box_too_large: return "box does not fit the grid capacity";
    case RefusalReason::bad_resolution: return "bad resolution";
    case RefusalReason::bad_depth: return "bad depth or beyond the vehicle's max depth";
    case RefusalReason::bad_value: return "a field of the command is invalid";
  }
  return "unknown";
}

CommandAnswer MissionStateMachine::check(MissionCommand c) const {
  bool ok = false;
  const MissionState s = state_;
  switch (c) {
    case MissionCommand::configure:
      // Never re-plan under a running mission: pause is not enough, abort first.
      ok = s == MissionState::idle || s == MissionState::configured ||
           s == MissionState::complete || s == MissionState::aborted;
      break;
    case MissionCommand::start: ok = s == MissionState::configured; break;
    case MissionCommand::pause: ok = s == MissionState::exploring || s == MissionState::fault; break;
    case MissionCommand::resume: ok = s == MissionState::paused; break;
    case MissionCommand::abort:
      ok = s == MissionState::configured || s == MissionState::exploring ||
           s == MissionState::paused || s == MissionState::fault;
      break;
  }
  return ok ? CommandAnswer{true, RefusalReason::none}
            : CommandAnswer{false, RefusalReason::wrong_state};
}

CommandAnswer MissionStateMachine::apply(MissionCommand c, RefusalReason core_reason) {
  const CommandAnswer a = check(c);
  if (!a.accepted) return a;
  switch (c) {
    case MissionCommand::configure:
      if (core_reason != RefusalReason::none) return CommandAnswer{false, core_reason};
      state_ = MissionState::configured;
      break;
    case MissionCommand::start: state_ = MissionState::exploring; break;
    case MissionCommand::pause: state_ = MissionState::paused; break;
    // Resume goes to exploring; the next onHealth() moves it to fault if still unhealthy.
    case MissionCommand::resume: state_ = MissionState::exploring; break;
    case MissionCommand::abort: state_ = MissionState::aborted; break;
  }
  return a;
}

void MissionStateMachine::onHealth(bool healthy) {
  if (!healthy && state_ == MissionState::exploring) state_ = MissionState::fault;
  if (healthy && state_ == MissionState::fault) state_ = MissionState::exploring;
}

void MissionStateMachine::onComplete() {
  if (state_ == MissionState::exploring) state_ = MissionState::complete;
}

}  // namespace uvp::exec
