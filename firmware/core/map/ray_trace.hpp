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
// Bounded grid: the segment is first clipped to the box (Liang-Barsky; skipped when both
// endpoints are strictly inside); parts outside are never visited, and no visited index is ever
// out of bounds. The number of cells is known before the walk: 1 + |dn| + |de| between the
// clipped end cells, at most 2 * kMaxGridSideCells - 1, and the walk takes exactly that many
// steps, never leaving the rectangle of its first and last cells.
//
// Refused: non-finite coordinates (TraceStatus::non_finite), and coordinates farther than
// kTraceLimitCells cells from the box origin (TraceStatus::out_of_range; a sonar beam is
// ~40 cells, so such input is corrupt, and refusing it keeps the arithmetic exact enough).
//
// Two phases, so a caller can look at the clipped plan before it walks:
//   planSegment()  O(1): clipping and set-up in double (one division in the common case).
//   walkSegmentSplit()  O(cells): the walk can be split in three runs with three visitors
//                  (free / hit / shadow for a sonar beam); walkSegmentSplitElements() is the
//                  same walk handing the visitors array elements instead of indices.
// Two ways to walk the same chain, chosen by the plan:
//   closed form (normal case): the number of north steps among the first k is
//                  floor((x0 + k q) / 2^48), so a step is two adds, a shift and a multiply,
//                  with no decision and no loop-carried chain beyond the two adds. The plan
//                  checks that the count starts at 0 and ends at exactly steps_north, which
//                  keeps the chain inside the start/end rectangle; otherwise:
//   stepwise (fallback, and for tests): Amanatides-Woo on one 64-bit fixed-point difference
//                  of crossing parameters (2^-50), a branch-free sign-mask step, forced once
//                  one axis has no steps left, so rounding can never leave the rectangle.
// Both agree with the brute-force reference (MAP-04), and with each other except possibly at
// exact corner ties, where either side cell is correct.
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
  // Closed form of the same chain (see LinearWalker): after k steps, ((lin_x0 + k * lin_q)
  // >> kLinearShift) of them were north. Valid only when lin_ok (checked at planning time).
  bool lin_ok = false;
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
  std::int64_t lin_x0 = 0;
  std::int64_t lin_q = 0;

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
inline constexpr int kLinearShift = 48;                   // closed-form fraction bits
inline constexpr double kLinearOne = 281474976710656.0;   // 2^48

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

