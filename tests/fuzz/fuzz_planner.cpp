// fuzz_planner: the RRT* (firmware/core/plan/rrt_star.hpp) over arbitrary small maps.
//
// Input: a grid of up to 64 x 64 cells (origin, resolution, labels from up to 8 rectangles and
// an optional per-cell bitmap of 2 bits: unseen, empty, occupied, viewed), risk and planner
// parameters (mostly valid; invalid ones must be refused), start and goal (mostly in the box,
// sometimes anywhere, NaN or infinite), then up to 6 operations: a slice of 1..48 iterations,
// a map change (a rectangle relabelled, refresh, then revalidate) or a re-start from a new
// start point towards the same goal (which seeds the tree with the previous path; before it,
// a vehicle at the new start joins the old best path, PLAN-19).
// Invariants after every operation:
//   - RrtStar::invariantsHold(map) (tree shape, costs, every edge motion-valid);
//   - a best path (>= 1 point) starts at the start, ends within the goal tolerance, has every segment pass
//     RiskMap::motionValid, its cost equals the sum of edgeCost in the direction flown
//     (segmentCost plus the camera term, PLAN-24, when fuzzed on; relative 1e-4) and is at
//     least its length;
//   - after a map change iterate() says map_changed until revalidate(); a path kept by
//     revalidate() is valid on the new map;
//   - start() refuses non-finite or invalid start/goal with the documented status;
//   - joinPathFrom from the new start to the old best path: a joined path starts there, fits,
//     has every segment valid and the sum of edgeCost as its cost; "no valid join" only
//     when no waypoint is in valid reach.
// fuzz-libs: uvp_plan
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "firmware/core/common/grid.hpp"
#include "firmware/core/plan/path_join.hpp"
#include "firmware/core/plan/risk_map.hpp"
#include "firmware/core/plan/rrt_star.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace uvp;

