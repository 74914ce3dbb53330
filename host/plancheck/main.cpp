// uvp-plancheck: runs the same planning problems through the firmware RRT* and OMPL's RRTstar
// and prints one JSON object comparing them.
//
// Same for both planners: the box as bounds, RiskMap::stateValid as the state validity checker
// (OMPL checks motions with its DiscreteMotionValidator at a resolution of one cell; ours checks
// the swept circle exactly), RiskMap::edgeCost as the motion cost (an OMPL objective: the risk
// integral, plus the directed camera term when the problem has one, PLAN-24; OMPL is then told
// the objective is not symmetric and costs both directions of a rewire), the
// iteration budget, the steering range, goal bias 0.05, k-nearest rewiring with rewire factor
// 1.1, and fixed seeds. Every path of ours is re-checked with OMPL's validity checker every
// tenth of a cell along its length.
//
//   uvp-plancheck --random N --seed S [--iterations I] [--slice J] [--range M] [--arena FILE]
//                 [--camera-weight W] [--export DIR] [--verbose] [--ours-only]
//   uvp-plancheck --problems DIR [...same options]
//
// Exit 0 after printing the JSON; 2 with a one-line message for bad input.
#include <ompl/base/Goal.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/core/plan/risk_map.hpp"
#include "firmware/core/plan/rrt_star.hpp"
#include "host/common/thread_cpu_time.hpp"
#include "host/plancheck/problems.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using uvp::Vec2f;
// Planning time is the calling thread's CPU time: both planners are timed the same way in the
// same run, and another process's load counts against neither. The run's total stays wall time.
using Clock = uvp::host::ThreadCpuClock;
using WallClock = std::chrono::steady_clock;

namespace {

struct Options {
  int random = 0;
  std::uint32_t seed = 7;
  std::string problems_dir;
  std::uint32_t iterations = 3000;
  std::uint32_t slice = 100;  // iterations per anytime slice of ours
  double range_m = 0.0;  // 0: per problem, 5 % of the box diagonal clamped to [3, 8] m
  std::string arena_file;
  std::string export_dir;
  bool verbose = false;
  bool skip_ompl = false;  // --ours-only: profiling aid, no comparison
  double camera_weight = -1.0;  // --camera-weight: the random problems' camera term (< 0: none)
};

struct RunResult {
  bool solved = false;
  double cost = 0.0;
  double seconds = 0.0;
  std::uint64_t iterations = 0;
  std::size_t nodes = 0;
  std::size_t waypoints = 0;
  bool dense_valid = true;
  std::uint64_t cost_evaluations = 0;
  std::uint64_t parent_fallbacks = 0;  // ours only (RrtStats::parent_fallbacks)
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "uvp-plancheck: " << why
            << " (usage: uvp-plancheck --random N --seed S | --problems DIR [--seed S] [--iterations I]"
               " [--slice J] [--range M] [--arena FILE] [--camera-weight W] [--export DIR] [--verbose]"
               " [--ours-only])\n";
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) usage(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--random") o.random = std::stoi(value(i));
      else if (a == "--seed") o.seed = static_cast<std::uint32_t>(std::stoul(value(i)));
      else if (a == "--problems") o.problems_dir = value(i);
      else if (a == "--iterations") o.iterations = static_cast<std::uint32_t>(std::stoul(value(i)));
      else if (a == "--slice") o.slice = static_cast<std::uint32_t>(std::stoul(value(i)));
      else if (a == "--range") o.range_m = std::stod(value(i));
      else if (a == "--arena") o.arena_file = value(i);
      else if (a == "--export") o.export_dir = value(i);
      else if (a == "--verbose") o.verbose = true;
      else if (a == "--ours-only") o.skip_ompl = true;
      else if (a == "--camera-weight") o.camera_weight = std::stod(value(i));
      else usage("unknown option " + a);
    }
  } catch (const std::logic_error&) {
    usage("bad number");
  }
  if (o.random <= 0 && o.problems_dir.empty()) usage("give --random N or --problems DIR");
  if (o.random > 0 && !o.problems_dir.empty()) usage("--random and --problems exclude each other");
  if (o.iterations == 0) usage("--iterations must be > 0");
  if (o.slice == 0) usage("--slice must be > 0");
  if (o.range_m < 0.0) usage("--range must be >= 0");
  if (o.camera_weight != -1.0) {
    if (!(o.camera_weight >= 0.0)) usage("--camera-weight must be >= 0");
    if (!o.problems_dir.empty()) usage("--camera-weight is for --random (a query carries its own)");
  }
  return o;
}