// A plan that only carries a status (refusals, misses).
inline TracePlan statusPlan(TraceStatus s) {
  TracePlan p;
  p.status = s;
  return p;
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
// Always inlined: the caller's walk then starts without a call and a TracePlan round trip
// through memory, and the set-up overlaps the caller's own work (the beam projection).
// `closed_form` = false forces the stepwise walk (for tests that compare the two walks).
__attribute__((always_inline)) inline TracePlan planSegment(const GridGeometry& geo,
                                                            const Vec2f& from_ne,
                                                            const Vec2f& to_ne,
                                                            bool closed_form = true) {
  // The plan is assembled at the end, every field assigned: no block clear of the whole
  // struct on the hot path (a `rep stos` costs as much as a dozen cells).
  const std::int32_t rows = geo.cells_north, cols = geo.cells_east;
  if (rows <= 0 || cols <= 0 || !(geo.resolution_m > 0.0f)) {
    return detail::statusPlan(TraceStatus::no_grid);
  }
  if (!isFinite(from_ne) || !isFinite(to_ne)) return detail::statusPlan(TraceStatus::non_finite);
  const double res = static_cast<double>(geo.resolution_m);
  const double inv_res = 1.0 / res;
  const double on = static_cast<double>(geo.origin_ne.x()), oe = static_cast<double>(geo.origin_ne.y());
  const double ax = (static_cast<double>(from_ne.x()) - on) * inv_res;
  const double ay = (static_cast<double>(from_ne.y()) - oe) * inv_res;
  const double bx = (static_cast<double>(to_ne.x()) - on) * inv_res;
  const double by = (static_cast<double>(to_ne.y()) - oe) * inv_res;
  if (std::fabs(ax) > kTraceLimitCells || std::fabs(ay) > kTraceLimitCells ||
      std::fabs(bx) > kTraceLimitCells || std::fabs(by) > kTraceLimitCells) {
    return detail::statusPlan(TraceStatus::out_of_range);
  }
  const double dx = bx - ax, dy = by - ay;  // x = north, y = east, in cells
  // 1/dx from the metre difference (exact zero for a zero difference), so that it does not
  // wait for 1/res. Needed only for clipping and for the stepwise walk, both rare: the two
  // divisions are made only then.
  const double dx_m = static_cast<double>(to_ne.x()) - static_cast<double>(from_ne.x());
  const double dy_m = static_cast<double>(to_ne.y()) - static_cast<double>(from_ne.y());
  auto invDx = [&] { return dx != 0.0 && dx_m != 0.0 ? res / dx_m : 0.0; };
  auto invDy = [&] { return dy != 0.0 && dy_m != 0.0 ? res / dy_m : 0.0; };
  bool clipped_start = false, clipped_end = false;
  const double hi_x = static_cast<double>(rows), hi_y = static_cast<double>(cols);
  double sx = ax, sy = ay, ex = bx, ey = by;
  // Both endpoints strictly inside (the common case for a sonar beam): nothing to clip.
  if (!(ax > 0.0 && ax < hi_x && ay > 0.0 && ay < hi_y && bx > 0.0 && bx < hi_x && by > 0.0 &&
        by < hi_y)) {
    const double inv_dx = invDx(), inv_dy = invDy();
    double t0 = 0.0, t1 = 1.0;
    if (!detail::clipSlab(ax, dx, inv_dx, hi_x, t0, t1) ||
        !detail::clipSlab(ay, dy, inv_dy, hi_y, t0, t1)) {
      return detail::statusPlan(TraceStatus::missed_box);
    }
    clipped_start = t0 > 0.0;
    clipped_end = t1 < 1.0;
    if (clipped_start) {
      sx = ax + t0 * dx;
      sy = ay + t0 * dy;
    }
    if (clipped_end) {
      ex = ax + t1 * dx;
      ey = ay + t1 * dy;
    }
  }

  const std::int32_t n = detail::edgeAwareCell(sx, dx, true, rows);
  const std::int32_t e = detail::edgeAwareCell(sy, dy, true, cols);
  std::int32_t n_end = detail::edgeAwareCell(ex, dx, false, rows);
  std::int32_t e_end = detail::edgeAwareCell(ey, dy, false, cols);
  const std::int32_t step_n = dx < 0.0 ? -1 : 1, step_e = dy < 0.0 ? -1 : 1;
  // A degenerate (sub-ulp) segment on an edge can put the end cell "behind" the start cell.
  if ((n_end - n) * step_n < 0) n_end = n;
  if ((e_end - e) * step_e < 0) e_end = e;
  const std::int32_t steps_north = (n_end - n) * step_n;
  const std::int32_t steps = steps_north + (e_end - e) * step_e;
  bool lin_ok = false;
  std::int64_t lin_x0 = 0, lin_q = 0, diff = 0, delta_north = 0, delta_east = 0;
  // Closed form of the crossing order. With u_n, u_e the distances (in cells) from the start
  // point to the first north / east grid line ahead, the number of north steps among the
  // first k is ceil(Z_k) - 1, Z_k = (u_e |dx| + (1 - u_n) |dy| + k |dx|) / (|dx| + |dy|)
  // (the k-th crossing is north iff the n-th north line comes before the (k - n + 1)-th east
  // line; ties go east, as in the stepwise walk). Z_k grows by |dx| / (|dx| + |dy|) <= 1 per
  // step, so the count grows by 0 or 1: a 4-connected chain. In fixed point (2^-48) the
  // error over the longest walk is < 1e-10 cell across the line, far inside the brute-force
  // tolerance. Used only when it starts at 0 north steps and ends at exactly steps_north, so
  // it stays within the start/end cells' rectangle, hence in the box (else: stepwise walk).
  {
    const std::int32_t steps_east = steps - steps_north;
    if (!closed_form) {
      // stepwise walk requested
    } else if (steps_north == 0) {
      lin_ok = true;  // pure east: never north
      lin_x0 = 0;
      lin_q = 0;
    } else if (steps_east == 0) {
      lin_ok = true;  // pure north: north on every step
      lin_x0 = static_cast<std::int64_t>(detail::kLinearOne) - 1;
      lin_q = static_cast<std::int64_t>(detail::kLinearOne);
    } else {
      // Z is homogeneous in (|dx|, |dy|): the metre differences serve as well, and the one
      // division then starts from the inputs instead of waiting for the conversion to cells.
      const double adx = std::fabs(dx_m), ady = std::fabs(dy_m);
      const double u_n = std::fabs(static_cast<double>(n + (step_n > 0 ? 1 : 0)) - ax);
      const double u_e = std::fabs(static_cast<double>(e + (step_e > 0 ? 1 : 0)) - ay);
      const double inv_sum = detail::kLinearOne / (adx + ady);
      const double z0 = (u_e * adx + (1.0 - u_n) * ady) * inv_sum;
      const double q = adx * inv_sum;
      // z0 in [1, 2^48] and q in [0, 2^48] for a consistent plan; anything else (rounding at
      // a corner start, or absurd values) falls back to the stepwise walk.
      if (z0 >= 1.0 && z0 <= detail::kLinearOne && q >= 0.0 && q <= detail::kLinearOne) {
        const std::int64_t x0 = static_cast<std::int64_t>(z0) - 1;
        const std::int64_t qi = static_cast<std::int64_t>(q);
        // steps < 2 * kMaxGridSideCells (2^11) and qi <= 2^48: no overflow.
        const std::int64_t end_north =
            (x0 + static_cast<std::int64_t>(steps) * qi) >> detail::kLinearShift;
        if ((x0 >> detail::kLinearShift) == 0 && end_north == steps_north) {
          lin_ok = true;
          lin_x0 = x0;
          lin_q = qi;
        }
      }
    }
  }
  if (!lin_ok) {
    // The stepwise walk (SegmentWalker): crossing parameters along the original segment
    // (t in [0, 1]); an axis without steps never decides (the walk forces the other axis),
    // so its infinities are harmless.
    const double inv_dx = invDx(), inv_dy = invDy();
    const double tmax_n =
        dx != 0.0 ? (static_cast<double>(n + (step_n > 0 ? 1 : 0)) - ax) * inv_dx : HUGE_VAL;
    const double tmax_e =
        dy != 0.0 ? (static_cast<double>(e + (step_e > 0 ? 1 : 0)) - ay) * inv_dy : HUGE_VAL;
    delta_north = detail::toFixed(dx != 0.0 ? std::fabs(inv_dx) : HUGE_VAL);
    delta_east = detail::toFixed(dy != 0.0 ? std::fabs(inv_dy) : HUGE_VAL);
    diff = detail::toFixed(tmax_n) - detail::toFixed(tmax_e);
  }
  TracePlan p;
  p.status = TraceStatus::ok;
  p.clipped_start = clipped_start;
  p.clipped_end = clipped_end;
  p.lin_ok = lin_ok;
  p.first_index = n * cols + e;
  p.last_index = n_end * cols + e_end;
  p.steps = steps;
  p.steps_north = steps_north;
  p.index_step_north = step_n * cols;
  p.index_step_east = step_e;
  p.first_north = n;
  p.first_east = e;
  p.dir_north = static_cast<std::int8_t>(dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0));
  p.dir_east = static_cast<std::int8_t>(dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0));
  p.ax = ax;
  p.ay = ay;
  p.dx = dx;
  p.dy = dy;
  p.diff = diff;
  p.delta_north = delta_north;
  p.delta_east = delta_east;
  p.lin_x0 = lin_x0;
  p.lin_q = lin_q;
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
  // `scale` multiplies every index and `origin` is added (1, 0: cell indices; sizeof(T) and the
  // array's address: element addresses, so that a visit needs no address arithmetic).
  SegmentWalker(const TracePlan& plan, std::int64_t scale, std::int64_t origin)
      : idx(origin + plan.first_index * scale),
        rem_n(plan.steps_north),
        left(plan.steps),
        diff(plan.diff),
        de_neg(-plan.delta_east),
        dd(plan.delta_north + plan.delta_east),
        ie(plan.index_step_east * scale),
        di((plan.index_step_north - plan.index_step_east) * scale) {}

  __attribute__((always_inline)) void step() {
    // 0 < rem_n < left: both axes have steps left (one unsigned compare; predictable: true
    // until one axis runs out).
    if (static_cast<std::uint32_t>(rem_n - 1) < static_cast<std::uint32_t>(left - 1)) {
      // The crossing order decides. The choice is data-dependent, so it must not be a branch
      // (it would mispredict on every other cell): a sign mask selects the north increment.
      // The east successor does not wait for the mask, so the loop-carried chain is
      // shift -> and -> add (three cycles).
      const std::int64_t m64 = diff >> 63;  // all ones when the north crossing comes first
      const std::int64_t diff_e = diff + de_neg;
      const std::int64_t idx_e = idx + ie;
      diff = diff_e + (dd & m64);
      idx = idx_e + (di & m64);
      rem_n += static_cast<std::int32_t>(m64);  // -1 on a north step
    } else if (rem_n > 0) {  // only north left: forced, whatever rounding says
      idx += ie + di;
      --rem_n;
    } else {  // only east left
      idx += ie;
    }
    --left;
  }

  // Indices are 64-bit so that a byte offset needs no sign extension before addressing.
  std::int64_t idx;
  std::int32_t rem_n, left;       // left: steps still to take, rem_n of them north
  std::int64_t diff;
  const std::int64_t de_neg, dd;  // east: -delta_east; north: +delta_north (= de_neg + dd)
  const std::int64_t ie, di;      // east index step; north minus east index step
};
// The same chain from its closed form (TracePlan::lin_*): the north count after k steps is
// x >> kLinearShift with x advancing by a constant, so there is no decision and no loop-carried
// chain beyond two adds; the cell index is first + k * east_step + north_count * (north_step -
// east_step). Used when plan.lin_ok (then the count ends at steps_north and never leaves the
// start/end rectangle); callers make exactly plan.steps calls.
struct LinearWalker {
  LinearWalker(const TracePlan& plan, std::int64_t scale, std::int64_t origin)
      : idx(origin + plan.first_index * scale),
        base(origin + plan.first_index * scale),
        x(plan.lin_x0),
        q(plan.lin_q),
        ie(plan.index_step_east * scale),
        di((plan.index_step_north - plan.index_step_east) * scale) {}

