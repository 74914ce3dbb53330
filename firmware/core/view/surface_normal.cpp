#include "firmware/core/view/surface_normal.hpp"

#include <array>
#include <algorithm>
#include <cmath>

namespace uvp {

namespace {
constexpr std::int32_t kWindowSide = 2 * config::kMaxNormalDepthCells + 1;
constexpr std::int32_t kWindowCells = kWindowSide * kWindowSide;

constexpr std::int32_t kN8[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
constexpr std::int32_t kE8[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr std::int32_t kN4[4] = {-1, 1, 0, 0};
constexpr std::int32_t kE4[4] = {0, 0, -1, 1};

// Water cells are weighted by how often the sonar saw them empty, capped: a cell crossed once by
// a stray beam (a missed echo through a wall not yet confirmed) must not pull the normal the way
// well-observed open water does. Weight = 1 + min(empty_count, cap), so unobserved labels
// (synthetic maps) weigh alike.
constexpr std::int32_t kEvidenceCap = 8;

// A centroid closer than this to the target (in cells) carries no direction.
constexpr float kMinCentroidOffsetCells = 0.2f;
}  // namespace

const char* describe(NormalStatus s) {
  switch (s) {
    case NormalStatus::ok: return "ok";
    case NormalStatus::out_of_bounds: return "target cell outside the grid";
    case NormalStatus::bad_depth: return "normal depth outside 1..kMaxNormalDepthCells";
    case NormalStatus::no_empty_cells: return "no empty cell around the target";
    case NormalStatus::ambiguous: return "empty cells all around the target: no direction";
  }
  return "invalid status";
}

NormalResult estimateSurfaceNormal(const Grid& grid, const CellCoord& target,
                                   std::int32_t depth_cells) {
  NormalResult r;
  const GridGeometry& geo = grid.geometry();
  if (!geo.inBounds(target)) {
    r.status = NormalStatus::out_of_bounds;
    return r;
  }
  if (depth_cells < 1 || depth_cells > config::kMaxNormalDepthCells) {
    r.status = NormalStatus::bad_depth;
    return r;
  }
  // Window-local bookkeeping: offsets (dn, de) in [-depth, depth] map to a slot of the window.
  std::array<bool, kWindowCells> seen{};
  std::array<std::int16_t, kWindowCells> queue_dn{};
  std::array<std::int16_t, kWindowCells> queue_de{};
  const std::int32_t r2 = depth_cells * depth_cells;
  auto slot = [](std::int32_t dn, std::int32_t de) {
    return static_cast<std::size_t>((dn + config::kMaxNormalDepthCells) * kWindowSide +
                                    (de + config::kMaxNormalDepthCells));
  };
  std::int32_t tail = 0;
  auto tryPush = [&](std::int32_t dn, std::int32_t de) {
    if (dn * dn + de * de > r2) return;
    const std::size_t s = slot(dn, de);
    if (seen[s]) return;
    seen[s] = true;
    const CellCoord c{target.north + dn, target.east + de};
    if (!geo.inBounds(c) || grid.cell(c).label != CellLabel::empty) return;
    queue_dn[static_cast<std::size_t>(tail)] = static_cast<std::int16_t>(dn);
    queue_de[static_cast<std::size_t>(tail)] = static_cast<std::int16_t>(de);
    ++tail;
  };
  seen[slot(0, 0)] = true;  // the target itself is never part of the region
  for (int k = 0; k < 8; ++k) tryPush(kN8[k], kE8[k]);
  std::int32_t head = 0;
  std::int32_t sum_dn = 0;
  std::int32_t sum_de = 0;
  std::int32_t sum_w = 0;
  // Bound: each window slot is pushed at most once (marked seen), so tail <= kWindowCells.
  while (head < tail) {
    const std::int32_t dn = queue_dn[static_cast<std::size_t>(head)];
    const std::int32_t de = queue_de[static_cast<std::size_t>(head)];
    ++head;
    const Cell& cell = grid.cell(CellCoord{target.north + dn, target.east + de});
    const std::int32_t w = 1 + std::min<std::int32_t>(cell.empty_count, kEvidenceCap);
    sum_dn += w * dn;
    sum_de += w * de;
    sum_w += w;
    for (int k = 0; k < 4; ++k) tryPush(dn + kN4[k], de + kE4[k]);
  }
  r.empty_cells = tail;
  if (tail == 0) {
    r.status = NormalStatus::no_empty_cells;
    return r;
  }
  const Vec2f mean(static_cast<float>(sum_dn) / static_cast<float>(sum_w),
                   static_cast<float>(sum_de) / static_cast<float>(sum_w));
  const float len = mean.norm();
  if (!(len >= kMinCentroidOffsetCells)) {
    r.status = NormalStatus::ambiguous;
    return r;
  }
  r.normal_ne = mean / len;
  r.status = NormalStatus::ok;
  return r;
}

}  // namespace uvp