Vec2f toVec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return Vec2f(static_cast<float>(r->values[0]), static_cast<float>(r->values[1]));
}

// The firmware planner's edge cost as an OMPL objective: the risk integral, plus the camera term.
class RiskIntegralObjective : public ob::OptimizationObjective {
 public:
  RiskIntegralObjective(const ob::SpaceInformationPtr& si, const uvp::RiskMap& map)
      : ob::OptimizationObjective(si), map_(map) {
    description_ = map.cameraAware() ? "risk integral (1 + k risk) ds + camera exposure (directed)"
                                     : "risk integral (1 + k risk) ds";
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* a, const ob::State* b) const override {
    ++calls;
    return ob::Cost(static_cast<double>(map_.edgeCost(toVec(a), toVec(b))));
  }
  // RRTstar reads this at setup: with the camera term, a -> b and b -> a cost differently.
  bool isSymmetric() const override { return !map_.cameraAware(); }

 private:
  const uvp::RiskMap& map_;

 public:
  mutable std::uint64_t calls = 0;  // motion cost evaluations (the dominant work)
};

struct OmplSetup {
  ob::SpaceInformationPtr si;
  ob::OptimizationObjectivePtr objective;
};

OmplSetup makeOmpl(const uvp::RiskMap& map) {
  const uvp::GridGeometry& g = map.geometry();
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, g.origin_ne.x());
  bounds.setHigh(0, g.origin_ne.x() + g.sizeM().x());
  bounds.setLow(1, g.origin_ne.y());
  bounds.setHigh(1, g.origin_ne.y() + g.sizeM().y());
  space->setBounds(bounds);
  OmplSetup s;
  s.si = std::make_shared<ob::SpaceInformation>(space);
  const uvp::RiskMap* m = &map;
  s.si->setStateValidityChecker([m](const ob::State* st) { return m->stateValid(toVec(st)); });
  // One check per cell along a motion: resolution is a fraction of the space's extent.
  s.si->setStateValidityCheckingResolution(static_cast<double>(g.resolution_m) / space->getMaximumExtent());
  s.si->setup();
  s.objective = std::make_shared<RiskIntegralObjective>(s.si, map);
  return s;
}

// Dense re-check with OMPL's validity checker: every tenth of a cell along the path.
bool denseValid(const ob::SpaceInformationPtr& si, const std::vector<Vec2f>& pts, float res) {
  if (pts.empty()) return false;
  ob::ScopedState<ob::RealVectorStateSpace> st(si);
  auto check = [&](const Vec2f& p) {
    st[0] = p.x();
    st[1] = p.y();
    return si->isValid(st.get());
  };
  if (!check(pts[0])) return false;
  const float step = 0.1f * res;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec2f a = pts[i - 1];
    const Vec2f b = pts[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 1; k <= n; ++k) {
      if (!check(a + (b - a) * (static_cast<float>(k) / static_cast<float>(n)))) return false;
    }
  }
  return true;
}

uvp::RiskMap g_risk;  // static storage, as on the vehicle
uvp::RrtStar g_rrt;

