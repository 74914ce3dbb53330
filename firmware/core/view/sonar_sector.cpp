#include "firmware/core/view/sonar_sector.hpp"

#include <array>
#include <cmath>

namespace uvp {

namespace {
constexpr int kBins = 360;            // 1-degree bins of relative bearing, bin b = [b-180, b-179)
constexpr int kMaxOffsetDeg = 180;

int binOf(float rel_bearing_rad) {
  int b = static_cast<int>(std::floor(radToDeg(wrapPi(rel_bearing_rad)))) + 180;
  if (b < 0) b = 0;
  if (b >= kBins) b = kBins - 1;
  return b;
}

float weightOf(CellLabel l, const SectorParams& p) {
  switch (l) {
    case CellLabel::occplane: return p.occplane_weight;
    case CellLabel::unseen: return p.unseen_weight;
    case CellLabel::occluded: return p.occluded_weight;
    default: return 0.0f;
  }
}

bool positiveFinite(float v) { return std::isfinite(v) && v > 0.0f; }
bool nonNegativeFinite(float v) { return std::isfinite(v) && v >= 0.0f; }

// Fills `hist` with the weight of cells within range (and within the focus disc if given).
float accumulate(const Grid& grid, const Pose2& pose, const SectorParams& p, const Vec2f* focus,
                 std::array<float, kBins>& hist) {
  hist.fill(0.0f);
  const GridGeometry& geo = grid.geometry();
  const float r = p.max_range_m;
  const CellCoord lo = geo.cellOf(pose.position_ne - Vec2f(r, r));
  const CellCoord hi = geo.cellOf(pose.position_ne + Vec2f(r, r));
  const std::int32_t n0 = lo.north < 0 ? 0 : lo.north;
  const std::int32_t e0 = lo.east < 0 ? 0 : lo.east;
  const std::int32_t n1 = hi.north >= geo.cells_north ? geo.cells_north - 1 : hi.north;
  const std::int32_t e1 = hi.east >= geo.cells_east ? geo.cells_east - 1 : hi.east;
  const float r2 = r * r;
  const float f2 = p.focus_radius_m * p.focus_radius_m;
  float total = 0.0f;
  // Bound: the clipped bounding square of the range disc.
  for (std::int32_t n = n0; n <= n1; ++n) {
    for (std::int32_t e = e0; e <= e1; ++e) {
      const CellCoord c{n, e};
      const float w = weightOf(grid.cell(c).label, p);
      if (w <= 0.0f) continue;
      const Vec2f centre = geo.centreOf(c);
      const Vec2f d = centre - pose.position_ne;
      const float d2 = d.squaredNorm();
      if (d2 > r2 || d2 < 1e-6f) continue;
      if (focus != nullptr && (centre - *focus).squaredNorm() > f2) continue;
      hist[static_cast<std::size_t>(binOf(headingOf(d) - pose.yaw_rad))] += w;
      total += w;
    }
  }
  return total;
}
}  // namespace

const char* describe(SectorStatus s) {
  switch (s) {
    case SectorStatus::ok: return "ok";
    case SectorStatus::no_work: return "nothing to scan within range: sweep centred on the bow";
    case SectorStatus::bad_input: return "bad input: sweep centred on the bow";
  }
  return "invalid status";
}

SectorChoice chooseSonarSector(const Grid& grid, const Pose2& pose, const SectorParams& p,
                               const Vec2f* focus_ne) {
  SectorChoice out;
  if (!grid.configured() || !isFinite(pose.position_ne) || !std::isfinite(pose.yaw_rad) ||
      !positiveFinite(p.max_range_m) || !positiveFinite(p.sector_rad) || p.sector_rad > kTwoPi ||
      !nonNegativeFinite(p.max_offset_rad) || !nonNegativeFinite(p.occplane_weight) ||
      !nonNegativeFinite(p.unseen_weight) || !nonNegativeFinite(p.occluded_weight) ||
      !nonNegativeFinite(p.focus_radius_m) || (focus_ne != nullptr && !isFinite(*focus_ne))) {
    out.status = SectorStatus::bad_input;
    return out;
  }
  std::array<float, kBins> hist{};
  float total = 0.0f;
  if (focus_ne != nullptr) {
    total = accumulate(grid, pose, p, focus_ne, hist);
    out.focused = total > 0.0f;
  }
  if (total <= 0.0f) total = accumulate(grid, pose, p, nullptr, hist);
  out.total_weight = total;
  if (total <= 0.0f) {
    out.status = SectorStatus::no_work;
    return out;
  }
  int half_deg = static_cast<int>(std::lround(radToDeg(0.5f * p.sector_rad)));
  if (half_deg > 180) half_deg = 180;
  if (half_deg < 1) half_deg = 1;
  int max_off = static_cast<int>(std::floor(radToDeg(p.max_offset_rad) + 1e-3f));
  if (max_off > kMaxOffsetDeg) max_off = kMaxOffsetDeg;
  // Triangular kernel over the sweep: weight 1 on the centre line, 0 at the sweep's edges. A flat
  // window would score every offset that merely contains a small cluster the same, pinning the
  // sweep to the bow; the kernel peaks where the work is centred in the sweep.
  auto score = [&](int offset_deg) {
    float s = 0.0f;
    for (int x = -half_deg + 1; x < half_deg; ++x) {  // bound: < 2 * 180 bins
      const int bin = (((offset_deg + x + 180) % kBins) + kBins) % kBins;
      s += hist[static_cast<std::size_t>(bin)] *
           (1.0f - static_cast<float>(x < 0 ? -x : x) / static_cast<float>(half_deg));
    }
    return s;
  };
  int best = 0;
  float best_score = score(0);
  // Bound: 2 * max_off + 1 <= 361 offsets; order 0, -1, +1, -2, +2 ... so ties favour the bow.
  for (int k = 1; k <= max_off; ++k) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const int o = sign * k;
      const float sc = score(o);
      if (sc > best_score * (1.0f + 1e-5f) + 1e-6f) {
        best = o;
        best_score = sc;
      }
    }
  }
  if (best_score <= 0.0f) {
    // Work in range but outside every reachable sweep (behind the vehicle): lean as far as
    // allowed toward the side holding more of it.
    float left = 0.0f;
    float right = 0.0f;
    for (int b = 0; b < kBins; ++b) {
      if (b < 180) left += hist[static_cast<std::size_t>(b)];
      else right += hist[static_cast<std::size_t>(b)];
    }
    best = right >= left ? max_off : -max_off;
    out.covered = false;
  } else {
    out.covered = true;
  }
  out.status = SectorStatus::ok;
  out.centre_offset_rad = degToRad(static_cast<float>(best));
  out.score = best_score;
  return out;
}

}  // namespace uvp
