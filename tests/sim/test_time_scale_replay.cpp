// Unit tests: hal/time_scaled.hpp (the --time-scale test aid), uvp-fw's --time-scale option,
// and the replay's tick schedule (host/replay, REP-xx in host/replay/sdd.md).
#include <catch2/catch.hpp>

#include "firmware/exec/fw_config.hpp"
#include "hal/clock.hpp"
#include "hal/inprocess/inprocess_bus.hpp"
#include "hal/time_scaled.hpp"
#include "host/replay/replay.hpp"
#include "protocols/channel.hpp"
#include "protocols/codec.hpp"

using namespace uvp;

TEST_CASE("REP-05 TimeScaledClock: now = inner * K, sleepUntil lands at or after the deadline", "[REP-05]") {
  hal::ManualClock inner(1000);
  hal::TimeScaledClock c(inner, 5);
  CHECK(c.nowUs() == 5000);
  CHECK(c.sleepUntil(7003) == hal::ClockStatus::ok);
  CHECK(inner.nowUs() == 1401);  // ceil(7003 / 5)
  CHECK(c.nowUs() >= 7003);
  CHECK(c.sleepUntil(10) == hal::ClockStatus::deadline_passed);
  hal::TimeScaledClock one(inner, 1);  // K = 1: pass-through
  CHECK(one.nowUs() == inner.nowUs());
  hal::TimeScaledClock clamped(inner, 0);
  CHECK(clamped.scale() == 1);
  CHECK_FALSE(hal::validTimeScale(0));
  CHECK(hal::validTimeScale(1000));
  CHECK_FALSE(hal::validTimeScale(1001));
}

TEST_CASE("REP-05 TimeScaledBus scales receive timestamps onto the mission timeline", "[REP-05]") {
  hal::ManualClock clock(2000);
  hal::InProcessHub hub(clock);
  hal::InProcessEndpoint* a = hub.attach();
  hal::InProcessEndpoint* b = hub.attach();
  hal::TimeScaledBus scaled(*b, 8);
  hal::CanFrame f;
  f.id = 0x123;
  f.len = 1;
  REQUIRE(a->send(f) == hal::CanStatus::ok);
  hal::CanFrame got;
  REQUIRE(scaled.receive(got) == hal::CanStatus::ok);
  CHECK(got.timestamp_us == 16000);
  CHECK(scaled.receive(got) == hal::CanStatus::empty);
  CHECK(scaled.send(f) == hal::CanStatus::ok);  // sends pass through
  CHECK(a->queued() == 1);
}

TEST_CASE("REP-06 uvp-fw --time-scale K parses 1..1000 and refuses the rest", "[REP-06]") {
  {
    const char* argv[] = {"uvp-fw", "--can", "vcan0", "--time-scale", "5"};
    exec::CommandLine cl;
    exec::CmdLineDiagnostic d;
    REQUIRE(exec::parseCommandLine(5, argv, cl, d) == exec::CmdLineError::ok);
    CHECK(cl.time_scale == 5);
  }
  {
    const char* argv[] = {"uvp-fw", "--can", "vcan0"};
    exec::CommandLine cl;
    exec::CmdLineDiagnostic d;
    REQUIRE(exec::parseCommandLine(3, argv, cl, d) == exec::CmdLineError::ok);
    CHECK(cl.time_scale == 1);
  }
  for (const char* bad : {"0", "1001", "-2", "2.5", "x", "99999"}) {
    const char* argv[] = {"uvp-fw", "--can", "vcan0", "--time-scale", bad};
    exec::CommandLine cl;
    exec::CmdLineDiagnostic d;
    CHECK(exec::parseCommandLine(5, argv, cl, d) == exec::CmdLineError::bad_value);
    CHECK(d.arg_index == 4);
  }
  const char* dup[] = {"uvp-fw", "--can", "vcan0", "--time-scale", "2", "--time-scale", "3"};
  exec::CommandLine cl;
  exec::CmdLineDiagnostic d;
  CHECK(exec::parseCommandLine(7, dup, cl, d) == exec::CmdLineError::duplicate_option);
}