  __attribute__((always_inline)) void step() {
    x += q;
    base += ie;
    idx = base + (x >> kLinearShift) * di;
  }

  std::int64_t idx, base;  // base: first + k * east step (64-bit: see SegmentWalker)
  std::int64_t x;
  const std::int64_t q;
  const std::int64_t ie, di;
};

// The three runs of walkSegmentSplit over one walker type.
template <typename Walker, typename Before, typename At, typename After>
__attribute__((always_inline)) inline TraceInfo walkRuns(const TracePlan& plan, std::int32_t split,
                                                         std::int64_t scale, std::int64_t origin,
                                                         Before& before,
                                                         At& at, After& after) {
  TraceInfo info;
  info.status = plan.status;
  info.clipped_start = plan.clipped_start;
  info.clipped_end = plan.clipped_end;
  const std::int32_t total = plan.steps + 1;
  Walker w(plan, scale, origin);
  // Cell 0 (no step before it), then each run: step, visit.
  const bool first_ok = split > 0 ? before(w.idx) : at(w.idx);
  if (!first_ok) {
    info.cells = 1;
    info.stopped = true;
    return info;
  }
  // The runs count down; the cells visited when a visitor stops follow from the run's counter,
  // so the loop keeps one counter, not two.
#pragma GCC unroll 2
  for (std::int32_t c = split - 1; c > 0; --c) {  // the rest of [0, split): split - c + 1 cells
    w.step();
    if (!before(w.idx)) {
      info.cells = split - c + 1;
      info.stopped = true;
      return info;
    }
  }
  std::int32_t done = split > 0 ? split : 1;  // cells visited so far
  if (split > 0 && split < total) {
    w.step();
    ++done;
    if (!at(w.idx)) {
      info.cells = done;
      info.stopped = true;
      return info;
    }
  }
  for (std::int32_t c = total - done; c > 0; --c) {  // the rest: total - c + 1 cells at a stop
    w.step();
    if (!after(w.idx)) {
      info.cells = total - c + 1;
      info.stopped = true;
      return info;
    }
  }
  info.cells = total;
  return info;
}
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
  if (plan.status != TraceStatus::ok) {
    TraceInfo info;
    info.status = plan.status;
    info.clipped_start = plan.clipped_start;
    info.clipped_end = plan.clipped_end;
    return info;
  }
  const std::int32_t total = plan.steps + 1;
  if (split < 0 || split > total) split = total;
  // The closed form when the plan proved it valid (nearly always), else the forced walk.
  // Walker positions are 64-bit; here they are cell indices < kMaxGridCells.
  auto b = [&](std::int64_t i) __attribute__((always_inline)) {
    return before(static_cast<std::int32_t>(i));
  };
  auto a = [&](std::int64_t i) __attribute__((always_inline)) {
    return at(static_cast<std::int32_t>(i));
  };
  auto f = [&](std::int64_t i) __attribute__((always_inline)) {
    return after(static_cast<std::int32_t>(i));
  };
  if (plan.lin_ok) return detail::walkRuns<detail::LinearWalker>(plan, split, 1, 0, b, a, f);
  return detail::walkRuns<detail::SegmentWalker>(plan, split, 1, 0, b, a, f);
}

