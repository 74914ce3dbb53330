// MAP-04 (traversal = brute-force reference on >= 100,000 random rays, edge and corner cases)
// and MAP-05 (clipping to the box, refusal of huge / non-finite input).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "firmware/core/map/ray_trace.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp;

namespace {

struct Visited {
  std::vector<CellCoord> cells;
  std::vector<std::int32_t> idx;
};

TraceInfo trace(const GridGeometry& geo, const Vec2f& a, const Vec2f& b, Visited& v) {
  v.cells.clear();
  v.idx.clear();
  return traceSegment(geo, a, b, [&](std::int32_t i) {
    v.cells.push_back(geo.coordOf(i));
    v.idx.push_back(i);
    return true;
  });
}

// Parametric interval [t0, t1] of segment a + t d (t in [0, 1]) inside box [lo, hi]^2 (cells).
bool clipToSquare(double ax, double ay, double dx, double dy, double lox, double loy, double hix,
                  double hiy, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const double a[2] = {ax, ay}, d[2] = {dx, dy}, lo[2] = {lox, loy}, hi[2] = {hix, hiy};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// Brute-force reference: for every cell, the length of the segment inside the open cell
// ("must" be visited when > eps) and whether the segment touches the closed cell (within eps).
// Then checks the traversal's properties. Returns a description of the first violation, or "".
std::string checkAgainstReference(const GridGeometry& geo, const Vec2f& a_ne, const Vec2f& b_ne,
                                  const TraceInfo& info, const Visited& v) {
  constexpr double kEps = 1e-6;  // in cells
  const double res = geo.resolution_m;
  const double ax = (static_cast<double>(a_ne.x()) - geo.origin_ne.x()) / res;
  const double ay = (static_cast<double>(a_ne.y()) - geo.origin_ne.y()) / res;
  const double bx = (static_cast<double>(b_ne.x()) - geo.origin_ne.x()) / res;
  const double by = (static_cast<double>(b_ne.y()) - geo.origin_ne.y()) / res;
  const double dx = bx - ax, dy = by - ay, len = std::sqrt(dx * dx + dy * dy);
  std::set<std::int32_t> seen;
  for (std::size_t k = 0; k < v.cells.size(); ++k) {
    const CellCoord& c = v.cells[k];
    if (v.idx[k] < 0 || v.idx[k] >= geo.cellCount()) return "visited a cell out of bounds";
    if (!seen.insert(v.idx[k]).second) return "visited a cell twice";
    if (k > 0) {
      const int man = std::abs(c.north - v.cells[k - 1].north) + std::abs(c.east - v.cells[k - 1].east);
      if (man != 1) return "consecutive cells do not share an edge";
    }
    double t0, t1;
    if (!clipToSquare(ax, ay, dx, dy, c.north - kEps, c.east - kEps, c.north + 1 + kEps,
                      c.east + 1 + kEps, t0, t1)) {
      return "visited a cell the segment does not touch";
    }
  }
  if (info.cells != static_cast<std::int32_t>(v.cells.size())) return "cell count disagrees";
  // Every cell the segment truly crosses must be visited, in order along the segment.
  std::vector<std::pair<double, std::int32_t>> must;
  for (std::int32_t n = 0; n < geo.cells_north; ++n) {
    for (std::int32_t e = 0; e < geo.cells_east; ++e) {
      double t0, t1;
      // Open cell: shrink it a little, so a segment lying on a grid line crosses neither side.
      if (!clipToSquare(ax, ay, dx, dy, n + 1e-9, e + 1e-9, n + 1 - 1e-9, e + 1 - 1e-9, t0, t1)) {
        continue;
      }
      if ((t1 - t0) * len > kEps) must.emplace_back(0.5 * (t0 + t1), geo.indexOf(CellCoord{n, e}));
    }
  }
  std::sort(must.begin(), must.end());
  std::size_t pos = 0;
  for (const auto& m : must) {
    const auto it = std::find(v.idx.begin() + static_cast<std::ptrdiff_t>(pos), v.idx.end(), m.second);
    if (it == v.idx.end()) {
      return seen.count(m.second) ? "crossed cells visited out of order" : "missed a crossed cell";
    }
    pos = static_cast<std::size_t>(it - v.idx.begin());
  }
  if (info.status == TraceStatus::missed_box && !must.empty()) return "missed_box but crosses cells";
  return "";
}

}  // namespace

TEST_CASE("MAP-04 traversal equals the brute-force reference on 100,000 random rays",
          "[map][trace][MAP-04]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(-3.7f, 11.2f), Vec2f(12.0f, 8.5f), 0.5f, geo) ==
          GridConfigError::ok);  // 24 x 17 cells, off-origin box
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> un(-8.0f, 16.0f), ue(5.0f, 25.0f);
  Visited v;
  std::int32_t failures = 0, clipped = 0, missed = 0, total_cells = 0, closed_form = 0,
               ok_plans = 0;
  std::string first_failure;
  for (int i = 0; i < 100000; ++i) {
    const Vec2f a(un(rng), ue(rng)), b(un(rng), ue(rng));
    const TraceInfo info = trace(geo, a, b, v);
    REQUIRE((info.status == TraceStatus::ok || info.status == TraceStatus::missed_box));
    if (info.status == TraceStatus::ok) ++ok_plans;
    if (planSegment(geo, a, b).lin_ok) ++closed_form;
    if (info.clipped_start || info.clipped_end) ++clipped;
    if (info.status == TraceStatus::missed_box) ++missed;
    total_cells += info.cells;
    const std::string err = checkAgainstReference(geo, a, b, info, v);
    if (!err.empty()) {
      if (failures == 0) first_failure = err;
      ++failures;
    }
  }
  INFO("first failure: " << first_failure);
  REQUIRE(failures == 0);
  REQUIRE(clipped > 10000);  // the sample exercises clipping
  REQUIRE(missed > 100);
  REQUIRE(total_cells > 1000000);
  // The sample checks the closed-form walk (the normal case; the stepwise walk is the fallback
  // and is checked against the reference in its own test below).
  REQUIRE(closed_form > ok_plans * 99 / 100);
}

