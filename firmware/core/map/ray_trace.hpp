// Ray traversal over the bounded grid (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for
// Ray Tracing", Eurographics 1987), for the segment from `from_ne` to `to_ne`.
//
// Which cells: exactly the cells whose interior the segment crosses, in order from `from_ne`,
// as a 4-connected chain (consecutive cells share an edge), each cell once. Where the segment
// passes exactly through a cell corner the chain includes one of the two side cells that it
// only touches (a 4-connected chain must); where it runs exactly along a grid line it takes the
// cells on the north/east side of the line. Endpoints lying on a cell edge belong to the cell
// the segment is in just after the start / just before the end (direction-aware), so a segment
// ending on an edge does not spill into the next cell.
//
// Bounded grid: the segment is first clipped to the box (Liang-Barsky); parts outside are never
// visited, and no visited index is ever out of bounds. The number of cells is known before the
// walk: 1 + |dn| + |de| between the clipped end cells, at most 2 * kMaxGridSideCells - 1. The
// walk takes exactly that many steps, and its north/east decision is forced once one axis has
// no steps left, so rounding can never push it past the end cell or out of the box.
//
// Refused: non-finite coordinates (TraceStatus::non_finite), and coordinates farther than
// kTraceLimitCells cells from the box origin (TraceStatus::out_of_range; a sonar beam is
// ~40 cells, so such input is corrupt, and refusing it keeps the arithmetic exact enough).
//
// Two phases, so a caller can look at the clipped plan before it walks:
//   planSegment()  O(1): clipping and set-up in double (~40 flops, three divisions).
//   walkSegmentSplit()  O(cells): per cell a sign mask of the crossing-parameter difference,
//                  two masked adds (branch-free), then the visitor; the walk can be split
//                  in three runs with three visitors (free / hit / shadow for a sonar beam).
// The crossing parameters are kept as one 64-bit fixed-point difference (2^-50 of the segment
// parameter, i.e. < 1e-10 cell over the longest allowed segment), which keeps the loop's
// dependency chain to a few integer operations.
//
// Beam width: the map traces one ray per beam along the beam axis (see sdd.md, "Choices").
// No allocation. Pure functions: thread-safe on distinct visitors.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/grid.hpp"

namespace uvp {

inline constexpr double kTraceLimitCells = 16.0 * config::kMaxGridSideCells;

enum class TraceStatus : std::uint8_t {
  ok = 0,        // visited >= 1 cell
  missed_box,    // the segment does not meet the box: nothing visited (not an error)
  non_finite,    // refused
  out_of_range,  // refused: an endpoint is absurdly far from the box
  no_grid,       // refused: geometry has no cells
};
const char* describe(TraceStatus s);

// A clipped segment, ready to walk. Plain value; valid for the geometry it was planned on.
struct TracePlan {
  TraceStatus status = TraceStatus::no_grid;
  bool clipped_start = false;  // from_ne was outside the box
  bool clipped_end = false;    // to_ne was outside the box
  std::int32_t first_index = 0;  // linear index of the first cell
  std::int32_t last_index = 0;   // linear index of the last cell
  std::int32_t steps = 0;        // cells - 1
  std::int32_t steps_north = 0;  // of those, steps along north
  std::int32_t index_step_north = 0;  // +-cells_east
  std::int32_t index_step_east = 0;   // +-1
  std::int32_t first_north = 0;  // first cell
  std::int32_t first_east = 0;
  std::int8_t dir_north = 0;     // sign of the segment's north component (-1, 0, 1)
  std::int8_t dir_east = 0;
  double ax = 0.0, ay = 0.0;     // unclipped start, in cells from the box origin
  double dx = 0.0, dy = 0.0;     // unclipped end minus start, in cells
  std::int64_t diff = 0;         // fixed point: t(next north crossing) - t(next east crossing)
  std::int64_t delta_north = 0;  // fixed point t between north crossings
  std::int64_t delta_east = 0;

