// uvp-sim: the closed-loop simulator. The default autonomy is the flight firmware itself
// (FlightApp + Explorer over the in-process CAN bus); the scripted test driver exists only behind
// --autonomy scripted, to exercise the simulator without the firmware. With --can IFACE the
// firmware is a separate uvp-fw process on that SocketCAN interface (CanAutonomy).
#include "host/replay/replay.hpp"
#include "host/sim/can_autonomy.hpp"
#include "host/sim/cli.hpp"
#include "host/sim/firmware_autonomy.hpp"
#include "host/sim/firmware_tuning.hpp"
#include "host/sim/scripted_autonomy.hpp"

int main(int argc, char** argv) {
  using namespace uvp::sim;
  // The uvp-fw config file of the firmware the simulator flies (fw.conf beside bus.log).
  auto fw_config = [](const MissionSetup& setup) {
    return uvp::replay::formatFwConfig(uvp::replay::fwConfigForSetup(setup));
  };
  std::vector<AutonomyFactory> factories;
  // The default: the flight firmware itself, over the in-process CAN bus.
  factories.push_back(AutonomyFactory{
      "firmware", false,
      [](const World&, const CliOptions& o) -> std::unique_ptr<Autonomy> {
        if (o.tune.empty()) return std::make_unique<FirmwareAutonomy>();
        uvp::ExplorerTuning tuning;
        (void)applyTuning(o.tune, tuning);  // checked by check_tune before any run
        return std::make_unique<FirmwareAutonomy>(tuning, o.tune);
      },
      fw_config,
      [](const CliOptions& o) {
        uvp::ExplorerTuning tuning;
        return applyTuning(o.tune, tuning);
      }});
  // --can IFACE: uvp-fw as a separate process, the real protocol over SocketCAN.
  factories.push_back(AutonomyFactory{
      kCanAutonomyName, false,
      [](const World&, const CliOptions& o) -> std::unique_ptr<Autonomy> {
        CanAutonomyOptions co;
        co.iface = o.can_iface;
        co.time_scale = o.time_scale;
        co.quiet = o.quiet;
        return std::make_unique<CanAutonomy>(co);
      },
      fw_config, nullptr});  // uvp-fw's tuning is its build's: no --tune
  factories.push_back(AutonomyFactory{
      "scripted", true,
      [](const World& w, const CliOptions&) -> std::unique_ptr<Autonomy> {
        return std::make_unique<ScriptedCircuitAutonomy>(w);
      },
      nullptr, nullptr});
  factories.push_back(AutonomyFactory{
      "scripted-pivot", true,
      [](const World& w, const CliOptions&) -> std::unique_ptr<Autonomy> {
        return std::make_unique<ScriptedCircuitAutonomy>(w, 2.5, ScriptedCircuitAutonomy::Corners::pivot);
      },
      nullptr, nullptr});
  factories.push_back(AutonomyFactory{
      "scripted-wide-pivot", true,
      [](const World& w, const CliOptions&) -> std::unique_ptr<Autonomy> {
        return std::make_unique<ScriptedCircuitAutonomy>(w, 2.5, ScriptedCircuitAutonomy::Corners::wide_pivot);
      },
      nullptr, nullptr});
  return runCli(argc, argv, factories);
}