TEST_CASE("MAP-04 rays with endpoints on cell edges and corners, and zero direction components",
          "[map][trace][MAP-04]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(10, 10), 0.5f, geo) == GridConfigError::ok);
  std::mt19937 rng(777);
  // Coordinates snapped to quarter cells: endpoints on edges, corners, centres; many rays are
  // axis-parallel or diagonal through corners.
  std::uniform_int_distribution<int> q(-8, 88);
  Visited v;
  std::int32_t failures = 0, axis_parallel = 0, degenerate = 0;
  std::string first_failure;
  for (int i = 0; i < 30000; ++i) {
    Vec2f a(0.125f * static_cast<float>(q(rng)), 0.125f * static_cast<float>(q(rng)));
    Vec2f b(0.125f * static_cast<float>(q(rng)), 0.125f * static_cast<float>(q(rng)));
    if (i % 3 == 0) b.x() = a.x();
    if (i % 5 == 0) b.y() = a.y();
    if (a.x() == b.x() || a.y() == b.y()) ++axis_parallel;
    if (a == b) ++degenerate;
    const TraceInfo info = trace(geo, a, b, v);
    const std::string err = checkAgainstReference(geo, a, b, info, v);
    if (!err.empty()) {
      if (failures == 0) first_failure = err;
      ++failures;
    }
  }
  INFO("first failure: " << first_failure);
  REQUIRE(failures == 0);
  REQUIRE(axis_parallel > 10000);
  REQUIRE(degenerate > 100);
}

TEST_CASE("MAP-04 edge and corner cases, exactly", "[map][trace][MAP-04]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(5, 5), 0.5f, geo) == GridConfigError::ok);
  Visited v;
  SECTION("a zero-length segment visits its one cell") {
    REQUIRE(trace(geo, Vec2f(1.1f, 2.2f), Vec2f(1.1f, 2.2f), v).status == TraceStatus::ok);
    REQUIRE(v.cells.size() == 1);
    CHECK(v.cells[0] == CellCoord{2, 4});
  }
  SECTION("starting on an edge and moving away from it does not visit the cell behind") {
    trace(geo, Vec2f(2.0f, 0.25f), Vec2f(1.2f, 0.25f), v);  // north 4.0 -> 2.4 cells
    REQUIRE(v.cells.size() == 2);
    CHECK(v.cells[0] == CellCoord{3, 0});
    CHECK(v.cells[1] == CellCoord{2, 0});
  }
  SECTION("ending on an edge does not spill into the next cell") {
    trace(geo, Vec2f(0.25f, 0.25f), Vec2f(1.0f, 0.25f), v);  // ends on north = 2 cells
    REQUIRE(v.cells.size() == 2);
    CHECK(v.cells[1] == CellCoord{1, 0});
  }
  SECTION("a diagonal through corners is a 4-connected chain from start to end cell") {
    trace(geo, Vec2f(0.0f, 0.0f), Vec2f(1.5f, 1.5f), v);  // corner (0,0) to corner (3,3)
    REQUIRE(v.cells.size() == 5);
    CHECK(v.cells.front() == CellCoord{0, 0});
    CHECK(v.cells.back() == CellCoord{2, 2});
    CHECK(v.cells[2] == CellCoord{1, 1});
  }
  SECTION("a segment along a grid line takes the north/east side") {
    trace(geo, Vec2f(1.0f, 0.25f), Vec2f(1.0f, 1.25f), v);  // north = 2 cells exactly
    REQUIRE(v.cells.size() == 3);
    for (const CellCoord& c : v.cells) CHECK(c.north == 2);
  }
  SECTION("pure east and pure south rays") {
    trace(geo, Vec2f(0.75f, 0.1f), Vec2f(0.75f, 4.9f), v);
    REQUIRE(v.cells.size() == 10);
    for (std::size_t k = 0; k < v.cells.size(); ++k) CHECK(v.cells[k] == CellCoord{1, static_cast<std::int32_t>(k)});
    trace(geo, Vec2f(4.9f, 0.3f), Vec2f(0.1f, 0.3f), v);
    REQUIRE(v.cells.size() == 10);
    CHECK(v.cells.front() == CellCoord{9, 0});
    CHECK(v.cells.back() == CellCoord{0, 0});
  }
}