  std::int32_t cells() const { return status == TraceStatus::ok ? steps + 1 : 0; }
};

struct TraceInfo {
  TraceStatus status = TraceStatus::no_grid;
  std::int32_t cells = 0;      // cells visited (the visitor may stop early)
  bool clipped_start = false;
  bool clipped_end = false;
  bool stopped = false;        // a visitor returned false
};

namespace detail {
inline constexpr double kFixedOne = 1125899906842624.0;  // 2^50
inline constexpr double kFixedMaxT = 8.0;                // clamp: beyond the segment anyway

inline std::int64_t toFixed(double t) {
  if (!(t < kFixedMaxT)) t = kFixedMaxT;  // also +inf
  if (t < 0.0) t = 0.0;
  return static_cast<std::int64_t>(t * kFixedOne);
}

// floor() for |x| <= kTraceLimitCells (checked by the caller): truncation, then one fix-up.
// Exact, and much cheaper than a libm call on baseline x86-64.
__attribute__((always_inline)) inline std::int32_t floorCells(double x) {
  const std::int32_t i = static_cast<std::int32_t>(x);
  return x < static_cast<double>(i) ? i - 1 : i;
}

// Cell of coordinate x (in cells) for a point where the segment starts (`at_start`) or ends,
// moving with direction sign d. On an edge the cell is the one the segment lies in. Clamped to
// [0, n - 1] (a clipped point may lie on the far edge of the box).
__attribute__((always_inline)) inline std::int32_t edgeAwareCell(double x, double d, bool at_start,
                                                          std::int32_t n) {
  std::int32_t f = floorCells(x);
  if (x == static_cast<double>(f) && ((at_start && d < 0.0) || (!at_start && d > 0.0))) --f;
  if (f < 0) return 0;
  if (f > n - 1) return n - 1;
  return f;
}

// Liang-Barsky clip of p(t) = a + t d, t in [t0, t1], to the slab [0, hi], with inv_d = 1/d
// (unused when d == 0). False if empty.
__attribute__((always_inline)) inline bool clipSlab(double a, double d, double inv_d, double hi,
                                                    double& t0, double& t1) {
  if (d == 0.0) return a >= 0.0 && a <= hi;
  // min/max rather than a swap: the direction's sign is unpredictable, a branch would miss.
  const double ta = (0.0 - a) * inv_d, tb = (hi - a) * inv_d;
  t0 = std::max(t0, std::min(ta, tb));
  t1 = std::min(t1, std::max(ta, tb));
  return t0 <= t1;
}
}  // namespace detail

// Clips and prepares the segment. O(1). Never fails other than by the status it returns.
inline TracePlan planSegment(const GridGeometry& geo, const Vec2f& from_ne, const Vec2f& to_ne) {
  TracePlan p;
  const std::int32_t rows = geo.cells_north, cols = geo.cells_east;
  if (rows <= 0 || cols <= 0 || !(geo.resolution_m > 0.0f)) return p;
  if (!isFinite(from_ne) || !isFinite(to_ne)) {
    p.status = TraceStatus::non_finite;
    return p;
  }
  const double res = static_cast<double>(geo.resolution_m);
  const double inv_res = 1.0 / res;
  const double on = static_cast<double>(geo.origin_ne.x()), oe = static_cast<double>(geo.origin_ne.y());
  const double ax = (static_cast<double>(from_ne.x()) - on) * inv_res;
  const double ay = (static_cast<double>(from_ne.y()) - oe) * inv_res;
  const double bx = (static_cast<double>(to_ne.x()) - on) * inv_res;
  const double by = (static_cast<double>(to_ne.y()) - oe) * inv_res;
  if (std::fabs(ax) > kTraceLimitCells || std::fabs(ay) > kTraceLimitCells ||
      std::fabs(bx) > kTraceLimitCells || std::fabs(by) > kTraceLimitCells) {
    p.status = TraceStatus::out_of_range;
    return p;
  }
  const double dx = bx - ax, dy = by - ay;  // x = north, y = east, in cells
  // 1/dx from the metre difference: this division does not wait for 1/res.
  const double dx_m = static_cast<double>(to_ne.x()) - static_cast<double>(from_ne.x());
  const double dy_m = static_cast<double>(to_ne.y()) - static_cast<double>(from_ne.y());
  const double inv_dx = dx != 0.0 && dx_m != 0.0 ? res / dx_m : 0.0;
  const double inv_dy = dy != 0.0 && dy_m != 0.0 ? res / dy_m : 0.0;
  p.ax = ax;
  p.ay = ay;
  p.dx = dx;
  p.dy = dy;
  double t0 = 0.0, t1 = 1.0;
  if (!detail::clipSlab(ax, dx, inv_dx, static_cast<double>(rows), t0, t1) ||
      !detail::clipSlab(ay, dy, inv_dy, static_cast<double>(cols), t0, t1)) {
    p.status = TraceStatus::missed_box;
    return p;
  }
  p.clipped_start = t0 > 0.0;
  p.clipped_end = t1 < 1.0;
  const double sx = p.clipped_start ? ax + t0 * dx : ax, sy = p.clipped_start ? ay + t0 * dy : ay;
  const double ex = p.clipped_end ? ax + t1 * dx : bx, ey = p.clipped_end ? ay + t1 * dy : by;

  const std::int32_t n = detail::edgeAwareCell(sx, dx, true, rows);
  const std::int32_t e = detail::edgeAwareCell(sy, dy, true, cols);
  std::int32_t n_end = detail::edgeAwareCell(ex, dx, false, rows);
  std::int32_t e_end = detail::edgeAwareCell(ey, dy, false, cols);
  const std::int32_t step_n = dx < 0.0 ? -1 : 1, step_e = dy < 0.0 ? -1 : 1;
  // A degenerate (sub-ulp) segment on an edge can put the end cell "behind" the start cell.
  if ((n_end - n) * step_n < 0) n_end = n;
  if ((e_end - e) * step_e < 0) e_end = e;
  p.steps_north = (n_end - n) * step_n;
  p.steps = p.steps_north + (e_end - e) * step_e;
  p.index_step_north = step_n * cols;
  p.index_step_east = step_e;
  p.first_index = n * cols + e;
  p.first_north = n;
  p.first_east = e;
  p.dir_north = static_cast<std::int8_t>(dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0));
  p.dir_east = static_cast<std::int8_t>(dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0));
  p.last_index = n_end * cols + e_end;
  // Crossing parameters along the original segment (t in [0, 1]); an axis without steps never
  // decides (walkSegment forces the other axis), so its infinities are harmless.
  const double tmax_n = dx != 0.0 ? (static_cast<double>(n + (step_n > 0 ? 1 : 0)) - ax) * inv_dx : HUGE_VAL;
  const double tmax_e = dy != 0.0 ? (static_cast<double>(e + (step_e > 0 ? 1 : 0)) - ay) * inv_dy : HUGE_VAL;
  p.delta_north = detail::toFixed(dx != 0.0 ? std::fabs(inv_dx) : HUGE_VAL);
  p.delta_east = detail::toFixed(dy != 0.0 ? std::fabs(inv_dy) : HUGE_VAL);
  p.diff = detail::toFixed(tmax_n) - detail::toFixed(tmax_e);
  p.status = TraceStatus::ok;
  return p;
}