RunResult runOurs(const uvp::plancheck::Problem& p, const OmplSetup& os, const Options& o,
                  double range, std::uint32_t seed) {
  RunResult r;
  uvp::RrtParams params;
  params.steer_range_m = static_cast<float>(range);
  if (g_rrt.setParams(params) != uvp::RrtStatus::ok) throw std::runtime_error("bad RRT* params");
  g_rrt.forgetSolution();
  const auto t0 = Clock::now();
  const uvp::RrtStatus st = g_rrt.start(g_risk, p.start_ne, p.goal_ne, seed);
  if (st != uvp::RrtStatus::ok) throw std::runtime_error(p.name + ": " + uvp::describe(st));
  // Anytime slices, as on the vehicle (one per control tick): the best path is refreshed after
  // each, which is what the last-solution sampler uses.
  uvp::RrtSlice slice;
  slice.iterations = 0;
  for (std::uint32_t done = 0; done < o.iterations;) {
    const std::uint32_t n = std::min(o.slice, o.iterations - done);
    const uvp::RrtSlice part = g_rrt.iterate(g_risk, n);
    slice.iterations += part.iterations;
    slice.status = part.status;
    done += n;
    if (part.status != uvp::RrtStatus::ok) break;
  }
  const auto t1 = Clock::now();
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  r.iterations = slice.iterations;
  r.nodes = g_rrt.nodeCount();
  r.cost_evaluations = g_rrt.stats().cost_evaluations;
  r.parent_fallbacks = g_rrt.stats().parent_fallbacks;
  if (o.verbose) {
    const uvp::RrtStats& st = g_rrt.stats();
    std::cerr << p.name << ": cost evals " << st.cost_evaluations << " (rewire " << st.rewire_cost_evaluations
              << "), samples " << st.cost_samples << " (rewire " << st.rewire_cost_samples
              << "), floor samples " << st.floor_samples << ", coarse floor samples "
              << st.coarse_floor_samples << ", pruned " << st.cost_pruned << ", motion checks "
              << st.motion_checks << ", rewires " << st.rewires << ", iterations "
              << slice.iterations << "\n";
  }
  r.solved = g_rrt.hasSolution();
  if (r.solved) {
    r.cost = static_cast<double>(g_rrt.bestCost());
    const auto& pts = g_rrt.bestPath().points_ne;
    r.waypoints = pts.size();
    std::vector<Vec2f> v(pts.begin(), pts.end());
    r.dense_valid = denseValid(os.si, v, g_risk.geometry().resolution_m);
  }
  return r;
}

