// Planning problems for uvp-plancheck: generated cluttered maps and map snapshots
// (ROS map_server PGM + YAML with a label layer, plus <stem>.query.yaml; see
// firmware/core/map/sdd.md "Snapshot format"). Host code: may allocate and throw.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "firmware/core/common/grid.hpp"
#include "firmware/core/plan/risk_map.hpp"

namespace uvp::plancheck {

struct Problem {
  std::string name;
  std::unique_ptr<Grid> grid;  // ~1 MB, one problem in memory at a time
  Vec2f start_ne{0.0f, 0.0f};
  Vec2f goal_ne{0.0f, 0.0f};
  RiskParams risk{};
};

// Deterministic generator (std::mt19937 is fully specified; no std distributions are used, so
// the problems are the same with every standard library).
class ProblemRng {
 public:
  explicit ProblemRng(std::uint32_t seed) : mt_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(mt_() >> 5) / static_cast<double>(1u << 27));
  }
  int integer(int lo, int hi_inclusive) {
    return lo + static_cast<int>(mt_() % static_cast<std::uint32_t>(hi_inclusive - lo + 1));
  }

 private:
  std::mt19937 mt_;
};

// Generates problem `index` of a random set: a box of 30..200 m a side (at most 400 x 400 cells
// of 0.5 m) with blocks, walls and L-shaped quays like the sample worlds, and a start and goal
// far apart in the same free region (checked by a flood fill over valid cells). Throws
// std::runtime_error if no such pair is found.
Problem generateProblem(ProblemRng& rng, int index);

// Reads every <stem>.query.yaml in `dir` (sorted by name) with its map snapshot. Throws
// std::runtime_error with the file name on malformed input.
std::vector<std::string> listQueries(const std::string& dir);
Problem loadProblem(const std::string& query_path);

// Writes a problem as a snapshot (<stem>.pgm, <stem>.yaml, <stem>.labels.pgm,
// <stem>.query.yaml) into `dir`. Throws std::runtime_error on I/O failure.
void writeProblem(const Problem& p, const std::string& dir, const std::string& stem);

}  // namespace uvp::plancheck
