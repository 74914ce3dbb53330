// SIM-19: --tune KEY=VALUE reaches the in-process firmware's tuning (host/sim/firmware_tuning.hpp).
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "host/sim/firmware_tuning.hpp"

using namespace uvp;
using namespace uvp::sim;

TEST_CASE("SIM-19 --tune sets the named tuning fields, in order", "[sim][cli][SIM-19]") {
  ExplorerTuning t;
  const ExplorerTuning defaults;
  CHECK(applyTuning({{"view.camera_standoff_m", 2.8}, {"max_face_flights", 0.0},
                     {"los.lookahead_m", 1.0}, {"los.lookahead_m", 1.5}, {"face_run.min_face_m", 1.5}},
                    t)
            .empty());
  CHECK(t.view.camera_standoff_m == 2.8f);
  CHECK(t.max_face_flights == 0u);
  CHECK(t.los.lookahead_m == 1.5f);  // the last setting of a key wins
  CHECK(t.face_run.min_face_m == 1.5f);  // not its default (3 m), so the key must reach it
  // Nothing else moved.
  CHECK(t.view.range_standoff_m == defaults.view.range_standoff_m);
  CHECK(t.risk.influence_m == defaults.risk.influence_m);
  CHECK(t.fresh_return_min_count == defaults.fresh_return_min_count);
  // Every listed key is accepted.
  for (const std::string& key : tuningKeys()) {
    ExplorerTuning u;
    INFO(key);
    CHECK(applyTuning({{key, 1.0}}, u).empty());
  }
}

TEST_CASE("SIM-19 --tune refuses unknown keys and bad counts, naming them", "[sim][cli][SIM-19]") {
  ExplorerTuning t;
  const ExplorerTuning before = t;
  const std::string unknown = applyTuning({{"los.lookahead", 1.0}}, t);
  CHECK(unknown.find("unknown key 'los.lookahead'") != std::string::npos);
  CHECK(unknown.find("los.lookahead_m") != std::string::npos);  // the known keys are listed
  for (const double bad : {-1.0, 2.5, 1.0e12}) {
    INFO(bad);
    const std::string m = applyTuning({{"max_face_flights", bad}}, t);
    CHECK(m.find("max_face_flights is a count") != std::string::npos);
  }
  CHECK(t.max_face_flights == before.max_face_flights);
  CHECK(t.los.lookahead_m == before.los.lookahead_m);
}