RunResult runOmpl(const uvp::plancheck::Problem& p, const OmplSetup& os, const Options& o,
                  double range) {
  RunResult r;
  auto pdef = std::make_shared<ob::ProblemDefinition>(os.si);
  ob::ScopedState<ob::RealVectorStateSpace> s(os.si);
  ob::ScopedState<ob::RealVectorStateSpace> g(os.si);
  s[0] = p.start_ne.x();
  s[1] = p.start_ne.y();
  g[0] = p.goal_ne.x();
  g[1] = p.goal_ne.y();
  pdef->setStartAndGoalStates(s, g, static_cast<double>(uvp::RrtParams{}.goal_tolerance_m));
  pdef->setOptimizationObjective(os.objective);
  auto planner = std::make_shared<og::RRTstar>(os.si);
  planner->setRange(range);
  planner->setGoalBias(static_cast<double>(uvp::RrtParams{}.goal_bias));
  planner->setRewireFactor(static_cast<double>(uvp::RrtParams{}.rewire_factor));
  planner->setKNearest(true);
  planner->setDelayCC(true);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const std::uint32_t budget = o.iterations;
  og::RRTstar* raw = planner.get();
  const ob::PlannerTerminationCondition ptc([raw, budget] { return raw->numIterations() >= budget; });
  auto* objective = static_cast<RiskIntegralObjective*>(os.objective.get());
  const std::uint64_t calls_before = objective->calls;
  const auto t0 = Clock::now();
  const ob::PlannerStatus status = planner->solve(ptc);
  const auto t1 = Clock::now();
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  r.iterations = planner->numIterations();
  r.cost_evaluations = objective->calls - calls_before;
  r.nodes = 0;
  r.solved = (status == ob::PlannerStatus::EXACT_SOLUTION);
  if (r.solved) {
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    r.cost = path->cost(os.objective).value();
    r.waypoints = path->getStateCount();
    std::vector<Vec2f> v;
    for (std::size_t i = 0; i < path->getStateCount(); ++i) v.push_back(toVec(path->getState(i)));
    r.dense_valid = denseValid(os.si, v, g_risk.geometry().resolution_m);
  }
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// OMPL's benchmark log (the format ompl_benchmark_statistics.py reads for Planner Arena): one
// experiment, two planners, one run per problem.
void writeArena(const std::string& file, const Options& o, const std::vector<std::string>& names,
                const std::vector<RunResult>& ours, const std::vector<RunResult>& ompl, double total_s) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file + ": cannot write");
  char host[256] = "UNKNOWN";
  (void)gethostname(host, sizeof(host) - 1);
  char when[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%S", std::gmtime(&now));
  // Debian's config.h leaves OMPL_VERSION empty; the numeric parts are set.
  out << "OMPL version " << OMPL_MAJOR_VERSION << "." << OMPL_MINOR_VERSION << "." << OMPL_PATCH_VERSION << "\n";
  out << "Experiment uvp-plancheck\n";
  out << "0 experiment properties\n";
  out << "Running on " << host << "\n";
  out << "Starting at " << when << "\n";
  out << "<<<|\n" << (o.problems_dir.empty() ? "random problems, seed " + std::to_string(o.seed) : "problems from " + o.problems_dir)
      << "; " << names.size() << " problems; " << o.iterations << " iterations per run\n|>>>\n";
  out << "<<<|\n|>>>\n";
  out << o.seed << " is the random seed\n";
  out << 0 << " seconds per run\n";
  out << 0 << " MB per run\n";
  out << names.size() << " runs per planner\n";
  out << total_s << " seconds spent to collect the data\n";
  out << "1 enum type\n";
  out << "status";
  for (unsigned i = 0; i < ob::PlannerStatus::TYPE_COUNT; ++i) {
    out << '|' << ob::PlannerStatus(static_cast<ob::PlannerStatus::StatusType>(i)).asString();
  }
  out << "\n2 planners\n";
  auto planner = [&](const std::string& name, const std::vector<RunResult>& runs) {
    out << name << "\n";
    out << "3 common properties\n";
    out << "goal_bias = " << uvp::RrtParams{}.goal_bias << "\n";
    out << "iterations = " << o.iterations << "\n";
    out << "rewire_factor = " << uvp::RrtParams{}.rewire_factor << "\n";
    out << "8 properties for each run\n";
    out << "best cost REAL\ngraph states INTEGER\niterations INTEGER\nsolved BOOLEAN\nstatus ENUM\n"
           "time REAL\nvalid BOOLEAN\nwaypoints INTEGER\n";
    out << runs.size() << " runs\n";
    for (const RunResult& r : runs) {
      const int status = r.solved ? static_cast<int>(ob::PlannerStatus::EXACT_SOLUTION)
                                  : static_cast<int>(ob::PlannerStatus::TIMEOUT);
      if (r.solved) out << r.cost;
      out << "; " << r.nodes << "; " << r.iterations << "; " << (r.solved ? 1 : 0) << "; " << status
          << "; " << r.seconds << "; " << (r.solved && r.dense_valid ? 1 : 0) << "; " << r.waypoints
          << "; \n";
    }
    out << ".\n";
  };
  planner("uvp_RRTstar", ours);
  planner("geometric_RRTstar", ompl);
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  ompl::RNG::setSeed(o.seed);
  const auto run_start = WallClock::now();

  std::vector<std::string> queries;
  try {
    if (!o.problems_dir.empty()) {
      queries = uvp::plancheck::listQueries(o.problems_dir);
      if (queries.empty()) usage(o.problems_dir + ": no *.query.yaml files");
    }
  } catch (const std::exception& e) {
    usage(e.what());
  }
  const int count = o.problems_dir.empty() ? o.random : static_cast<int>(queries.size());
  uvp::plancheck::ProblemRng rng(o.seed);

  std::vector<std::string> names;
  std::vector<RunResult> ours;
  std::vector<RunResult> ompl;
  std::vector<double> ratios;
  int ours_success = 0, ompl_success = 0, ours_invalid = 0, ompl_invalid = 0;
  double ours_time = 0.0, ompl_time = 0.0;
  std::uint64_t ours_iters = 0, ompl_iters = 0, ours_fallbacks = 0;
  int camera_aware_problems = 0;
  nlohmann::json per_problem = nlohmann::json::array();

  for (int i = 0; i < count; ++i) {
    uvp::plancheck::Problem p;
    try {
      p = o.problems_dir.empty() ? uvp::plancheck::generateProblem(rng, i)
                                 : uvp::plancheck::loadProblem(queries[static_cast<std::size_t>(i)]);
      if (o.camera_weight >= 0.0) p.risk.camera_weight = static_cast<float>(o.camera_weight);
      if (!o.export_dir.empty()) uvp::plancheck::writeProblem(p, o.export_dir, p.name);
    } catch (const std::exception& e) {
      usage(e.what());
    }
    if (const uvp::RiskMapError e = g_risk.setParams(p.risk); e != uvp::RiskMapError::ok) {
      usage(p.name + ": " + uvp::describe(e));
    }
    if (g_risk.refresh(*p.grid) != uvp::RiskMapError::ok) usage(p.name + ": risk map refresh failed");
    camera_aware_problems += g_risk.cameraAware() ? 1 : 0;
    if (!g_risk.stateValid(p.start_ne) || !g_risk.stateValid(p.goal_ne)) {
      usage(p.name + ": start or goal is not a valid state");
    }
    const uvp::Vec2f size = g_risk.geometry().sizeM();
    const double diag = std::hypot(static_cast<double>(size.x()), static_cast<double>(size.y()));
    const double range = o.range_m > 0.0 ? o.range_m : std::clamp(0.05 * diag, 3.0, 8.0);
    const OmplSetup os = makeOmpl(g_risk);
    const RunResult a = runOurs(p, os, o, range, o.seed * 7919u + static_cast<std::uint32_t>(i));
    const RunResult b = o.skip_ompl ? RunResult{} : runOmpl(p, os, o, range);
    names.push_back(p.name);
    ours.push_back(a);
    ompl.push_back(b);
    ours_success += a.solved;
    ompl_success += b.solved;
    ours_invalid += (a.solved && !a.dense_valid);
    ompl_invalid += (b.solved && !b.dense_valid);
    ours_time += a.seconds;
    ompl_time += b.seconds;
    ours_iters += a.iterations;
    ours_fallbacks += a.parent_fallbacks;
    ompl_iters += b.iterations;
    if (a.solved && b.solved) ratios.push_back(a.cost / b.cost);
    if (o.verbose) {
      per_problem.push_back({{"name", p.name},
                             {"cells", {g_risk.geometry().cells_north, g_risk.geometry().cells_east}},
                             {"range_m", range},
                             {"ours_cost", a.solved ? nlohmann::json(a.cost) : nlohmann::json()},
                             {"ompl_cost", b.solved ? nlohmann::json(b.cost) : nlohmann::json()},
                             {"ours_us_per_iter", 1e6 * a.seconds / std::max<double>(1.0, static_cast<double>(a.iterations))},
                             {"ompl_us_per_iter", 1e6 * b.seconds / std::max<double>(1.0, static_cast<double>(b.iterations))},
                             {"ours_nodes", a.nodes},
                             {"ours_cost_evals_per_iter", static_cast<double>(a.cost_evaluations) / std::max<double>(1.0, static_cast<double>(a.iterations))},
                             {"ompl_cost_evals_per_iter", static_cast<double>(b.cost_evaluations) / std::max<double>(1.0, static_cast<double>(b.iterations))},
                             {"ours_waypoints", a.waypoints},
                             {"ompl_waypoints", b.waypoints}});
    }
  }
  const double ours_us = ours_iters ? 1e6 * ours_time / static_cast<double>(ours_iters) : 0.0;
  const double ompl_us = ompl_iters ? 1e6 * ompl_time / static_cast<double>(ompl_iters) : 0.0;
  const double total_s = std::chrono::duration<double>(WallClock::now() - run_start).count();
  nlohmann::json j;
  j["problems"] = count;
  j["source"] = o.problems_dir.empty() ? "random" : o.problems_dir;
  j["seed"] = o.seed;
  j["iterations"] = o.iterations;
  j["camera_aware_problems"] = camera_aware_problems;  // PLAN-24: directed objective on both sides
  j["ours_slice"] = o.slice;
  j["ours_success"] = ours_success;
  j["ompl_success"] = ompl_success;
  j["ours_invalid"] = ours_invalid;
  j["ours_parent_fallbacks"] = ours_fallbacks;  // parent choices that fell back to the nearest
  j["ompl_invalid"] = ompl_invalid;
  j["both_solved"] = ratios.size();
  j["cost_ratio_median"] = ratios.empty() ? nlohmann::json() : nlohmann::json(median(ratios));
  j["cost_ratio_max"] = ratios.empty() ? nlohmann::json() : nlohmann::json(*std::max_element(ratios.begin(), ratios.end()));
  j["ours_us_per_iter"] = ours_us;
  j["ompl_us_per_iter"] = ompl_us;
  j["time_per_iter_ratio"] = ompl_us > 0.0 ? nlohmann::json(ours_us / ompl_us) : nlohmann::json();
  j["wall_time_s"] = total_s;
  if (o.verbose) j["per_problem"] = per_problem;
  if (!o.arena_file.empty()) {
    try {
      writeArena(o.arena_file, o, names, ours, ompl, total_s);
      j["arena"] = o.arena_file;
    } catch (const std::exception& e) {
      usage(e.what());
    }
  }
  std::cout << j.dump() << std::endl;
  return 0;
}