TEST_CASE("MAP-05 rays leaving or crossing the box are clipped, never out of bounds",
          "[map][trace][MAP-05]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(5, 5), 0.5f, geo) == GridConfigError::ok);
  Visited v;
  TraceInfo info = trace(geo, Vec2f(2.6f, 2.6f), Vec2f(2.6f, 40.0f), v);  // leaves east
  CHECK(info.status == TraceStatus::ok);
  CHECK(info.clipped_end);
  CHECK_FALSE(info.clipped_start);
  CHECK(v.cells.size() == 5);
  CHECK(v.cells.back() == CellCoord{5, 9});
  info = trace(geo, Vec2f(-10.0f, 2.6f), Vec2f(20.0f, 2.6f), v);  // crosses south to north
  CHECK(info.clipped_start);
  CHECK(info.clipped_end);
  CHECK(v.cells.size() == 10);
  CHECK(v.cells.front() == CellCoord{0, 5});
  CHECK(v.cells.back() == CellCoord{9, 5});
  info = trace(geo, Vec2f(-1.0f, -1.0f), Vec2f(-1.0f, 9.0f), v);  // passes outside
  CHECK(info.status == TraceStatus::missed_box);
  CHECK(v.cells.empty());
  info = trace(geo, Vec2f(5.0f, 1.2f), Vec2f(5.0f, 3.2f), v);  // along the north edge
  for (const CellCoord& c : v.cells) CHECK(geo.inBounds(c));
}

TEST_CASE("MAP-05 huge or non-finite input is refused", "[map][trace][MAP-05]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(5, 5), 0.5f, geo) == GridConfigError::ok);
  Visited v;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  CHECK(trace(geo, Vec2f(nan, 1), Vec2f(1, 1), v).status == TraceStatus::non_finite);
  CHECK(trace(geo, Vec2f(1, 1), Vec2f(1, inf), v).status == TraceStatus::non_finite);
  CHECK(trace(geo, Vec2f(1, 1), Vec2f(1e30f, -1e30f), v).status == TraceStatus::out_of_range);
  CHECK(trace(geo, Vec2f(1, 1), Vec2f(1e5f, 1), v).status == TraceStatus::out_of_range);
  CHECK(v.cells.empty());
  CHECK(trace(GridGeometry{}, Vec2f(1, 1), Vec2f(2, 2), v).status == TraceStatus::no_grid);
  // A long but sane ray is fine.
  CHECK(trace(geo, Vec2f(1, 1), Vec2f(1000.0f, 1), v).status == TraceStatus::ok);
  CHECK(std::string(describe(TraceStatus::out_of_range)).find("refused") != std::string::npos);
}

TEST_CASE("MAP-05 the visitor can stop the traversal; tracing never allocates",
          "[map][trace][MAP-05][MAP-12]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(200, 200), 0.5f, geo) == GridConfigError::ok);
  std::int32_t count = 0;
  TraceInfo info;
  UVP_REQUIRE_NO_ALLOCATIONS({
    info = traceSegment(geo, Vec2f(0.1f, 0.1f), Vec2f(199.9f, 199.8f),
                        [&](std::int32_t) { return ++count < 10; });
  });
  CHECK(info.stopped);
  CHECK(count == 10);
  CHECK(info.cells == 10);
  count = 0;
  info = traceSegment(geo, Vec2f(0.1f, 0.1f), Vec2f(199.9f, 199.8f),
                      [&](std::int32_t) { return ++count > 0; });
  CHECK(info.cells == 799);  // 1 + 399 + 399: full-capacity diagonal
}