// For splitting one walk at a point of the segment (a sonar detection): the number of steps
// from the plan's first cell to the cell the segment is in just before the point at parameter
// `t` (0 = from_ne, 1 = to_ne), or -1 when that point is outside the box, t is not in [0, 1],
// or the plan is not ok. Clamped to the plan, so rounding can never point past the walk. O(1).
inline std::int32_t stepsToParam(const TracePlan& plan, const GridGeometry& geo, double t) {
  if (plan.status != TraceStatus::ok || !(t >= 0.0 && t <= 1.0)) return -1;
  const double px = plan.ax + t * plan.dx, py = plan.ay + t * plan.dy;
  if (!(px >= 0.0 && py >= 0.0 && px <= static_cast<double>(geo.cells_north) &&
        py <= static_cast<double>(geo.cells_east))) {
    return -1;
  }
  const std::int32_t n = detail::edgeAwareCell(px, plan.dir_north, false, geo.cells_north);
  const std::int32_t e = detail::edgeAwareCell(py, plan.dir_east, false, geo.cells_east);
  const std::int32_t sn = plan.index_step_north > 0 ? 1 : -1, se = plan.index_step_east;
  std::int32_t kn = (n - plan.first_north) * sn, ke = (e - plan.first_east) * se;
  const std::int32_t steps_east = plan.steps - plan.steps_north;
  kn = kn < 0 ? 0 : (kn > plan.steps_north ? plan.steps_north : kn);
  ke = ke < 0 ? 0 : (ke > steps_east ? steps_east : ke);
  return kn + ke;
}

