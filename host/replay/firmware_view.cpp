#include "host/replay/firmware_view.hpp"

#include "protocols/codec.hpp"

namespace uvp::replay {

std::vector<sim::ViewpointMark> selectedViewpoints(const Explorer& explorer) {
  std::vector<sim::ViewpointMark> out;
  for (const Viewpoint& v : explorer.viewpoints()) out.push_back({v.position_ne, v.heading_rad});
  return out;
}

std::vector<sim::ViewpointMark> discardedViewpoints(const Explorer& explorer) {
  std::vector<sim::ViewpointMark> out;
  for (const DiscardedViewpoint& d : explorer.discardedViewpoints()) {
    out.push_back({d.viewpoint.position_ne, d.viewpoint.heading_rad});
  }
  return out;
}

std::vector<Vec2f> plannedPath(const Explorer& explorer) {
  const Path& path = explorer.flownPath();
  return std::vector<Vec2f>(path.points_ne.begin(), path.points_ne.end());
}

bool riskLayer(const Explorer& explorer, sim::FloatLayer& out) {
  const RiskMap& risk = explorer.riskMap();
  if (!risk.ready()) return false;
  out.geometry = risk.geometry();
  out.values.assign(static_cast<std::size_t>(out.geometry.cellCount()), 0.0f);
  for (std::int32_t i = 0; i < out.geometry.cellCount(); ++i) {
    out.values[static_cast<std::size_t>(i)] =
        risk.risk(out.geometry.centreOf(out.geometry.coordOf(i)));
  }
  return true;
}

proto::MissionConfigureMsg configureCommand(const sim::MissionSetup& setup,
                                            std::uint8_t commander_id, std::uint8_t request_seq) {
  proto::MissionConfigureMsg c;
  c.commander_id = commander_id;
  c.request_seq = request_seq;
  c.camera_side = setup.camera_side;
  c.origin_north_m = setup.box_origin_ne.x();
  c.origin_east_m = setup.box_origin_ne.y();
  c.size_north_m = setup.box_size_ne.x();
  c.size_east_m = setup.box_size_ne.y();
  c.resolution_m = setup.resolution_m;
  c.depth_m = setup.depth_m;
  return c;
}

proto::MissionControlMsg controlCommand(proto::MissionCommand command, std::uint8_t commander_id,
                                        std::uint8_t request_seq) {
  proto::MissionControlMsg m;
  m.commander_id = commander_id;
  m.command = command;
  m.request_seq = request_seq;
  return m;
}

bool decodeFirmwareFrame(const hal::CanFrame& f, sim::ActuatorCommands* out,
                         FirmwareStatus& status) {
  std::uint8_t counter = 0;
  if (f.id == proto::messageDef<proto::SetpointsMsg>().id) {
    proto::SetpointsMsg m;
    if (proto::decode(f, m, counter) != proto::CodecStatus::ok) return false;
    if (out != nullptr) {
      out->surge_mps = m.surge_mps;
      out->heading_rad = m.heading_rad;
      out->depth_m = m.depth_m;
    }
    return true;
  }
  if (f.id == proto::messageDef<proto::ServoCommandMsg>().id) {
    proto::ServoCommandMsg m;
    if (proto::decode(f, m, counter) != proto::CodecStatus::ok) return false;
    if (out != nullptr) {
      out->has_sonar_sector = true;
      out->sonar_left_rad = m.left_limit_rad;
      out->sonar_right_rad = m.right_limit_rad;
      out->sonar_step_rad = m.step_rad;
    }
    return true;
  }
  if (f.id == proto::messageDef<proto::HeartbeatMsg>().id) {
    proto::HeartbeatMsg m;
    if (proto::decode(f, m, counter) != proto::CodecStatus::ok) return false;
    status.got_heartbeat = true;
    status.state = static_cast<std::uint8_t>(m.state);
    status.heap_allocs_after_init = m.heap_allocs_after_init;
    return true;
  }
  if (f.id == proto::messageDef<proto::MissionReplyMsg>().id) {
    proto::MissionReplyMsg m;
    if (proto::decode(f, m, counter) != proto::CodecStatus::ok) return false;
    if (m.commander_id == status.reply_commander) {
      status.got_reply = true;
      status.reply_accepted = m.result == proto::ReplyResult::accepted;
      status.reply_reason = static_cast<std::uint8_t>(m.reason);
      status.reply_seq = m.request_seq;
      status.state = static_cast<std::uint8_t>(m.state);
    }
    return true;
  }
  return false;
}

}  // namespace uvp::replay