TEST_CASE("REP-04 the firmware config written for replay reads back unchanged", "[REP-04]") {
  exec::FwConfig c;
  c.seed = 12345;
  c.max_speed_mps = 0.37f;
  c.vehicle_radius_m = 0.65f;
  c.lock_memory = false;
  const std::string text = replay::formatFwConfig(c);
  exec::FwConfig back;
  exec::ConfigDiagnostic diag;
  REQUIRE(exec::parseConfig(text.data(), text.size(), back, diag) == exec::ConfigError::ok);
  CHECK(back.seed == 12345);
  CHECK(back.max_speed_mps == c.max_speed_mps);
  CHECK(back.vehicle_radius_m == c.vehicle_radius_m);
  CHECK(back.servo_recommand_threshold_deg == c.servo_recommand_threshold_deg);
  CHECK_FALSE(back.lock_memory);
}

namespace {
hal::CanFrame navFrame(proto::TxChannel<proto::NavStateMsg>& tx, std::int64_t t_us) {
  proto::NavStateMsg m;
  m.valid = true;
  m.depth_m = 1.5f;
  m.time_of_validity_us = static_cast<std::uint64_t>(t_us);
  hal::CanFrame f;
  REQUIRE(tx.encode(m, f) == proto::CodecStatus::ok);
  f.timestamp_us = t_us;
  return f;
}
hal::CanFrame fwFrame(std::uint32_t id, std::int64_t t_us) {
  hal::CanFrame f;
  f.id = id;
  f.fd = proto::kMessages[proto::findMessage(id, false)].fd;
  f.len = proto::kMessages[proto::findMessage(id, false)].len;
  f.timestamp_us = t_us;
  return f;
}
}  // namespace

TEST_CASE("REP-02 ticks follow the recorded firmware frames: one per Setpoints once configured", "[REP-02]") {
  replay::Replayer r;
  std::string err;
  exec::FwConfig cfg;
  cfg.lock_memory = false;
  REQUIRE(r.setConfig(cfg, err));
  proto::TxChannel<proto::NavStateMsg> nav;
  const std::uint32_t hb = proto::messageDef<proto::HeartbeatMsg>().id;
  const std::uint32_t sp = proto::messageDef<proto::SetpointsMsg>().id;
  r.feed(navFrame(nav, 0));
  CHECK(r.stats().ticks == 0);          // other nodes' frames never tick
  r.feed(fwFrame(hb, 0));
  CHECK(r.stats().ticks == 1);          // before any Setpoints: a later firmware frame ticks
  r.feed(fwFrame(hb, 0));
  CHECK(r.stats().ticks == 1);          // same time: same tick
  r.feed(fwFrame(sp, 0));
  CHECK(r.stats().ticks == 1);          // claims the open tick
  r.feed(navFrame(nav, 100000));
  r.feed(fwFrame(hb, 100000));
  CHECK(r.stats().ticks == 1);          // after Setpoints were seen, only Setpoints tick
  r.feed(fwFrame(sp, 100000));
  CHECK(r.stats().ticks == 2);
  r.feed(fwFrame(sp, 200000));
  CHECK(r.stats().ticks == 3);
  CHECK(r.stats().injected == 2);
  CHECK(r.stats().firmware_frames == 6);
  CHECK(r.navTrack().size() == 2);
}

TEST_CASE("REP-03 a log with bad lines is replayed; bad lines are counted, not fatal", "[REP-03]") {
  const std::string path = "replay_bad_lines.log";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    REQUIRE(f != nullptr);
    std::fputs("(0.000000) vcan0 060##1" "0000000000000000000000000000000000000000000000000000000000000000\n", f);
    std::fputs("this is not a candump line\n", f);
    std::fputs("(0.100000) vcan0 7FF#00\n", f);
    std::fputs("(0.200000) vcan0 12#zz\n", f);
    std::fclose(f);
  }
  replay::Replayer r;
  std::string err;
  REQUIRE(r.replayFile(path, err));
  CHECK(r.stats().lines == 4);
  CHECK(r.stats().bad_lines == 2);
  CHECK(r.stats().first_bad_line == 2);
  CHECK(r.stats().frames == 2);
  CHECK(r.stats().unknown_ids == 1);
  CHECK_FALSE(r.replayFile("does/not/exist.log", err));
  CHECK_FALSE(err.empty());
  std::remove(path.c_str());
}
