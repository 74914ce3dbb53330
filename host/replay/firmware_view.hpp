// The firmware as the host tools see it from outside: its figure data (from an Explorer) and its
// output frames (decoded into the simulator's actuator commands and status). One place for both,
// shared by the in-process simulator, the --can simulator and the replay.
#pragma once

#include <cstdint>
#include <vector>

#include "firmware/core/mission/explorer.hpp"
#include "hal/can_frame.hpp"
#include "protocols/message_set.hpp"
#include "host/sim/autonomy.hpp"

namespace uvp::replay {

// --- Figure data of an Explorer ---------------------------------------------------------------
std::vector<sim::ViewpointMark> selectedViewpoints(const Explorer& explorer);
std::vector<sim::ViewpointMark> discardedViewpoints(const Explorer& explorer);
std::vector<Vec2f> plannedPath(const Explorer& explorer);
// Risk at every cell centre; false before the risk map was first computed.
bool riskLayer(const Explorer& explorer, sim::FloatLayer& out);

// --- Commands the topside sends ---------------------------------------------------------------
// The operator's mission inputs as the configure command.
proto::MissionConfigureMsg configureCommand(const sim::MissionSetup& setup,
                                            std::uint8_t commander_id, std::uint8_t request_seq);
// A start/pause/resume/abort command.
proto::MissionControlMsg controlCommand(proto::MissionCommand command, std::uint8_t commander_id,
                                        std::uint8_t request_seq);

// --- Frames the firmware sends ------------------------------------------------------------------
// What the latest firmware frames said besides the actuator commands.
struct FirmwareStatus {
  bool got_heartbeat = false;
  std::uint8_t state = 0;             // proto::FirmwareState of the last heartbeat or reply
  std::uint16_t heap_allocs_after_init = 0;  // from the last heartbeat
  bool got_reply = false;             // a MissionReply for `reply_commander` arrived
  std::uint8_t reply_commander = 0;   // only replies to this commander count
  bool reply_accepted = false;
  std::uint8_t reply_reason = 0;      // proto::RefusalReason
  std::uint8_t reply_seq = 0;
};

// Decodes one frame sent by the firmware: Setpoints and ServoCommand into `out` (when not null),
// Heartbeat and MissionReply into `status`. Frames of other messages and frames that do not
// decode leave both unchanged. Returns true when the frame decoded as a firmware message.
bool decodeFirmwareFrame(const hal::CanFrame& frame, sim::ActuatorCommands* out,
                         FirmwareStatus& status);

}  // namespace uvp::replay
