// uvp-bench section registry. A section is a function that measures one thing and adds its
// figures to the output JSON object under flat, dotted keys ("map.beams_per_s").
//
// Adding a section: put a .cpp in host/bench/ (listed in host/bench/CMakeLists.txt) with
//
//   namespace {
//   void runCycle(const uvp::bench::Options& opt, nlohmann::json& out) { ... out["cycle.p50_us"] = ...; }
//   }
//   UVP_BENCH_SECTION(cycle, "planning cycle timing", runCycle);
//
// Sections run in name order; `uvp-bench --only cycle,map` runs a subset, `--list` lists them.
// Host code: may allocate and throw.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace uvp::bench {

struct Options {
  double seconds_per_measurement = 0.4;  // time budget of each timed loop (--seconds)
  std::uint32_t seed = 1;                // --seed
};

using SectionFn = void (*)(const Options&, nlohmann::json&);

struct Section {
  std::string name;
  std::string summary;
  SectionFn run = nullptr;
};

// Registers a section (called from static initialisers). Returns true (for the macro).
bool registerSection(const char* name, const char* summary, SectionFn fn);
// All registered sections, sorted by name.
std::vector<Section> sections();

}  // namespace uvp::bench

#define UVP_BENCH_SECTION(name, summary, fn) \
  static const bool uvp_bench_registered_##name = ::uvp::bench::registerSection(#name, summary, fn)
