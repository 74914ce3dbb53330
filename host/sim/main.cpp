// uvp-sim: the closed-loop simulator. This executable registers the autonomies linked into it;
// the firmware's in-process autonomy is registered here as "firmware" once it is connected.
// Until then only the scripted test driver exists, and only behind --autonomy scripted.
#include "host/sim/cli.hpp"
#include "host/sim/scripted_autonomy.hpp"

int main(int argc, char** argv) {
  using namespace uvp::sim;
  std::vector<AutonomyFactory> factories;
  factories.push_back(AutonomyFactory{
      "scripted", true, [](const World& w, const CliOptions&) -> std::unique_ptr<Autonomy> {
        return std::make_unique<ScriptedCircuitAutonomy>(w);
      }});
  return runCli(argc, argv, factories);
}