namespace {

Grid g_grid;
RiskMap g_risk;
alignas(RrtStar) unsigned char g_rrt_storage[sizeof(RrtStar)];

constexpr CellLabel kLabels[4] = {CellLabel::unseen, CellLabel::empty, CellLabel::occupied,
                                  CellLabel::viewed};

void paintRect(fuzz::Reader& in, const GridGeometry& geo) {
  const std::int32_t n0 = in.u8() % geo.cells_north;
  const std::int32_t e0 = in.u8() % geo.cells_east;
  const std::int32_t h = 1 + in.u8() % 16;
  const std::int32_t w = 1 + in.u8() % 16;
  const CellLabel l = kLabels[in.u8() % 4];
  for (std::int32_t n = n0; n < n0 + h && n < geo.cells_north; ++n) {
    for (std::int32_t e = e0; e < e0 + w && e < geo.cells_east; ++e) g_grid.setLabel({n, e}, l);
  }
}

Vec2f fuzzPoint(fuzz::Reader& in, const GridGeometry& geo) {
  const Vec2f size = geo.sizeM();
  return Vec2f(in.value(geo.origin_ne.x() - 1.0f, geo.origin_ne.x() + size.x() + 1.0f),
               in.value(geo.origin_ne.y() - 1.0f, geo.origin_ne.y() + size.y() + 1.0f));
}

void checkPlan(const RrtStar& rrt, const RiskMap& map) {
  UVP_FUZZ_CHECK(rrt.invariantsHold(map));
  UVP_FUZZ_CHECK(rrt.nodeCount() <= RrtStar::kCapacity);
  if (!rrt.hasSolution()) {
    UVP_FUZZ_CHECK(std::isinf(rrt.bestCost()));
    return;
  }
  const Path& p = rrt.bestPath();
  if (std::getenv("UVP_FUZZ_DEBUG") != nullptr) {
    std::fprintf(stderr, "start (%g, %g) goal (%g, %g) tol %g, path of %zu points, cost %g:",
                 static_cast<double>(rrt.startPoint().x()), static_cast<double>(rrt.startPoint().y()),
                 static_cast<double>(rrt.goalPoint().x()), static_cast<double>(rrt.goalPoint().y()),
                 static_cast<double>(rrt.params().goal_tolerance_m), p.points_ne.size(),
                 static_cast<double>(p.cost));
    for (const Vec2f& q : p.points_ne) {
      std::fprintf(stderr, " (%g, %g)", static_cast<double>(q.x()), static_cast<double>(q.y()));
    }
    std::fprintf(stderr, "\n");
  }
  // One point when the start already lies within the goal tolerance (a path of no motion).
  UVP_FUZZ_CHECK(p.points_ne.size() >= 1);
  UVP_FUZZ_CHECK((p.points_ne[0] - rrt.startPoint()).norm() < 1e-5f);
  UVP_FUZZ_CHECK((p.points_ne.back() - rrt.goalPoint()).norm() <=
                 rrt.params().goal_tolerance_m + 1e-3f);
  float cost = 0.0f;
  for (std::size_t i = 1; i < p.points_ne.size(); ++i) {
    UVP_FUZZ_CHECK(map.motionValid(p.points_ne[i - 1], p.points_ne[i]));
    cost += map.edgeCost(p.points_ne[i - 1], p.points_ne[i]);  // directed (PLAN-24)
  }
  UVP_FUZZ_CHECK(std::isfinite(p.cost));
  UVP_FUZZ_CHECK(std::fabs(p.cost - cost) <= 1e-4f * cost + 1e-4f);
  UVP_FUZZ_CHECK(p.cost >= p.lengthM() * (1.0f - 1e-5f));
  UVP_FUZZ_CHECK(rrt.bestCost() == p.cost);
}

// A vehicle at `from` joins the valid path `path` (PLAN-19): a defined answer; a joined path
// starts at `from`, fits, has every segment valid and its cost the sum of edgeCost.
void checkJoin(const RiskMap& map, const Vec2f& from, const Path& path) {
  Path out;
  const JoinResult r = joinPathFrom(map, from, path, out);
  if (!isFinite(from) || path.empty()) {
    UVP_FUZZ_CHECK(r == JoinResult::bad_input);
    return;
  }
  if (r == JoinResult::at_start) {
    UVP_FUZZ_CHECK((path.points_ne[0] - from).norm() <= kJoinAtStartM);
    UVP_FUZZ_CHECK(out.points_ne.size() == path.points_ne.size());
    return;
  }
  if (r == JoinResult::no_valid_join) {
    // Only when no waypoint the joined path could hold is in valid reach.
    const std::size_t n = path.points_ne.size();
    for (std::size_t j = n + 1 > config::kMaxPathPoints ? 1 : 0; j < n; ++j) {
      UVP_FUZZ_CHECK(!map.motionValid(from, path.points_ne[j]));
    }
    return;
  }
  UVP_FUZZ_CHECK(r == JoinResult::joined);
  UVP_FUZZ_CHECK(out.points_ne.size() >= 2 && out.points_ne.size() <= config::kMaxPathPoints);
  UVP_FUZZ_CHECK(out.points_ne[0] == from);
  float cost = 0.0f;
  for (std::size_t i = 1; i < out.points_ne.size(); ++i) {
    UVP_FUZZ_CHECK(map.motionValid(out.points_ne[i - 1], out.points_ne[i]));
    cost += map.edgeCost(out.points_ne[i - 1], out.points_ne[i]);
  }
  UVP_FUZZ_CHECK(std::fabs(out.cost - cost) <= 1e-4f * cost + 1e-4f);
  UVP_FUZZ_CHECK(out.points_ne.back() == path.points_ne.back());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Reader in(data, size);

  // Map.
  const std::int32_t cn = 1 + in.u8() % 64;
  const std::int32_t ce = 1 + in.u8() % 64;
  const float res = in.uniform(0.1f, 2.0f);
  const Vec2f origin(in.uniform(-100.0f, 100.0f), in.uniform(-100.0f, 100.0f));
  GridGeometry geo;
  if (GridGeometry::make(origin,
                         Vec2f(static_cast<float>(cn) * res * 0.999f,
                               static_cast<float>(ce) * res * 0.999f),
                         res, geo) != GridConfigError::ok ||
      geo.cells_north > 64 || geo.cells_east > 64) {
    return 0;  // not a map this target is about (GridGeometry has its own tests)
  }
  UVP_FUZZ_CHECK(g_grid.configure(geo) == GridConfigError::ok);
  const std::uint8_t fill = in.u8();
  const int rects = fill % 9;
  for (int i = 0; i < rects; ++i) paintRect(in, geo);
  if ((fill & 0x10u) != 0) {
    const std::int32_t n = geo.cellCount();
    for (std::int32_t i = 0; i < n; i += 4) {
      const std::uint8_t b = in.u8();
      for (std::int32_t k = 0; k < 4 && i + k < n; ++k) {
        const CellLabel l = kLabels[(b >> (2 * k)) & 3u];
        if (l != CellLabel::unseen) g_grid.setLabel(geo.coordOf(i + k), l);
      }
    }
  }

  // Parameters.
  RiskParams rp;
  if ((fill & 0x20u) != 0) {
    rp.risk_gain = in.value(0.0f, 50.0f);
    rp.influence_m = in.value(0.0f, 6.0f);
    rp.vehicle_radius_m = in.value(0.0f, 2.0f);
  }
  if ((fill & 0x80u) != 0) {  // the directed camera term (PLAN-24)
    rp.camera_weight = in.value(0.0f, 5.0f);
    rp.camera_axis_rad = in.value(-4.0f, 4.0f);
    rp.camera_range_m = in.value(0.0f, 10.0f);
  }
  if (g_risk.setParams(rp) != RiskMapError::ok) {
    UVP_FUZZ_CHECK(!(std::isfinite(rp.risk_gain) && std::isfinite(rp.influence_m) &&
                     std::isfinite(rp.vehicle_radius_m) && rp.risk_gain >= 0.0f &&
                     rp.risk_gain <= RiskParams::kMaxRiskGain &&
                     rp.influence_m > 0.0f && rp.vehicle_radius_m >= 0.0f &&
                     std::isfinite(rp.camera_weight) && rp.camera_weight >= 0.0f &&
                     rp.camera_weight <= RiskParams::kMaxCameraWeight &&
                     std::fabs(rp.camera_axis_rad) <= uvp::kPi && std::isfinite(rp.camera_range_m) &&
                     rp.camera_range_m > 0.0f));
    UVP_FUZZ_CHECK(g_risk.setParams(RiskParams{}) == RiskMapError::ok);
  }
  UVP_FUZZ_CHECK(g_risk.refresh(g_grid) == RiskMapError::ok);
  UVP_FUZZ_CHECK(g_risk.ready());

  RrtStar* rrt = new (g_rrt_storage) RrtStar();
  RrtParams pp;
  if ((fill & 0x40u) != 0) {
    pp.steer_range_m = in.value(0.0f, 10.0f);
    pp.goal_bias = in.value(0.0f, 1.0f);
    pp.goal_tolerance_m = in.value(0.0f, 1.0f);
    pp.rewire_factor = in.value(1.0f, 3.0f);
    pp.path_bias = in.value(0.0f, 1.0f);
    pp.path_bias_radius_m = in.value(0.0f, 4.0f);
    pp.shortcut = in.flag();
    pp.bound_pruning = in.flag();
  }
  if (rrt->setParams(pp) != RrtStatus::ok) {
    UVP_FUZZ_CHECK(rrt->setParams(RrtParams{}) == RrtStatus::ok);
  }

  // Before any start(): defined answers.
  {
    const RrtSlice s = rrt->iterate(g_risk, 10);
    UVP_FUZZ_CHECK(s.status == RrtStatus::not_started && s.iterations == 0);
  }

  const Vec2f goal = fuzzPoint(in, geo);
  Vec2f start = fuzzPoint(in, geo);
  const std::uint32_t seed = in.u32();
  RrtStatus st = rrt->start(g_risk, start, goal, seed);
  // PLAN-26: an endpoint is a valid state too (stricter by motionValid's rounding margin only).
  UVP_FUZZ_CHECK(!g_risk.endpointValid(start) || g_risk.stateValid(start));
  UVP_FUZZ_CHECK(!g_risk.endpointValid(goal) || g_risk.stateValid(goal));
  if (!isFinite(start) || !isFinite(goal)) {
    UVP_FUZZ_CHECK(st == RrtStatus::bad_input);
  } else if (!g_risk.endpointValid(start)) {  // PLAN-26: a point a motion can leave
    UVP_FUZZ_CHECK(st == RrtStatus::start_invalid);
  } else if (!g_risk.endpointValid(goal)) {
    UVP_FUZZ_CHECK(st == RrtStatus::goal_invalid);
  } else {
    UVP_FUZZ_CHECK(st == RrtStatus::ok);
  }
  if (st != RrtStatus::ok) {
    rrt->~RrtStar();
    return 0;
  }
  checkPlan(*rrt, g_risk);

  for (int op = 0; op < 6 && !in.empty(); ++op) {
    const std::uint8_t k = in.u8();
    const auto t0 = std::chrono::steady_clock::now();
    switch (k % 4) {
      case 0:
      case 1: {
        const std::uint32_t iters = 1u + (in.u8() % 48u);
        const RrtSlice s = rrt->iterate(g_risk, iters);
        UVP_FUZZ_CHECK(s.status == RrtStatus::ok || s.status == RrtStatus::pool_full);
        UVP_FUZZ_CHECK(s.iterations <= iters && s.nodes_added <= s.iterations);
        break;
      }
      case 2: {
        paintRect(in, geo);
        const std::uint32_t rev = g_risk.revision();
        bool refreshed = false;
        UVP_FUZZ_CHECK(g_risk.refreshIfChanged(g_grid, refreshed) == RiskMapError::ok);
        if (refreshed) {
          UVP_FUZZ_CHECK(g_risk.revision() != rev);
          const RrtSlice s = rrt->iterate(g_risk, 5);
          UVP_FUZZ_CHECK(s.status == RrtStatus::map_changed && s.iterations == 0);
        }
        bool kept = false;
        const RrtStatus r = rrt->revalidate(g_risk, kept);
        UVP_FUZZ_CHECK(r == RrtStatus::ok || r == RrtStatus::start_invalid ||
                       r == RrtStatus::goal_invalid);
        if (r != RrtStatus::ok) {
          UVP_FUZZ_CHECK(!rrt->hasSolution());
          UVP_FUZZ_CHECK(!kept);
          rrt->~RrtStar();
          return 0;
        }
        UVP_FUZZ_CHECK(kept == rrt->hasSolution());
        break;
      }
      default: {
        // Re-plan from a new start towards the same goal (the previous path seeds the tree).
        const float before = rrt->bestCost();
        const bool had = rrt->hasSolution();
        const Vec2f old_start = rrt->startPoint();
        start = fuzzPoint(in, geo);
        if ((k & 0x80u) != 0) start = old_start;
        if (had) checkJoin(g_risk, start, rrt->bestPath());
        st = rrt->start(g_risk, start, goal, seed + 1u);
        if (st != RrtStatus::ok) {
          rrt->~RrtStar();
          return 0;
        }
        // Same start, same goal, unchanged map: never a costlier path (rrt_star.hpp).
        if ((k & 0x80u) != 0 && had) {
          UVP_FUZZ_CHECK(rrt->hasSolution());
          UVP_FUZZ_CHECK(rrt->bestCost() <= before * (1.0f + 1e-4f));
        }
        break;
      }
    }
    const auto t1 = std::chrono::steady_clock::now();
    checkPlan(*rrt, g_risk);
    if (fuzz::debugEnabled()) {
      const auto t2 = std::chrono::steady_clock::now();
      std::fprintf(stderr, "op %d kind %u: %lld us, check %lld us, nodes %zu\n", op, k % 4u,
                   static_cast<long long>(std::chrono::duration_cast<std::chrono::microseconds>(t1 - t0).count()),
                   static_cast<long long>(std::chrono::duration_cast<std::chrono::microseconds>(t2 - t1).count()),
                   rrt->nodeCount());
    }
  }
  rrt->~RrtStar();
  return 0;
}