namespace detail {
// The walk's state between cells. step() moves to the next cell of the chain; callers make
// exactly plan.steps calls. Kept small (the hot loop's registers are scarce).
struct SegmentWalker {
  explicit SegmentWalker(const TracePlan& plan)
      : idx(plan.first_index),
        rem_n(plan.steps_north),
        left(plan.steps),
        diff(plan.diff),
        de_neg(-plan.delta_east),
        dd(plan.delta_north + plan.delta_east),
        ie(plan.index_step_east),
        di(plan.index_step_north - plan.index_step_east) {}

  __attribute__((always_inline)) void step() {
    // 0 < rem_n < left: both axes have steps left (one unsigned compare; predictable: true
    // until one axis runs out).
    if (static_cast<std::uint32_t>(rem_n - 1) < static_cast<std::uint32_t>(left - 1)) {
      // The crossing order decides. The choice is data-dependent, so it is a sign mask, not a
      // branch; the loop-carried chain is diff -> shift -> and -> add.
      const std::int64_t m64 = diff >> 63;  // all ones when the north crossing comes first
      const std::int32_t m32 = static_cast<std::int32_t>(m64);
      idx += ie + (di & m32);
      diff += de_neg + (dd & m64);
      rem_n += m32;  // -1 on a north step
    } else if (rem_n > 0) {  // only north left: forced, whatever rounding says
      idx += ie + di;
      --rem_n;
    } else {  // only east left
      idx += ie;
    }
    --left;
  }

  std::int32_t idx, rem_n, left;  // left: steps still to take, rem_n of them north
  std::int64_t diff;
  const std::int64_t de_neg, dd;  // east: -delta_east; north: +delta_north (= de_neg + dd)
  const std::int32_t ie, di;      // east index step; north minus east index step
};
}  // namespace detail

// Walks a planned segment in three runs: `before(index)` for the cells at walk positions
// [0, split), `at(index)` for the cell at position `split`, `after(index)` for the rest (each
// `bool f(std::int32_t linear_index)`, false = stop). split < 0 or >= cells: everything goes to
// `before`. Nothing is visited unless plan.status is ok. O(cells); loop bound plan.steps + 1.
// (Three loops instead of one visitor with a branch on the position: the branch would
// mispredict at each change, which costs as much as a few cells.)
template <typename Before, typename At, typename After>
TraceInfo walkSegmentSplit(const TracePlan& plan, std::int32_t split, Before&& before, At&& at,
                           After&& after) {
  TraceInfo info;
  info.status = plan.status;
  info.clipped_start = plan.clipped_start;
  info.clipped_end = plan.clipped_end;
  if (plan.status != TraceStatus::ok) return info;
  const std::int32_t total = plan.steps + 1;
  if (split < 0 || split > total) split = total;
  detail::SegmentWalker w(plan);
  // Cell 0 (no step before it), then each run: step, visit.
  const bool first_ok = split > 0 ? before(w.idx) : at(w.idx);
  if (!first_ok) {
    info.cells = 1;
    info.stopped = true;
    return info;
  }
  std::int32_t done = 1;
  for (std::int32_t c = split - 1; c > 0; --c) {  // the rest of [0, split)
    w.step();
    ++done;
    if (!before(w.idx)) {
      info.cells = done;
      info.stopped = true;
      return info;
    }
  }
  if (split > 0 && split < total) {
    w.step();
    ++done;
    if (!at(w.idx)) {
      info.cells = done;
      info.stopped = true;
      return info;
    }
  }
  for (std::int32_t c = total - done; c > 0; --c) {
    w.step();
    ++done;
    if (!after(w.idx)) {
      info.cells = done;
      info.stopped = true;
      return info;
    }
  }
  info.cells = done;
  return info;
}

// Plans and walks with one visitor `bool visit(std::int32_t linear_index)` for every cell.
// Cell coordinates: GridGeometry::coordOf(index).
template <typename Visitor>
TraceInfo traceSegment(const GridGeometry& geo, const Vec2f& from_ne, const Vec2f& to_ne,
                       Visitor&& visit) {
  return walkSegmentSplit(planSegment(geo, from_ne, to_ne), -1, visit, visit, visit);
}

}  // namespace uvp