TEST_CASE("MAP-04 a split walk visits the same chain, in three runs at the given step",
          "[map][trace][MAP-04]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(20, 20), 0.5f, geo) == GridConfigError::ok);
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> u(-2.0f, 22.0f), f(0.0f, 1.0f);
  Visited whole;
  std::int32_t mismatches = 0, hit_cell_wrong = 0, splits = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec2f a(u(rng), u(rng)), b(u(rng), u(rng));
    const TracePlan plan = planSegment(geo, a, b);
    trace(geo, a, b, whole);
    REQUIRE(plan.cells() == static_cast<std::int32_t>(whole.idx.size()));
    const double t = f(rng);
    const std::int32_t split = stepsToParam(plan, geo, t);
    std::vector<std::int32_t> before, at, after;
    walkSegmentSplit(
        plan, split, [&](std::int32_t k) { before.push_back(k); return true; },
        [&](std::int32_t k) { at.push_back(k); return true; },
        [&](std::int32_t k) { after.push_back(k); return true; });
    std::vector<std::int32_t> all = before;
    all.insert(all.end(), at.begin(), at.end());
    all.insert(all.end(), after.begin(), after.end());
    if (all != whole.idx) ++mismatches;
    const Vec2f p = a + static_cast<float>(t) * (b - a);
    if (split >= 0) {
      ++splits;
      if (static_cast<std::int32_t>(before.size()) != split || at.size() != 1) ++mismatches;
      if (at.size() == 1 && at[0] != geo.indexOf(geo.cellOf(p))) ++hit_cell_wrong;
    } else if (plan.status == TraceStatus::ok && geo.contains(p)) {
      ++mismatches;  // a point inside the box must be found on the walk
    }
  }
  CHECK(mismatches == 0);
  CHECK(hit_cell_wrong == 0);  // generic points: the split cell is the point's own cell
  CHECK(splits > 5000);
}

namespace {
std::vector<std::int32_t> walkPlan(const TracePlan& plan) {
  std::vector<std::int32_t> out;
  auto v = [&](std::int32_t k) {
    out.push_back(k);
    return true;
  };
  walkSegmentSplit(plan, -1, v, v, v);
  return out;
}
}  // namespace

TEST_CASE("MAP-04 the closed-form walk and the stepwise walk both equal the reference",
          "[map][trace][MAP-04]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(-3.7f, 11.2f), Vec2f(12.0f, 8.5f), 0.5f, geo) ==
          GridConfigError::ok);
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> un(-8.0f, 16.0f), ue(5.0f, 25.0f);
  std::uniform_int_distribution<int> q(-8, 56);
  std::int32_t closed = 0, ok_plans = 0, same = 0, failures = 0;
  std::string first_failure;
  Visited v;
  for (int i = 0; i < 40000; ++i) {
    Vec2f a(un(rng), ue(rng)), b(un(rng), ue(rng));
    if (i % 2 == 1) {  // snapped to quarter cells: corners, edges, axis-parallel rays
      auto snap = [&] { return 0.125f * static_cast<float>(q(rng)); };
      a = geo.origin_ne + Vec2f(snap(), snap());
      b = geo.origin_ne + Vec2f(snap(), snap());
      if (i % 6 == 1) b.x() = a.x();
    }
    const TracePlan lin = planSegment(geo, a, b);
    const TracePlan stepwise = planSegment(geo, a, b, false);
    REQUIRE(lin.status == stepwise.status);
    if (lin.status != TraceStatus::ok) continue;
    ++ok_plans;
    REQUIRE_FALSE(stepwise.lin_ok);
    if (lin.lin_ok) ++closed;
    const std::vector<std::int32_t> c1 = walkPlan(lin), c2 = walkPlan(stepwise);
    if (c1 == c2) ++same;
    for (const auto* chain : {&c1, &c2}) {
      v.idx = *chain;
      v.cells.clear();
      for (std::int32_t k : *chain) v.cells.push_back(geo.coordOf(k));
      TraceInfo info;
      info.status = TraceStatus::ok;
      info.cells = static_cast<std::int32_t>(chain->size());
      const std::string err = checkAgainstReference(geo, a, b, info, v);
      if (!err.empty()) {
        if (failures == 0) first_failure = err + (chain == &c1 ? " (closed form)" : " (stepwise)");
        ++failures;
      }
    }
  }
  INFO("first failure: " << first_failure);
  CHECK(failures == 0);
  CHECK(ok_plans > 30000);
  CHECK(closed > ok_plans * 99 / 100);  // the closed form is the normal case
  CHECK(same > ok_plans * 99 / 100);    // and differs only at exact corner ties, if at all
}