// The same walk over the elements of an array indexed like the grid (`cells`, e.g. the
// Grid's cells): each visitor is `bool f(T& element)`. The walk then advances the element's
// address, so a visit costs no index-to-address arithmetic (the hot loop of the occupancy
// mapper; against a byte offset added to the array's base per cell, see sdd.md "MAP-15").
// `cells` must hold geometry.cellCount() elements; same order, runs and bounds as
// walkSegmentSplit.
template <typename T, typename Before, typename At, typename After>
TraceInfo walkSegmentSplitElements(const TracePlan& plan, std::int32_t split, T* cells,
                                   Before&& before, At&& at, After&& after) {
  if (plan.status != TraceStatus::ok) {
    TraceInfo info;
    info.status = plan.status;
    info.clipped_start = plan.clipped_start;
    info.clipped_end = plan.clipped_end;
    return info;
  }
  const std::int32_t total = plan.steps + 1;
  if (split < 0 || split > total) split = total;
  // The walkers advance the element's address itself (as an integer), so a visit is a plain
  // dereference: no add of the array's base per cell.
  const std::int64_t origin = static_cast<std::int64_t>(reinterpret_cast<std::intptr_t>(cells));
  auto elem = [](std::int64_t address) __attribute__((always_inline)) -> T& {
    return *reinterpret_cast<T*>(static_cast<std::intptr_t>(address));
  };
  auto b = [&](std::int64_t ad) __attribute__((always_inline)) { return before(elem(ad)); };
  auto a = [&](std::int64_t ad) __attribute__((always_inline)) { return at(elem(ad)); };
  auto f = [&](std::int64_t ad) __attribute__((always_inline)) { return after(elem(ad)); };
  constexpr std::int64_t kScale = static_cast<std::int64_t>(sizeof(T));
  if (plan.lin_ok) {
    return detail::walkRuns<detail::LinearWalker>(plan, split, kScale, origin, b, a, f);
  }
  return detail::walkRuns<detail::SegmentWalker>(plan, split, kScale, origin, b, a, f);
}

// Plans and walks with one visitor `bool visit(std::int32_t linear_index)` for every cell.
// Cell coordinates: GridGeometry::coordOf(index).
template <typename Visitor>
TraceInfo traceSegment(const GridGeometry& geo, const Vec2f& from_ne, const Vec2f& to_ne,
                       Visitor&& visit) {
  return walkSegmentSplit(planSegment(geo, from_ne, to_ne), -1, visit, visit, visit);
}

}  // namespace uvp
