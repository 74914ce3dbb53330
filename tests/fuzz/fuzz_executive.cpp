// fuzz_executive: the executive's command path and output bounding, fast. The operations of
// command_harness.hpp drive uvp::exec::FlightApp, but its MissionCore is a hostile stand-in
// whose answers the input chooses: op 11 sets what the core answers from then on (its step
// output, including NaN, infinities, targets outside the box, any phase; or its answer to the
// next configure). Without the Explorer's map and planner an input costs microseconds, so this
// target reaches the executive's states (configured, exploring, paused, faults, complete,
// refused) thousands of times a second; fuzz_commands runs the same operations deep, against
// the real Explorer.
//
// Op 11 arguments: one mode byte, then
//   mode % 4 == 0  a plausible output: surge in [0, 0.6], heading and sector in [-3.2, 3.2],
//                  the mission depth, any phase, a target inside the box or none, counts
//   mode % 4 == 1  every field from Reader::value (mostly in range; NaN, inf, huge, denormal)
//   mode % 4 == 2  every float field raw (any bit pattern)
//   mode % 4 == 3  the answer to configures: honest (the grid's own validation) or a refusal
//                  with a given ExplorerError and GridConfigError
// Invariants beyond the executive's (checked after every tick):
//   - every beam the executive counts as integrated reached the core, and no other;
//   - the core is stepped only while the mission is exploring;
//   - a step whose output is non-finite or targets a point outside the box moves no vehicle:
//     zero surge, and `setpoints_rejected` grows by one;
//   - a step that reports `complete` ends the mission (state complete, zero surge);
//   - what the peer decodes from the bus is finite: servo sector, telemetry target, and a
//     telemetry progress within [0, 1].
// fuzz-libs: uvp_exec uvp_mission uvp_hal uvp_protocols
#include "tests/fuzz/command_harness.hpp"

using namespace uvp;

namespace {

// Operations per input: fewer than fuzz_commands' 256 because no map grows here; 128 ticks
// cover configure, start, pause/resume, faults and completion many times over.
constexpr int kMaxOps = 128;

class HostileCore final : public MissionCore {
 public:
  // Called at the start of every input: the core forgets the previous one.
  void reset() {
    out_ = ExplorerOutput{};
    honest_configure_ = true;
    beams_received = 0;
    steps = 0;
    stepped_this_tick = false;
    have_spec_ = false;
  }

  ExplorerError configure(const MissionSpec& spec, GridConfigError& grid_error) override {
    if (!honest_configure_) {
      grid_error = refusal_grid_error_;
      return refusal_;
    }
    GridGeometry geo;
    grid_error = GridGeometry::make(spec.box_origin_ne, spec.box_size_ne, spec.resolution_m, geo);
    if (grid_error != GridConfigError::ok) return ExplorerError::bad_box;
    if (!(spec.depth_m > 0.0f) || !std::isfinite(spec.depth_m)) return ExplorerError::bad_depth;
    spec_ = spec;
    have_spec_ = true;
    return ExplorerError::ok;
  }
  void addBeam(const Beam&) override { ++beams_received; }
  void step(TimeUs, const NavState&, std::uint32_t, ExplorerOutput& out) override {
    ++steps;
    stepped_this_tick = true;
    out = out_;
  }
  const Grid& grid() const override { return grid_; }

  // Op 11: what the core answers from now on.
  void script(fuzz::Reader& in) {
    const std::uint8_t mode = in.u8();
    switch (mode % 4u) {
      case 0: plausibleOutput(in); break;
      case 1: anyOutput(in, false); break;
      case 2: anyOutput(in, true); break;
      default:
        honest_configure_ = in.u8() < 128;
        refusal_ = static_cast<ExplorerError>(1 + in.u8() % 6u);  // bad_box .. not_configured
        refusal_grid_error_ = static_cast<GridConfigError>(in.u8() % 6u);
        break;
    }
  }

  const ExplorerOutput& output() const { return out_; }

  std::uint32_t beams_received = 0;
  std::uint32_t steps = 0;
  bool stepped_this_tick = false;

 private:
  void plausibleOutput(fuzz::Reader& in) {
    ExplorerOutput o;
    o.surge_mps = in.uniform(0.0f, 0.6f);
    o.heading_rad = in.uniform(-3.2f, 3.2f);
    o.depth_m = have_spec_ ? spec_.depth_m : in.uniform(0.0f, 40.0f);
    o.sonar_sector_centre_rad = in.uniform(-3.2f, 3.2f);
    o.phase = static_cast<ExplorerPhase>(in.u8() % 4u);  // idle .. complete
    o.has_target = in.flag();
    if (have_spec_) {
      o.target_ne = spec_.box_origin_ne + Vec2f(spec_.box_size_ne.x() * in.uniform(0.0f, 1.0f),
                                                spec_.box_size_ne.y() * in.uniform(0.0f, 1.0f));
    }
    o.target_heading_rad = in.uniform(-3.2f, 3.2f);
    o.structures_total = in.u8();
    o.structures_done = static_cast<std::uint16_t>(in.u8() % (o.structures_total + 1u));
    o.viewpoints_left = in.u8();
    out_ = o;
  }