namespace {
// Random split walks for MAP-04 and MAP-05: a 20 m box at 0.5 m (40 x 40 cells), segments
// between points up to 2 m outside it, each split at a random parameter (stepsToParam).
struct RandomSplitWalks {
  explicit RandomSplitWalks(std::uint32_t seed) : rng(seed) {
    REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(20, 20), 0.5f, geo) == GridConfigError::ok);
  }
  TracePlan next(bool closed_form, std::int32_t& split) {
    const Vec2f a(u(rng), u(rng)), b(u(rng), u(rng));
    const TracePlan plan = planSegment(geo, a, b, closed_form);
    split = stepsToParam(plan, geo, static_cast<double>(f(rng)));
    return plan;
  }
  GridGeometry geo;
  std::mt19937 rng;
  std::uniform_real_distribution<float> u{-2.0f, 22.0f}, f{0.0f, 1.0f};
};
std::array<Cell, 40 * 40> g_walk_cells{};  // the element walks' array, indexed like the box
}  // namespace

TEST_CASE("MAP-04 the element walk visits the same cells as the index walk",
          "[map][trace][MAP-04][MAP-12]") {
  RandomSplitWalks walks(99);
  auto& cells = g_walk_cells;
  std::int32_t mismatches = 0;
  for (int i = 0; i < 5000; ++i) {
    std::int32_t split = -1;
    const TracePlan plan = walks.next(i % 2 == 0, split);
    std::vector<std::int32_t> by_index, by_element;
    auto tag = [&](std::vector<std::int32_t>& out, std::int32_t run) {
      return [&out, run](std::int32_t k) {
        out.push_back(k * 4 + run);
        return true;
      };
    };
    walkSegmentSplit(plan, split, tag(by_index, 0), tag(by_index, 1), tag(by_index, 2));
    auto etag = [&](std::int32_t run) {
      return [&by_element, run](Cell& c) {
        by_element.push_back(static_cast<std::int32_t>(&c - cells.data()) * 4 + run);
        return true;
      };
    };
    by_element.reserve(256);  // more than any walk here: no growth inside the guard
    TraceInfo info;
    UVP_REQUIRE_NO_ALLOCATIONS({
      info = walkSegmentSplitElements(plan, split, cells.data(), etag(0), etag(1), etag(2));
    });
    if (by_index != by_element || info.cells != plan.cells()) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("MAP-05 a visitor stopping in any run ends the walk there, both walks, cells counted",
          "[map][trace][MAP-05]") {
  RandomSplitWalks walks(7);
  auto& cells = g_walk_cells;
  std::int32_t wrong = 0, runs_stopped[3] = {0, 0, 0};
  for (int i = 0; i < 5000; ++i) {
    std::int32_t split = -1;
    const TracePlan plan = walks.next(i % 2 == 0, split);
    if (plan.status != TraceStatus::ok) continue;
    const std::int32_t total = plan.cells();
    const std::int32_t stop_at = std::uniform_int_distribution<std::int32_t>(0, total - 1)(walks.rng);
    // The run the stopping cell lies in: before [0, split), at split, after (split, total).
    const std::int32_t s = split < 0 || split > total ? total : split;
    ++runs_stopped[stop_at < s ? 0 : (stop_at == s ? 1 : 2)];
    std::vector<std::int32_t> full, by_index, by_element;
    auto all = [&](std::int32_t k) {
      full.push_back(k);
      return true;
    };
    walkSegmentSplit(plan, split, all, all, all);
    auto upto = [&](std::int32_t k) {
      by_index.push_back(k);
      return static_cast<std::int32_t>(by_index.size()) <= stop_at;
    };
    const TraceInfo a = walkSegmentSplit(plan, split, upto, upto, upto);
    auto eupto = [&](Cell& c) {
      by_element.push_back(static_cast<std::int32_t>(&c - cells.data()));
      return static_cast<std::int32_t>(by_element.size()) <= stop_at;
    };
    const TraceInfo b = walkSegmentSplitElements(plan, split, cells.data(), eupto, eupto, eupto);
    full.resize(static_cast<std::size_t>(stop_at) + 1);
    if (!a.stopped || !b.stopped || a.cells != stop_at + 1 || b.cells != stop_at + 1 ||
        by_index != full || by_element != full) {
      ++wrong;
    }
  }
  CHECK(wrong == 0);
  // Every run was stopped in, many times.
  CHECK(runs_stopped[0] > 100);
  CHECK(runs_stopped[1] > 100);
  CHECK(runs_stopped[2] > 100);
}
