#include "firmware/core/plan/risk_map.hpp"

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <limits>

namespace uvp {

namespace {

// Squared distance standing for "no obstacle on this line" in the lower-envelope passes. Large
// enough to dominate any real squared distance ((2 * 1024)^2 ~ 4e6 cells^2), small enough that
// sums stay finite and differences of two such values stay exact-ish (no inf - inf = NaN).
constexpr float kNoObstacleSq = 1.0e12f;
constexpr float kInvSqrt2 = 0.70710678f;
// motionValid checks a circle this much larger than stateValid, so that every point of a
// segment it accepts also passes stateValid despite float rounding in the two formulas.
constexpr float kMotionMarginM = 1.0e-4f;
// Every lower bound is shrunk by this factor so that float rounding (a few ulp) can never lift
// it above the exact sum it bounds: near-ties are then always settled by the exact integral.
constexpr float kBoundShrink = 1.0f - 2.0e-5f;

std::int32_t clampI(std::int32_t v, std::int32_t lo, std::int32_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}
float clampF(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

// 1-D squared distance transform of sampled function f (Felzenszwalb & Huttenlocher 2012):
// d[q] = min_p (q - p)^2 + f[p]. O(n), two bounded loops over the lower envelope of parabolas.
void lowerEnvelope1d(const float* f, float* d, std::int32_t n, std::int32_t* v, float* z) {
  if (n <= 0) return;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::int32_t k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (std::int32_t q = 1; q < n; ++q) {
    const float fq = f[q] + static_cast<float>(q) * static_cast<float>(q);
    float s = 0.0f;
    // Pops parabolas hidden by the new one; k only decreases, so at most n pops in total.
    for (;;) {
      const std::int32_t p = v[k];
      const float fp = f[p] + static_cast<float>(p) * static_cast<float>(p);
      s = (fq - fp) / (2.0f * static_cast<float>(q - p));
      if (k > 0 && s <= z[k]) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (std::int32_t q = 0; q < n; ++q) {
    while (k + 1 < n && z[k + 1] < static_cast<float>(q)) ++k;  // k < n bounds it
    const float dq = static_cast<float>(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

float pointBoxDistSq(const Vec2f& p, const Vec2f& lo, const Vec2f& hi) {
  const float dx = p.x() < lo.x() ? lo.x() - p.x() : (p.x() > hi.x() ? p.x() - hi.x() : 0.0f);
  const float dy = p.y() < lo.y() ? lo.y() - p.y() : (p.y() > hi.y() ? p.y() - hi.y() : 0.0f);
  return dx * dx + dy * dy;
}

float pointSegDistSq(const Vec2f& p, const Vec2f& a, const Vec2f& b) {
  const Vec2f ab = b - a;
  const float len_sq = ab.squaredNorm();
  float t = 0.0f;
  if (len_sq > 0.0f) t = clampF((p - a).dot(ab) / len_sq, 0.0f, 1.0f);
  return (a + t * ab - p).squaredNorm();
}

// Does the closed segment touch the closed box? Liang-Barsky clipping, zero components handled.
bool segmentTouchesBox(const Vec2f& a, const Vec2f& b, const Vec2f& lo, const Vec2f& hi) {
  float t0 = 0.0f;
  float t1 = 1.0f;
  const Vec2f d = b - a;
  for (int axis = 0; axis < 2; ++axis) {
    const float da = d[axis];
    const float pa = a[axis];
    if (da == 0.0f) {
      if (pa < lo[axis] || pa > hi[axis]) return false;
      continue;
    }
    float ta = (lo[axis] - pa) / da;
    float tb = (hi[axis] - pa) / da;
    if (ta > tb) {
      const float tmp = ta;
      ta = tb;
      tb = tmp;
    }
    if (ta > t0) t0 = ta;
    if (tb < t1) t1 = tb;
    if (t0 > t1) return false;
  }
  return true;
}

// Squared distance between a segment and an axis-aligned box (0 when they touch). For two
// disjoint convex polygons the minimum is reached at a vertex of one of them.
float segmentBoxDistSq(const Vec2f& a, const Vec2f& b, const Vec2f& lo, const Vec2f& hi) {
  if (segmentTouchesBox(a, b, lo, hi)) return 0.0f;
  float best = pointBoxDistSq(a, lo, hi);
  const float db = pointBoxDistSq(b, lo, hi);
  if (db < best) best = db;
  const Vec2f corners[4] = {lo, Vec2f(lo.x(), hi.y()), Vec2f(hi.x(), lo.y()), hi};
  for (const Vec2f& c : corners) {
    const float dc = pointSegDistSq(c, a, b);
    if (dc < best) best = dc;
  }
  return best;
}

}  // namespace

const char* describe(RiskMapError e) {
  switch (e) {
    case RiskMapError::ok: return "ok";
    case RiskMapError::grid_not_configured: return "the grid has no geometry (configure it first)";
    case RiskMapError::bad_params:
      return "risk parameters must be finite with 0 <= gain <= 1000, influence > 0, radius >= 0, "
             "0 <= camera weight <= 100, |camera axis| <= pi, camera range > 0";
  }
  return "invalid error code";
}

RiskMapError RiskMap::setParams(const RiskParams& p) {
  if (!std::isfinite(p.risk_gain) || !std::isfinite(p.influence_m) ||
      !std::isfinite(p.vehicle_radius_m) || p.risk_gain < 0.0f ||
      p.risk_gain > RiskParams::kMaxRiskGain || p.influence_m <= 0.0f ||
      p.vehicle_radius_m < 0.0f) {
    return RiskMapError::bad_params;
  }
  if (!std::isfinite(p.camera_weight) || !std::isfinite(p.camera_axis_rad) ||
      !std::isfinite(p.camera_range_m) || p.camera_weight < 0.0f ||
      p.camera_weight > RiskParams::kMaxCameraWeight || std::fabs(p.camera_axis_rad) > kPi ||
      p.camera_range_m <= 0.0f) {
    return RiskMapError::bad_params;
  }
  params_ = p;
  inv_influence_ = 1.0f / p.influence_m;
  if (ready_) rebuildRiskFloor();
  return RiskMapError::ok;
}

void RiskMap::rebuildRiskFloor() {
  const SampleKernel k = sampleKernel();
  const std::int32_t floor_stride = k.cols + 1;
  // Bound: (rows + 1) (cols + 1) <= kRiskFloorSlots (rows, cols <= kMaxGridSideCells).
  for (std::int32_t si = -1; si < k.rows; ++si) {
    const std::int32_t i = si < 0 ? 0 : si, i1 = std::min(i + 1, k.rows - 1);
    for (std::int32_t sj = -1; sj < k.cols; ++sj) {
      const std::int32_t j = sj < 0 ? 0 : sj, j1 = std::min(j + 1, k.cols - 1);
      const float d_max = std::max(std::max(dist_m_[static_cast<std::size_t>(i * k.cols + j)],
                                            dist_m_[static_cast<std::size_t>(i * k.cols + j1)]),
                                   std::max(dist_m_[static_cast<std::size_t>(i1 * k.cols + j)],
                                            dist_m_[static_cast<std::size_t>(i1 * k.cols + j1)]));
      const float d = d_max - k.half_cell_m;
      const float risk = k.riskFromClearance(d > 0.0f ? d : 0.0f);
      // Rounded down, and 1e-3 of a step lower still, so that float rounding of the product can
      // never lift the stored floor above the risk.
      const float q = std::floor(risk * kRiskFloorScale - 1.0e-3f);
      risk_floor_[static_cast<std::size_t>((si + 1) * floor_stride + (sj + 1))] =
          static_cast<std::uint8_t>(q > 0.0f ? q : 0.0f);
    }
  }
  const std::uint8_t* const f = risk_floor_.data();
  auto floorOf = [&](std::int32_t i, std::int32_t j) { return f[(i + 1) * floor_stride + j + 1]; };
  const std::int32_t stride = k.cols + 2;
  // Bound: (rows + 2) (cols + 2) <= kCoarseFloorSlots (rows, cols <= kMaxGridSideCells).
  for (std::int32_t a = -2; a < k.rows; ++a) {
    const std::int32_t i0 = clampI(a, 0, k.rows - 1), i1 = clampI(a + 1, 0, k.rows - 1);
    for (std::int32_t b = -2; b < k.cols; ++b) {
      const std::int32_t j0 = clampI(b, 0, k.cols - 1), j1 = clampI(b + 1, 0, k.cols - 1);
      risk_floor_min2_[static_cast<std::size_t>((a + 2) * stride + (b + 2))] =
          std::min(std::min(floorOf(i0, j0), floorOf(i0, j1)),
                   std::min(floorOf(i1, j0), floorOf(i1, j1)));
    }
  }
}

RiskMapError RiskMap::refresh(const Grid& grid) {
  if (!grid.configured()) return RiskMapError::grid_not_configured;
  geometry_ = grid.geometry();
  inv_res_ = 1.0f / geometry_.resolution_m;
  const std::int32_t rows = geometry_.cells_north;
  const std::int32_t cols = geometry_.cells_east;
  const std::int32_t n = geometry_.cellCount();
  bool any_obstacle = false;
  for (std::int32_t i = 0; i < n; ++i) {
    const bool obstacle = isObstacle(grid.cell(i).label);
    obstacle_[static_cast<std::size_t>(i)] = obstacle ? 1u : 0u;
    any_obstacle = any_obstacle || obstacle;
  }
  if (!any_obstacle) {
    for (std::int32_t i = 0; i < n; ++i) dist_m_[static_cast<std::size_t>(i)] = kFarM;
  } else {
    // Pass 1, along each row (east): squared distance to the nearest obstacle in the same row.
    for (std::int32_t r = 0; r < rows; ++r) {
      for (std::int32_t c = 0; c < cols; ++c) {
        line_f_[static_cast<std::size_t>(c)] =
            obstacle_[static_cast<std::size_t>(r * cols + c)] != 0 ? 0.0f : kNoObstacleSq;
      }
      lowerEnvelope1d(line_f_.data(), line_d_.data(), cols, env_v_.data(), env_z_.data());
      for (std::int32_t c = 0; c < cols; ++c) {
        dist_m_[static_cast<std::size_t>(r * cols + c)] = line_d_[static_cast<std::size_t>(c)];
      }
    }
    // Pass 2, along each column (north) over pass 1's result: exact squared Euclidean distance.
    const float res = geometry_.resolution_m;
    for (std::int32_t c = 0; c < cols; ++c) {
      for (std::int32_t r = 0; r < rows; ++r) {
        line_f_[static_cast<std::size_t>(r)] = dist_m_[static_cast<std::size_t>(r * cols + c)];
      }
      lowerEnvelope1d(line_f_.data(), line_d_.data(), rows, env_v_.data(), env_z_.data());
      for (std::int32_t r = 0; r < rows; ++r) {
        const float d_sq = line_d_[static_cast<std::size_t>(r)];
        dist_m_[static_cast<std::size_t>(r * cols + c)] =
            d_sq >= 0.5f * kNoObstacleSq ? kFarM : std::sqrt(d_sq) * res;
      }
    }
  }
  rebuildRiskFloor();
  grid_revision_ = grid.revision();
  have_grid_revision_ = true;
  ready_ = true;
  ++revision_;
  return RiskMapError::ok;
}

RiskMapError RiskMap::refreshIfChanged(const Grid& grid, bool& refreshed) {
  refreshed = false;
  if (!grid.configured()) return RiskMapError::grid_not_configured;
  if (ready_ && have_grid_revision_ && grid.revision() == grid_revision_) return RiskMapError::ok;
  const RiskMapError e = refresh(grid);
  refreshed = (e == RiskMapError::ok);
  return e;
}

template <typename Admit>
bool RiskMap::flood(const Vec2f& from_ne, std::uint8_t bit, Admit&& admit) {
  const CellCoord from = geometry_.cellOf(from_ne);
  if (!geometry_.inBounds(from)) return false;
  const std::int32_t rows = geometry_.cells_north;
  const std::int32_t cols = geometry_.cells_east;
  const std::int32_t n = geometry_.cellCount();
  auto admitted = [&](std::int32_t r, std::int32_t c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && admit(r * cols + c);
  };
  // The seed: the vehicle's cell, or when that is not admitted (the vehicle, or its drifting
  // estimate, is close to a wall) the nearest admitted cell within kReachSeedSearchCells
  // (square rings, nearest first). None: unknown, nothing is declared unreachable.
  CellCoord seed = from;
  bool found = admitted(from.north, from.east);
  for (std::int32_t ring = 1; ring <= kReachSeedSearchCells && !found; ++ring) {
    float best = INFINITY;
    for (std::int32_t dr = -ring; dr <= ring; ++dr) {
      for (std::int32_t dc = -ring; dc <= ring; ++dc) {
        if (std::max(std::abs(dr), std::abs(dc)) != ring) continue;  // the ring only
        if (!admitted(from.north + dr, from.east + dc)) continue;
        const float d2 = static_cast<float>(dr * dr + dc * dc);
        if (d2 < best) {
          best = d2;
          seed = CellCoord{from.north + dr, from.east + dc};
          found = true;
        }
      }
    }
  }
  if (!found) return false;
  const std::uint8_t keep = static_cast<std::uint8_t>(~bit);
  for (std::int32_t i = 0; i < n; ++i) {
    reached_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(reached_[static_cast<std::size_t>(i)] & keep);
  }
  std::int32_t head = 0, tail = 0;
  const std::int32_t seed_index = geometry_.indexOf(seed);
  reached_[static_cast<std::size_t>(seed_index)] |= bit;
  flood_queue_[static_cast<std::size_t>(tail++)] = seed_index;
  // Bound: each cell is queued at most once (marked when queued), so head < tail <= n.
  while (head < tail) {
    const std::int32_t i = flood_queue_[static_cast<std::size_t>(head++)];
    const std::int32_t r = i / cols, c = i % cols;
    const std::int32_t neighbours[4] = {r > 0 ? i - cols : -1, r + 1 < rows ? i + cols : -1,
                                        c > 0 ? i - 1 : -1, c + 1 < cols ? i + 1 : -1};
    for (const std::int32_t j : neighbours) {
      if (j < 0 || (reached_[static_cast<std::size_t>(j)] & bit) != 0u) continue;
      if (!admit(j)) continue;
      reached_[static_cast<std::size_t>(j)] |= bit;
      flood_queue_[static_cast<std::size_t>(tail++)] = j;
    }
  }
  return true;
}

bool RiskMap::computeReachable(const Vec2f& from_ne) {
  if (!ready_ || !isFinite(from_ne)) return false;
  reach_revision_ = revision_ - 1u;  // unknown until this computation succeeds
  const float passable_m = params_.vehicle_radius_m;
  auto passable = [&](std::int32_t i) { return dist_m_[static_cast<std::size_t>(i)] > passable_m; };
  if (!flood(from_ne, kReachedAny, passable)) return false;
  reach_revision_ = revision_;
  return true;
}

bool RiskMap::computeWaterReachable(const Vec2f& from_ne, const Grid& grid) {
  if (!ready_ || !isFinite(from_ne)) return false;
  water_reach_revision_ = revision_ - 1u;  // unknown until this computation succeeds
  const GridGeometry& g = grid.geometry();
  if (!grid.configured() || g.cells_north != geometry_.cells_north ||
      g.cells_east != geometry_.cells_east) {
    return false;
  }
  const float passable_m = params_.vehicle_radius_m;
  auto water = [&](std::int32_t i) {
    return dist_m_[static_cast<std::size_t>(i)] > passable_m && grid.cell(i).label == CellLabel::empty;
  };
  if (!flood(from_ne, kReachedWater, water)) return false;
  water_reach_revision_ = revision_;
  return true;
}

bool RiskMap::reachedAt(const Vec2f& p_ne, bool known, std::uint8_t bit) const {
  if (!known) return true;
  if (!isFinite(p_ne)) return false;
  const CellCoord c = geometry_.cellOf(p_ne);
  return geometry_.inBounds(c) && (reached_[static_cast<std::size_t>(geometry_.indexOf(c))] & bit) != 0u;
}

bool RiskMap::waterReachable(const Vec2f& p_ne) const {
  return reachedAt(p_ne, waterReachableKnown(), kReachedWater);
}

bool RiskMap::reachable(const Vec2f& p_ne) const { return reachedAt(p_ne, reachableKnown(), kReachedAny); }

__attribute__((always_inline)) inline RiskMap::SampleKernel::Square RiskMap::SampleKernel::square(
    float north_m, float east_m) const {
  // The inner loop of every cost integral: multiplications by the stored inverse, floor by
  // truncation, min/max rather than if/else (no data-dependent branch). Every caller passes a
  // point of the box (clearanceM tests it; the samples of a segment with both ends in the box
  // are in it up to float rounding), so u lies in [-1/2 - eps, rows - 1/2 + eps]: (int)(u + 1) - 1
  // is floor(u), clamped into the rows below; the fraction is then below 1 and is clamped at 0
  // only for the half cell below the first centre.
  const float u = (north_m - origin_north_m) * inv_res - 0.5f;
  const float w = (east_m - origin_east_m) * inv_res - 0.5f;
  Square sq;
  sq.i0 = std::min(std::max(static_cast<std::int32_t>(u + 1.0f) - 1, 0), rows - 1);
  sq.j0 = std::min(std::max(static_cast<std::int32_t>(w + 1.0f) - 1, 0), cols - 1);
  sq.fu = std::max(u - static_cast<float>(sq.i0), 0.0f);
  sq.fw = std::max(w - static_cast<float>(sq.j0), 0.0f);
  return sq;
}

__attribute__((always_inline)) inline std::int32_t RiskMap::SampleKernel::squareSlot(
    float north_m, float east_m, std::int32_t stride) const {
  const float u = (north_m - origin_north_m) * inv_res - 0.5f;
  const float w = (east_m - origin_east_m) * inv_res - 0.5f;
  return static_cast<std::int32_t>(u + 1.0f) * stride + static_cast<std::int32_t>(w + 1.0f);
}

__attribute__((always_inline)) inline RiskMap::SampleKernel::V4i RiskMap::SampleKernel::squareSlots4(
    V4f north_m, V4f east_m, std::int32_t stride) const {
  const V4f u = (north_m - origin_north_m) * inv_res - 0.5f;
  const V4f w = (east_m - origin_east_m) * inv_res - 0.5f;
  return __builtin_convertvector(u + 1.0f, V4i) * stride + __builtin_convertvector(w + 1.0f, V4i);
}

__attribute__((always_inline)) inline RiskMap::SampleKernel::Points4 RiskMap::SampleKernel::samplePoints4(
    std::int32_t first, std::int32_t stride, float inv_n, float a_north_m, float a_east_m,
    float ab_north_m, float ab_east_m) {
  // (first + 1/2) + lane * stride is exact (sample counts << 2^22), so each lane equals the
  // scalar computation (j + 1/2) * inv_n of its sample.
  const V4f lane = {0.0f, 1.0f, 2.0f, 3.0f};
  const V4f t = ((static_cast<float>(first) + 0.5f) + lane * static_cast<float>(stride)) * inv_n;
  return Points4{a_north_m + t * ab_north_m, a_east_m + t * ab_east_m};
}

__attribute__((always_inline)) inline float RiskMap::SampleKernel::centreDistM(const Square& sq) const {
  const std::int32_t i1 = std::min(sq.i0 + 1, rows - 1);
  const std::int32_t j1 = std::min(sq.j0 + 1, cols - 1);
  const float* const row0 = dist_m + static_cast<std::ptrdiff_t>(sq.i0) * cols;
  const float* const row1 = dist_m + static_cast<std::ptrdiff_t>(i1) * cols;
  const float a = row0[sq.j0] + (row0[j1] - row0[sq.j0]) * sq.fw;
  const float b = row1[sq.j0] + (row1[j1] - row1[sq.j0]) * sq.fw;
  return a + (b - a) * sq.fu;
}

float RiskMap::clearanceM(const Vec2f& p_ne) const {
  if (!ready_ || !geometry_.contains(p_ne)) return 0.0f;
  return sampleKernel().clearanceM(p_ne.x(), p_ne.y());
}

float RiskMap::riskFromClearance(float clearance_m) const {
  return sampleKernel().riskFromClearance(clearance_m);
}

namespace {
// Antiderivative of the risk as a function of clearance u: G(b) - G(a) = integral_a^b risk(u) du.
// G(u) = u up to the radius (risk 1), then r + (influence / 3) (1 - x^3) with x = 1 - gap /
// influence clamped to [0, 1] (constant once the risk is 0). The bounds need four values at a
// time; written on four lanes, every select is a lane mask (GCC turned the scalar ?: and even
// std::min / std::max into branches, which mispredict as the clearances vary).
typedef float V4f __attribute__((vector_size(16)));  // as SampleKernel::V4f
inline V4f riskAntiderivative4(V4f u, float radius_m, float influence_m, float inv_influence) {
  const V4f zero = {0.0f, 0.0f, 0.0f, 0.0f}, one = {1.0f, 1.0f, 1.0f, 1.0f};
  V4f x = 1.0f - (u - radius_m) * inv_influence;
  x = x < zero ? zero : x;
  x = x > one ? one : x;
  const V4f beyond = radius_m + (influence_m * (1.0f / 3.0f)) * (1.0f - x * x * x);
  return u <= radius_m ? u : beyond;
}
}  // namespace

float RiskMap::segmentCostLowerBound(float ca, float cb, float len) const {
  if (!(len > 0.0f)) return 0.0f;
  const float half = 0.5f * len;
  // segmentCost samples at s_i = (i + 1/2) h from an end, h <= res / 2. With risk(s) >= g(s) =
  // risk(c + sqrt2 s) decreasing, sum_i g(s_i) h >= integral of g from h/2 on, and h/2 <= res/4.
  const float s0 = 0.25f * geometry_.resolution_m < half ? 0.25f * geometry_.resolution_m : half;
  const float r = params_.vehicle_radius_m;
  const float infl = params_.influence_m;
  const float inv_infl = inv_influence_;
  // integral_{s0}^{half} risk(c + sqrt2 s) ds = (G(c + sqrt2 half) - G(c + sqrt2 s0)) / sqrt2.
  const V4f u = {ca + kSqrt2 * half, ca + kSqrt2 * s0, cb + kSqrt2 * half, cb + kSqrt2 * s0};
  const V4f g = riskAntiderivative4(u, r, infl, inv_infl);
  const float ia = (g[0] - g[1]) * kInvSqrt2;
  const float ib = (g[2] - g[3]) * kInvSqrt2;
  const float risk_part = ia + ib;
  // 0.99: float rounding of the two computations.
  return kBoundShrink * (len + params_.risk_gain * (risk_part > 0.0f ? 0.99f * risk_part : 0.0f));
}

void RiskMap::segmentCostLowerBounds4(const float* ca_in, float cb, const float* len_in,
                                      float* bound_out) const {
  // segmentCostLowerBound lane by lane: lanes are segments here, where the scalar form puts its
  // four antiderivative arguments in the lanes; each operation is the scalar one's.
  V4f ca, len;
  __builtin_memcpy(&ca, ca_in, sizeof ca);
  __builtin_memcpy(&len, len_in, sizeof len);
  const V4f zero = {0.0f, 0.0f, 0.0f, 0.0f};
  const V4f half = 0.5f * len;
  const float quarter_cell = 0.25f * geometry_.resolution_m;
  const V4f quarter = {quarter_cell, quarter_cell, quarter_cell, quarter_cell};
  const V4f s0 = quarter < half ? quarter : half;
  const float r = params_.vehicle_radius_m;
  const float infl = params_.influence_m;
  const float inv_infl = inv_influence_;
  const V4f g_a_half = riskAntiderivative4(ca + kSqrt2 * half, r, infl, inv_infl);
  const V4f g_a_s0 = riskAntiderivative4(ca + kSqrt2 * s0, r, infl, inv_infl);
  const V4f g_b_half = riskAntiderivative4(cb + kSqrt2 * half, r, infl, inv_infl);
  const V4f g_b_s0 = riskAntiderivative4(cb + kSqrt2 * s0, r, infl, inv_infl);
  const V4f ia = (g_a_half - g_a_s0) * kInvSqrt2;
  const V4f ib = (g_b_half - g_b_s0) * kInvSqrt2;
  const V4f risk_part = ia + ib;
  const V4f risk_term = risk_part > zero ? 0.99f * risk_part : zero;
  const V4f bound = kBoundShrink * (len + params_.risk_gain * risk_term);
  const V4f out = len > zero ? bound : zero;
  __builtin_memcpy(bound_out, &out, sizeof out);
}

float RiskMap::risk(const Vec2f& p_ne) const {
  if (!ready_ || !geometry_.contains(p_ne)) return 1.0f;
  return riskFromClearance(clearanceM(p_ne));
}

bool RiskMap::circleHitsObstacle(const Vec2f& p, float radius_m) const {
  const float res = geometry_.resolution_m;
  const CellCoord lo = geometry_.cellOf(p - Vec2f(radius_m, radius_m));
  const CellCoord hi = geometry_.cellOf(p + Vec2f(radius_m, radius_m));
  const std::int32_t n0 = clampI(lo.north, 0, geometry_.cells_north - 1);
  const std::int32_t n1 = clampI(hi.north, 0, geometry_.cells_north - 1);
  const std::int32_t e0 = clampI(lo.east, 0, geometry_.cells_east - 1);
  const std::int32_t e1 = clampI(hi.east, 0, geometry_.cells_east - 1);
  const float r_sq = radius_m * radius_m;
  for (std::int32_t i = n0; i <= n1; ++i) {
    for (std::int32_t j = e0; j <= e1; ++j) {
      if (obstacle_[static_cast<std::size_t>(i * geometry_.cells_east + j)] == 0) continue;
      const Vec2f cell_lo = geometry_.origin_ne + Vec2f(static_cast<float>(i) * res,
                                                        static_cast<float>(j) * res);
      if (pointBoxDistSq(p, cell_lo, cell_lo + Vec2f(res, res)) <= r_sq) return true;
    }
  }
  return false;
}

bool RiskMap::capsuleHitsObstacle(const Vec2f& a, const Vec2f& b, float radius_m) const {
  const float res = geometry_.resolution_m;
  const Vec2f pmin = a.cwiseMin(b) - Vec2f(radius_m, radius_m);
  const Vec2f pmax = a.cwiseMax(b) + Vec2f(radius_m, radius_m);
  const CellCoord lo = geometry_.cellOf(pmin);
  const CellCoord hi = geometry_.cellOf(pmax);
  const std::int32_t n0 = clampI(lo.north, 0, geometry_.cells_north - 1);
  const std::int32_t n1 = clampI(hi.north, 0, geometry_.cells_north - 1);
  const std::int32_t e0 = clampI(lo.east, 0, geometry_.cells_east - 1);
  const std::int32_t e1 = clampI(hi.east, 0, geometry_.cells_east - 1);
  const float r_sq = radius_m * radius_m;
  for (std::int32_t i = n0; i <= n1; ++i) {
    for (std::int32_t j = e0; j <= e1; ++j) {
      if (obstacle_[static_cast<std::size_t>(i * geometry_.cells_east + j)] == 0) continue;
      const Vec2f cell_lo = geometry_.origin_ne + Vec2f(static_cast<float>(i) * res,
                                                        static_cast<float>(j) * res);
      if (segmentBoxDistSq(a, b, cell_lo, cell_lo + Vec2f(res, res)) <= r_sq) return true;
    }
  }
  return false;
}

bool RiskMap::stateValid(const Vec2f& p_ne) const {
  if (!ready_ || !geometry_.contains(p_ne)) return false;
  const float res = geometry_.resolution_m;
  const float r = params_.vehicle_radius_m;
  const CellCoord c = geometry_.cellOf(p_ne);
  const CellCoord cc{clampI(c.north, 0, geometry_.cells_north - 1),
                     clampI(c.east, 0, geometry_.cells_east - 1)};
  const float d = centreDistM(cc);
  if (d >= kFarM) return true;
  // dist(p, nearest square) lies in [d - res*sqrt2, d + res*(sqrt2 - 1)/2] (sdd.md, PLAN-03).
  if (d - res * kSqrt2 > r) return true;
  if (d + 0.5f * res * (kSqrt2 - 1.0f) < r) return false;
  return !circleHitsObstacle(p_ne, r);
}

bool RiskMap::motionValid(const Vec2f& a_ne, const Vec2f& b_ne) const {
  if (!ready_ || !geometry_.contains(a_ne) || !geometry_.contains(b_ne)) return false;
  const float res = geometry_.resolution_m;
  const float r = params_.vehicle_radius_m + kMotionMarginM;
  const Vec2f ab = b_ne - a_ne;
  const float len = ab.norm();
  if (len <= 1.0e-6f) return !circleHitsObstacle(a_ne, r);
  const Vec2f dir = ab / len;
  const float min_advance = 0.25f * res;  // a sphere-tracing step smaller than this: scan exactly
  const float exact_step = 0.5f * res;
  const std::int32_t max_steps = static_cast<std::int32_t>(std::ceil(len / min_advance)) + 2;
  float t = 0.0f;
  for (std::int32_t s = 0; s < max_steps && t < len; ++s) {
    const Vec2f p = a_ne + dir * t;
    const CellCoord c = geometry_.cellOf(p);
    const CellCoord cc{clampI(c.north, 0, geometry_.cells_north - 1),
                       clampI(c.east, 0, geometry_.cells_east - 1)};
    const float d = centreDistM(cc);
    if (d >= kFarM) return true;
    // Every point closer to p than (lower bound - r) has its whole circle clear.
    const float free_m = d - res * kSqrt2 - r;
    if (free_m >= min_advance) {
      t += free_m;
      continue;
    }
    const float t1 = t + exact_step < len ? t + exact_step : len;
    if (capsuleHitsObstacle(p, a_ne + dir * t1, r)) return false;
    t = t1;
  }
  return t >= len;
}

float RiskMap::segmentCost(const Vec2f& a_ne, const Vec2f& b_ne) const {
  if (!isFinite(a_ne) || !isFinite(b_ne)) return std::numeric_limits<float>::infinity();
  if (!ready_) return (b_ne - a_ne).norm() * (1.0f + params_.risk_gain);
  SegmentIntegral s;
  beginSegment(s, a_ne, b_ne, 0.0f, 0.0f);
  // All samples (always completes); the floors of the samples only serve the partial bound, so
  // a whole integral, OMPL's motion cost in uvp-plancheck among them, skips them.
  (void)advanceSamples<false>(s, kMaxCostSamples);
  return segmentValue(s);
}

float RiskMap::cameraExposureCost(const Vec2f& a_ne, const Vec2f& b_ne) const {
  if (!(params_.camera_weight > 0.0f)) return 0.0f;
  const Vec2f ab = b_ne - a_ne;
  const float len = ab.norm();
  if (!(len > 1.0e-4f)) return 0.0f;  // also NaN: no track, no direction, nothing exposed
  if (!std::isfinite(len)) return std::numeric_limits<float>::infinity();
  const float res = geometry_.resolution_m;
  const float axis_rad = headingOf(ab) + params_.camera_axis_rad;
  const Vec2f axis_ne(std::cos(axis_rad), std::sin(axis_rad));
  // Bounds: at most kMaxCostSamples sub-segments, each marched over range / step points.
  // Clamped as a float: a finite but huge length must not overflow the conversion.
  const std::int32_t n = static_cast<std::int32_t>(
      std::min(std::ceil(len / res), static_cast<float>(kMaxCostSamples)));
  const float reach_m = cameraReachM();
  std::int32_t exposed = 0;
  for (std::int32_t k = 0; k < n; ++k) {
    const Vec2f p = a_ne + ab * ((static_cast<float>(k) + 0.5f) / static_cast<float>(n));
    float hit_m = 0.0f;
    CellCoord hit{};
    if (firstObstacleOnAxis(p, axis_ne, reach_m, hit_m, hit)) ++exposed;
  }
  return params_.camera_weight * len * (static_cast<float>(exposed) / static_cast<float>(n));
}

float RiskMap::cameraReachM() const {
  // A ray leaves the box within its diagonal: that also keeps the step count an int32_t for any
  // accepted range.
  return std::min(params_.camera_range_m, geometry_.sizeM().norm() + geometry_.resolution_m);
}

bool RiskMap::firstObstacleOnAxis(const Vec2f& p_ne, const Vec2f& axis_ne, float reach_m,
                                  float& hit_m, CellCoord& hit_cell) const {
  const float res = geometry_.resolution_m;
  const float step_m = 0.5f * res;
  // clearanceM is within one cell of the true distance: beyond range + one cell nothing the
  // axis could meet lies within range, and no obstacle lies nearer than clearance - one cell.
  const float clear_m = clearanceM(p_ne);
  if (clear_m > reach_m + res) return false;
  const std::int32_t steps = static_cast<std::int32_t>(reach_m / step_m);
  const std::int32_t first = std::max<std::int32_t>(1, static_cast<std::int32_t>((clear_m - res) / step_m));
  for (std::int32_t j = first; j <= steps; ++j) {  // bound: range / half a cell
    const CellCoord c = geometry_.cellOf(p_ne + axis_ne * (step_m * static_cast<float>(j)));
    if (!geometry_.inBounds(c)) return false;
    if (obstacleAt(c)) {
      hit_m = step_m * static_cast<float>(j);
      hit_cell = c;
      return true;
    }
  }
  return false;
}

RiskMap::AxisHit RiskMap::cameraAxisHit(const Vec2f& p_ne, float axis_rad, float square_rad,
                                         CellCoord* hit_cell) const {
  if (!ready_ || !isFinite(p_ne) || !std::isfinite(axis_rad) || !std::isfinite(square_rad)) {
    return AxisHit::none;
  }
  const Vec2f axis_ne(std::cos(axis_rad), std::sin(axis_rad));
  float hit_m = 0.0f;
  CellCoord c{};
  if (!firstObstacleOnAxis(p_ne, axis_ne, cameraReachM(), hit_m, c)) return AxisHit::none;
  if (hit_cell != nullptr) *hit_cell = c;
  const Vec2f q = p_ne + axis_ne * std::max(0.0f, hit_m - kWallNormalProbeM);
  const float h = 0.5f * geometry_.resolution_m;
  const Vec2f gradient(clearanceM(q + Vec2f(h, 0.0f)) - clearanceM(q - Vec2f(h, 0.0f)),
                       clearanceM(q + Vec2f(0.0f, h)) - clearanceM(q - Vec2f(0.0f, h)));
  const float g = gradient.norm();
  if (!(g > 1.0e-6f)) return AxisHit::oblique;
  // The gradient points away from the wall, back along the axis when the view is square.
  return -axis_ne.dot(gradient) / g < std::cos(square_rad) ? AxisHit::oblique : AxisHit::square;
}

void RiskMap::beginSegment(SegmentIntegral& s, const Vec2f& a_ne, const Vec2f& b_ne,
                           float clearance_a_m, float clearance_b_m) const {
  Sampling sampling;
  sampling.length_m = (b_ne - a_ne).norm();
  if (sampling.length_m > 0.0f) {
    const float half_cell = 0.5f * geometry_.resolution_m;
    // n = ceil(length / half_cell) clamped to [1, kMaxCostSamples], by truncation and one
    // compare (std::ceil is a call or a long sequence on the baseline x86-64 instruction set).
    // The clamp comes first, so the conversion never overflows (length may be huge, never NaN
    // here). segmentSamplings4 is the same, lane by lane.
    const float max_n = static_cast<float>(kMaxCostSamples);
    const float cells = sampling.length_m / half_cell;
    const float capped = cells < max_n ? cells : max_n;
    std::int32_t n = static_cast<std::int32_t>(capped);  // capped > 0: truncation is floor
    n += static_cast<float>(n) < capped ? 1 : 0;
    n = n < 1 ? 1 : n;
    sampling.n = n;
    sampling.inv_n = 1.0f / static_cast<float>(n);
  }
  beginSegment(s, a_ne, b_ne, clearance_a_m, clearance_b_m, sampling);
}

void RiskMap::segmentSamplings4(const float* length_in, Sampling* out) const {
  typedef std::int32_t V4i __attribute__((vector_size(16)));
  V4f len;
  __builtin_memcpy(&len, length_in, sizeof len);
  const V4f zero = {0.0f, 0.0f, 0.0f, 0.0f}, one = {1.0f, 1.0f, 1.0f, 1.0f};
  const float max_n_f = static_cast<float>(kMaxCostSamples);
  const V4f max_n = {max_n_f, max_n_f, max_n_f, max_n_f};
  const float half_cell = 0.5f * geometry_.resolution_m;
  const V4f cells = len / half_cell;
  // A lane with no length gets any finite count here; it is set to (0, 1) below.
  const V4f capped = cells < max_n ? cells : max_n;
  const V4f safe = len > zero ? capped : one;
  V4i n = __builtin_convertvector(safe, V4i);
  n -= __builtin_convertvector(n, V4f) < safe;  // a true lane is -1: n + 1
  const V4i one_i = {1, 1, 1, 1}, zero_i = {0, 0, 0, 0};
  n = n < one_i ? one_i : n;
  const V4i has_length = len > zero;
  const V4f inv_n = has_length ? 1.0f / __builtin_convertvector(n, V4f) : one;
  n = has_length ? n : zero_i;
  for (int l = 0; l < 4; ++l) {  // unrolled
    out[l].length_m = len[l];
    out[l].n = n[l];
    out[l].inv_n = inv_n[l];
  }
}

void RiskMap::beginSegment(SegmentIntegral& s, const Vec2f& a_ne, const Vec2f& b_ne,
                           float clearance_a_m, float clearance_b_m,
                           const Sampling& sampling) const {
  s.a_ne = a_ne;
  s.ab_ne = b_ne - a_ne;
  s.length_m = sampling.length_m;
  s.n = sampling.n;
  s.inv_n = sampling.inv_n;
  s.risk_sum = 0.0f;
  s.i = 0;
  s.last_clearance_m = clearance_a_m;
  s.end_clearance_m = clearance_b_m;
  s.inside = ready_ && geometry_.contains(a_ne) && geometry_.contains(b_ne);
  s.floor_sum = 0;
  s.floor_i = 0;
  s.floor_before_i = 0;
  s.coarse_sum = 0;
  s.coarse_i = 0;
  s.coarse_group = 0;
}

bool RiskMap::advanceSegment(SegmentIntegral& s, std::int32_t max_samples) const {
  return advanceSamples<true>(s, max_samples);
}

template <bool kTrackFloors>
bool RiskMap::advanceSamples(SegmentIntegral& s, std::int32_t max_samples) const {
  const std::int32_t stop = (s.n - s.i) < max_samples ? s.n : s.i + max_samples;
  if (s.inside) {
    // Both ends in the (convex) box: every sample is, up to float rounding at the edge, which
    // the interpolation clamps. No per-sample box test. The kernel and the running sums are
    // locals so that they stay in registers (a store to a float member could alias the field).
    const SampleKernel k = sampleKernel();
    const float ax = s.a_ne.x(), ay = s.a_ne.y(), abx = s.ab_ne.x(), aby = s.ab_ne.y();
    const float inv_n = s.inv_n;
    const std::uint8_t* const floors = risk_floor_.data();
    float risk_sum = s.risk_sum;
    float last_clearance = s.last_clearance_m;
    std::uint32_t floor_before = s.floor_before_i;
    std::int32_t i = s.i;
    for (; i < stop; ++i) {  // bound: stop <= n <= kMaxCostSamples
      const float t = (static_cast<float>(i) + 0.5f) * inv_n;
      const SampleKernel::Square sq = k.square(ax + t * abx, ay + t * aby);
      last_clearance = k.clearanceM(sq);
      risk_sum += k.riskFromClearance(last_clearance);
      if constexpr (kTrackFloors) floor_before += floors[(sq.i0 + 1) * (k.cols + 1) + sq.j0 + 1];
    }
    if (stop > s.i) {
      s.i = stop;
      s.risk_sum = risk_sum;
      s.last_clearance_m = last_clearance;
      s.floor_before_i = floor_before;
    }
    return s.done();
  }
  for (; s.i < stop; ++s.i) {
    const float t = (static_cast<float>(s.i) + 0.5f) * s.inv_n;
    const Vec2f q = s.a_ne + t * s.ab_ne;
    if (geometry_.contains(q)) {
      const float c = clearanceM(q);
      s.last_clearance_m = c;
      s.risk_sum += riskFromClearance(c);
    } else {
      s.last_clearance_m = 0.0f;
      s.risk_sum += 1.0f;
    }
  }
  return s.done();
}

float RiskMap::segmentValue(const SegmentIntegral& s) const {
  return s.length_m + params_.risk_gain * s.risk_sum * (s.length_m * s.inv_n);
}

float RiskMap::floorSumBound(const SegmentIntegral& s, std::uint32_t floor_sum) const {
  // 0.99 and kBoundShrink as for the other bounds: float rounding of the exact sum.
  // (0.99 / kRiskFloorScale) folded into one constant: a multiplication, not a division.
  const float scale = params_.risk_gain * (s.length_m * s.inv_n) * (0.99f / kRiskFloorScale);
  return kBoundShrink * (s.length_m + scale * static_cast<float>(floor_sum));
}

float RiskMap::segmentFloorBound(SegmentIntegral& s, float stop_above) const {
  if (s.n <= 0 || !s.inside) return kBoundShrink * s.length_m;
  const SampleKernel k = sampleKernel();
  const std::uint8_t* const floors = risk_floor_.data();
  const float ax = s.a_ne.x(), ay = s.a_ne.y(), abx = s.ab_ne.x(), aby = s.ab_ne.y();
  const float inv_n = s.inv_n;
  auto bound = [&](std::uint32_t floor_sum) { return floorSumBound(s, floor_sum); };
  constexpr std::int32_t kChunk = 32;  // samples between early-stop checks
  std::uint32_t floor_sum = s.floor_sum;
  std::int32_t i = s.floor_i;
  // Four samples at a time, then the rest one by one; the sample points and their truncated
  // coordinates t are advanceSegment's (samplePoints4 and square() compute them lane by lane
  // alike), and t addresses the floor with no clamp: both ends of the segment are in the box,
  // so t is in [0, rows] x [0, cols] (see risk_floor_).
  const std::int32_t floor_stride = k.cols + 1;
  while (i < s.n && !(bound(floor_sum) > stop_above)) {  // bound: n <= kMaxCostSamples
    const std::int32_t last = i + kChunk < s.n ? i + kChunk : s.n;
    for (; i + 4 <= last; i += 4) {
      const SampleKernel::Points4 p = SampleKernel::samplePoints4(i, 1, inv_n, ax, ay, abx, aby);
      const SampleKernel::V4i index = k.squareSlots4(p.north_m, p.east_m, floor_stride);
      floor_sum += static_cast<std::uint32_t>(floors[index[0]]) + floors[index[1]] +
                   floors[index[2]] + floors[index[3]];
    }
    for (; i < last; ++i) {
      const float t = (static_cast<float>(i) + 0.5f) * inv_n;
      floor_sum += floors[k.squareSlot(ax + t * abx, ay + t * aby, floor_stride)];
    }
  }
  s.floor_sum = floor_sum;
  s.floor_i = static_cast<std::int16_t>(i);
  return bound(floor_sum);
}

float RiskMap::segmentCoarseFloorBound(SegmentIntegral& s, float stop_above) const {
  if (s.n <= 0 || !s.inside) return kBoundShrink * s.length_m;
  if (s.coarse_group == 0) {
    // The span of a group, (group - 1) h, must stay below one cell with a margin for the float
    // rounding of the sample points (about 1e-5 cell): 3 if 2h fits, else 2 if h fits, else 1
    // (sums of comparisons: a chain of ?: compiled to branches that mispredicted).
    const float h_cells = s.h_m() * inv_res_;
    s.coarse_group = static_cast<std::int8_t>(1 + (h_cells <= 0.999f ? 1 : 0) + (2.0f * h_cells <= 0.999f ? 1 : 0));
  }
  const std::int32_t g = s.coarse_group;
  const std::int32_t n = s.n;
  const SampleKernel k = sampleKernel();
  const std::uint8_t* const mins = risk_floor_min2_.data();
  const float ax = s.a_ne.x(), ay = s.a_ne.y(), abx = s.ab_ne.x(), aby = s.ab_ne.y();
  const float inv_n = s.inv_n;
  // A group's first sample lies in square (t_i - 1, t_j - 1), t = trunc(u + 1) of the point's
  // cell coordinates u, as square() computes it before clamping. Both ends of the segment are
  // in the box, so every sample point is too (up to a rounding far below a cell): u is in
  // [-1/2, rows - 1/2], t in [0, rows], and the block anchored at t - 1 - back, which is in
  // [-2, rows - 1], is stored (rebuildRiskFloor): no clamp. The block is anchored one square
  // back on each axis along which the segment's coordinate falls (its samples move to lower
  // squares there).
  const std::int32_t back_i = abx < 0.0f ? 1 : 0, back_j = aby < 0.0f ? 1 : 0;
  const std::int32_t stride = k.cols + 2;
  const std::int32_t offset = (1 - back_i) * stride + (1 - back_j);  // (t - 1 - back) + 2
  auto bound = [&](std::uint32_t sum) { return floorSumBound(s, sum); };
  // Slots of the blocks of the four groups starting at samples first, first + g, .. + 3g.
  auto fourSlots = [&](std::int32_t first) __attribute__((always_inline)) {
    const SampleKernel::Points4 p = SampleKernel::samplePoints4(first, g, inv_n, ax, ay, abx, aby);
    return k.squareSlots4(p.north_m, p.east_m, stride) + offset;
  };
  // The four whole groups starting at sample first.
  auto fourGroups = [&](std::int32_t first) __attribute__((always_inline)) {
    const SampleKernel::V4i slot = fourSlots(first);
    return static_cast<std::uint32_t>(g) *
           (static_cast<std::uint32_t>(mins[slot[0]]) + mins[slot[1]] + mins[slot[2]] + mins[slot[3]]);
  };
  // The one to four groups left at the end, the last possibly short, in the same four lanes
  // with no loop: lane l holds the group at first + l g, weighted by its samples, clamp(n -
  // first - l g, 0, g); a lane past the end (weight 0) reads lane 0's slot, which is in the
  // table.
  auto lastGroups = [&](std::int32_t first) __attribute__((always_inline)) {
    SampleKernel::V4i slot = fourSlots(first);
    const SampleKernel::V4i lane = {0, 1, 2, 3};
    const SampleKernel::V4i left = (n - first) - lane * g;  // samples from the lane's group on
    const SampleKernel::V4i past_end = left <= 0;           // all ones where there is no group
    const SampleKernel::V4i slot0 = {slot[0], slot[0], slot[0], slot[0]};
    slot = (slot & ~past_end) | (slot0 & past_end);
    const SampleKernel::V4i gv = {g, g, g, g};
    const SampleKernel::V4i above = left > gv;
    const SampleKernel::V4i w = ((left & ~above) | (gv & above)) & ~past_end;  // lane masks
    return static_cast<std::uint32_t>(w[0]) * mins[slot[0]] +
           static_cast<std::uint32_t>(w[1]) * mins[slot[1]] +
           static_cast<std::uint32_t>(w[2]) * mins[slot[2]] +
           static_cast<std::uint32_t>(w[3]) * mins[slot[3]];
  };
  // Groups between early-stop checks: 16 (four times four); a segment's last chunk is its
  // whole quads, then lastGroups once.
  const std::int32_t quad = 4 * g;
  std::uint32_t sum = s.coarse_sum;
  std::int32_t i = s.coarse_i;  // first sample of the next group, on a chunk boundary
  while (i < n && !(bound(sum) > stop_above)) {  // bound: n <= kMaxCostSamples
    const std::int32_t chunk_end = i + 4 * quad;
    for (; i + quad <= n && i < chunk_end; i += quad) sum += fourGroups(i);  // <= 4 quads
    if (i < n && i < chunk_end) {
      sum += lastGroups(i);
      i = n;
    }
  }
  s.coarse_sum = sum;
  s.coarse_i = static_cast<std::int16_t>(i < n ? i : n);
  return bound(sum);
}

float RiskMap::segmentPartialLowerBound(const SegmentIntegral& s) const {
  if (s.done()) return segmentValue(s);
  // Remaining samples j = i..n-1 at (j + 1/2) h from a. Their clearance is at most the last known
  // clearance (previous sample, or a) + sqrt2 * distance, and at most clearance(b) + sqrt2 *
  // distance to b. The first half is bounded from the last known point, the second from b. For
  // samples at distances d0 + m h and a decreasing bound g, sum_m g(d0 + m h) h >= the integral
  // of g from d0 on, where d0 must be the first sample's own distance: h/2 from a or from b,
  // but h from the previous sample (integrating from h/2 there overestimated the sum, found by
  // the PLAN-05 floor test with a steep risk).
  const std::int32_t remaining = s.n - s.i;
  const std::int32_t m1 = (remaining + 1) / 2;
  const std::int32_t m2 = remaining - m1;
  const float h = s.h_m();
  const float r = params_.vehicle_radius_m;
  const float infl = params_.influence_m;
  const float inv_infl = inv_influence_;
  const float d0_last = s.i == 0 ? 0.5f * h : h;
  const float d0_end = 0.5f * h;
  const float c1 = s.last_clearance_m;
  const float c2 = s.end_clearance_m;
  const V4f u = {c1 + kSqrt2 * (d0_last + static_cast<float>(m1) * h), c1 + kSqrt2 * d0_last,
                 c2 + kSqrt2 * (d0_end + static_cast<float>(m2) * h), c2 + kSqrt2 * d0_end};
  const V4f g = riskAntiderivative4(u, r, infl, inv_infl);
  const float i1 = (g[0] - g[1]) * kInvSqrt2;
  const float i2 = m2 > 0 ? (g[2] - g[3]) * kInvSqrt2 : 0.0f;
  float tail = i1 + i2 > 0.0f ? 0.99f * (i1 + i2) : 0.0f;
  if (s.floor_complete()) {
    // The samples not yet integrated have at least their risk floors.
    const float floor_tail = (s.length_m * s.inv_n) * (0.99f / kRiskFloorScale) *
                             static_cast<float>(s.floor_sum - s.floor_before_i);
    if (floor_tail > tail) tail = floor_tail;
  }
  // (length * inv_n) as in segmentValue, so that the prefix term matches it.
  return kBoundShrink * (s.length_m + params_.risk_gain * (s.risk_sum * (s.length_m * s.inv_n) + tail));
}

}  // namespace uvp