  void anyOutput(fuzz::Reader& in, bool raw) {
    auto f = [&in, raw](float lo, float hi) { return raw ? in.rawFloat() : in.value(lo, hi); };
    ExplorerOutput o;
    o.surge_mps = f(-1.0f, 2.0f);
    o.heading_rad = f(-10.0f, 10.0f);
    o.depth_m = f(-5.0f, 50.0f);
    o.sonar_sector_centre_rad = f(-10.0f, 10.0f);
    o.phase = static_cast<ExplorerPhase>(in.u8() % 4u);
    o.has_target = in.flag();
    o.target_ne = Vec2f(f(-200.0f, 200.0f), f(-200.0f, 200.0f));
    o.target_heading_rad = f(-10.0f, 10.0f);
    o.structures_total = in.u16();
    o.structures_done = in.u16();  // may exceed the total: the executive must still report sanely
    o.viewpoints_left = in.u16();
    out_ = o;
  }

  ExplorerOutput out_{};
  bool honest_configure_ = true;
  ExplorerError refusal_ = ExplorerError::bad_box;
  GridConfigError refusal_grid_error_ = GridConfigError::ok;
  MissionSpec spec_{};
  bool have_spec_ = false;
  Grid grid_{};
};

HostileCore g_core;

// Counters at the previous check, to see what changed in the tick.
std::uint32_t g_rejected_before = 0;

void scriptCore(fuzz::commands::Rig&, fuzz::Reader& in) { g_core.script(in); }

bool outputUsable(const ExplorerOutput& o, const MissionSpec& spec) {
  if (!std::isfinite(o.surge_mps) || !std::isfinite(o.heading_rad) || !std::isfinite(o.depth_m)) {
    return false;
  }
  if (!o.has_target) return true;
  GridGeometry geo;
  return GridGeometry::make(spec.box_origin_ne, spec.box_size_ne, spec.resolution_m, geo) ==
             GridConfigError::ok &&
         geo.contains(o.target_ne);
}

void checkCore(const fuzz::commands::Rig& r) {
  const exec::FlightApp& app = r.app;
  const exec::AppCounters& c = app.counters();
  UVP_FUZZ_CHECK(c.beams_integrated == g_core.beams_received);
  const std::uint32_t rejected_now = c.setpoints_rejected;
  if (g_core.stepped_this_tick) {
    const exec::MissionState st = app.state();
    const ExplorerOutput& o = g_core.output();
    if (o.phase == ExplorerPhase::complete) {
      UVP_FUZZ_CHECK(st == exec::MissionState::complete);
    } else {
      UVP_FUZZ_CHECK(st == exec::MissionState::exploring);
    }
    if (!outputUsable(o, app.spec()) && st == exec::MissionState::exploring) {
      UVP_FUZZ_CHECK(app.lastSetpoints().surge_mps == 0.0f);
      UVP_FUZZ_CHECK(rejected_now == g_rejected_before + 1);
    }
  } else {
    UVP_FUZZ_CHECK(rejected_now == g_rejected_before);
  }
  g_rejected_before = rejected_now;
  g_core.stepped_this_tick = false;

  const exec::PeerInbox& box = r.peer.inbox();
  if (box.servo_commands > 0) {
    const proto::ServoCommandMsg& s = box.last_servo;
    UVP_FUZZ_CHECK(std::isfinite(s.left_limit_rad) && std::isfinite(s.right_limit_rad) &&
                   std::isfinite(s.step_rad));
  }
  if (box.telemetry > 0) {
    const proto::TelemetryMsg& t = box.last_telemetry;
    UVP_FUZZ_CHECK(std::isfinite(t.progress) && t.progress >= 0.0f && t.progress <= 1.0f);
    UVP_FUZZ_CHECK(std::isfinite(t.target_north_m) && std::isfinite(t.target_east_m));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  g_core.reset();
  g_rejected_before = 0;
  fuzz::commands::Hooks hooks;
  hooks.core_op = scriptCore;
  hooks.check = checkCore;
  fuzz::commands::runInput(g_core, data, size, kMaxOps, hooks);
  return 0;
}
