#include "firmware/core/view/object_map.hpp"

#include <cmath>

namespace uvp {

namespace {
// Cell markers besides real ids (ids are < config::kMaxStructures, far below these).
constexpr std::uint16_t kPending = 0xFFFE;    // in the component being grown
constexpr std::uint16_t kUntracked = 0xFFFD;  // obstacle cell of a component without a slot
static_assert(config::kMaxStructures < kUntracked, "structure ids must not collide with markers");

// Connectivity: every cell of the 5 x 5 neighbourhood, i.e. obstacle cells at most two cells
// apart (one cell of gap) belong to one structure. A sonar map of a wall has one-cell gaps (a
// face cell grazed more than it was hit, a corner seen at a glancing angle); plain 8-connectivity
// would cut one structure into pieces too small to keep (sdd.md, VIEW-01).
constexpr int kNeighbourCount = 24;
constexpr std::int32_t kNeighbourN[kNeighbourCount] = {-2, -2, -2, -2, -2, -1, -1, -1, -1, -1, 0, 0,
                                                       0,  0,  1,  1,  1,  1,  1,  2,  2,  2,  2, 2};
constexpr std::int32_t kNeighbourE[kNeighbourCount] = {-2, -1, 0, 1, 2, -2, -1, 0, 1, 2, -2, -1,
                                                       1,  2,  -2, -1, 0, 1, 2, -2, -1, 0, 1, 2};
}  // namespace

const char* describe(ObjectMapStatus s) {
  switch (s) {
    case ObjectMapStatus::ok: return "ok";
    case ObjectMapStatus::grid_not_configured: return "grid not configured";
    case ObjectMapStatus::bad_min_area: return "minimum structure area must be finite and >= 0";
    case ObjectMapStatus::capacity_reached:
      return "more structures than kMaxStructures: some are not tracked (see stats)";
  }
  return "invalid status";
}

std::uint16_t ObjectMap::structureOf(const CellCoord& c) const {
  if (!geometry_.inBounds(c)) return kNoStructure;
  const std::uint16_t id = ids_[static_cast<std::size_t>(geometry_.indexOf(c))];
  return id < structures_.size() ? id : kNoStructure;
}

const Structure* ObjectMap::find(std::uint16_t id) const {
  return id < structures_.size() ? &structures_[id] : nullptr;
}

std::int32_t ObjectMap::growComponent(const Grid& grid, std::int32_t seed, Structure& s) {
  std::int32_t head = 0;
  std::int32_t tail = 0;
  work_[static_cast<std::size_t>(tail++)] = seed;
  ids_[static_cast<std::size_t>(seed)] = kPending;
  double sum_n = 0.0;  // double: up to 160,000 cell centres are summed
  double sum_e = 0.0;
  const CellCoord first = geometry_.coordOf(seed);
  s.bbox_min = first;
  s.bbox_max = first;
  // Bound: every cell is pushed at most once (it is marked kPending when pushed), so
  // tail <= cellCount and the loop runs at most cellCount times.
  while (head < tail) {
    const std::int32_t index = work_[static_cast<std::size_t>(head++)];
    const CellCoord c = geometry_.coordOf(index);
    if (grid.cell(index).label == CellLabel::viewed) {
      ++s.viewed_cells;
    } else {
      ++s.occupied_cells;
    }
    sum_n += static_cast<double>(c.north);
    sum_e += static_cast<double>(c.east);
    if (c.north < s.bbox_min.north) s.bbox_min.north = c.north;
    if (c.east < s.bbox_min.east) s.bbox_min.east = c.east;
    if (c.north > s.bbox_max.north) s.bbox_max.north = c.north;
    if (c.east > s.bbox_max.east) s.bbox_max.east = c.east;
    for (int k = 0; k < kNeighbourCount; ++k) {
      const CellCoord nb{c.north + kNeighbourN[k], c.east + kNeighbourE[k]};
      if (!geometry_.inBounds(nb)) continue;
      const std::int32_t ni = geometry_.indexOf(nb);
      if (ids_[static_cast<std::size_t>(ni)] != kNoStructure) continue;
      if (!isObstacle(grid.cell(ni).label)) continue;
      ids_[static_cast<std::size_t>(ni)] = kPending;
      work_[static_cast<std::size_t>(tail++)] = ni;
    }
  }
  s.cell_count = tail;
  const double n = static_cast<double>(tail);
  const float res = geometry_.resolution_m;
  s.centroid_ne = geometry_.origin_ne +
                  Vec2f((static_cast<float>(sum_n / n) + 0.5f) * res,
                        (static_cast<float>(sum_e / n) + 0.5f) * res);
  s.area_m2 = static_cast<float>(tail) * res * res;
  s.seed_index = seed;
  return tail;
}

void ObjectMap::untrack(std::uint16_t id, std::int32_t from) {
  const std::int32_t seed = structures_[id].seed_index;
  std::int32_t head = from;
  std::int32_t tail = from;
  work_[static_cast<std::size_t>(tail++)] = seed;
  ids_[static_cast<std::size_t>(seed)] = kUntracked;
  // Bound: the cells of this structure are disjoint from work_[0..from) (the pending
  // component), so tail <= cellCount; each cell is pushed once (marked when pushed).
  while (head < tail) {
    const CellCoord c = geometry_.coordOf(work_[static_cast<std::size_t>(head++)]);
    for (int k = 0; k < kNeighbourCount; ++k) {
      const CellCoord nb{c.north + kNeighbourN[k], c.east + kNeighbourE[k]};
      if (!geometry_.inBounds(nb)) continue;
      const std::int32_t ni = geometry_.indexOf(nb);
      if (ids_[static_cast<std::size_t>(ni)] != id) continue;
      ids_[static_cast<std::size_t>(ni)] = kUntracked;
      work_[static_cast<std::size_t>(tail++)] = ni;
    }
  }
}

ObjectMapStatus ObjectMap::refresh(const Grid& grid, float min_area_m2) {
  structures_.clear();
  stats_ = ObjectMapStats{};
  geometry_ = grid.geometry();
  if (!grid.configured()) {
    geometry_ = GridGeometry{};
    return ObjectMapStatus::grid_not_configured;
  }
  if (!std::isfinite(min_area_m2) || min_area_m2 < 0.0f) {
    geometry_ = GridGeometry{};
    return ObjectMapStatus::bad_min_area;
  }
  const std::int32_t cells = geometry_.cellCount();
  for (std::int32_t i = 0; i < cells; ++i) ids_[static_cast<std::size_t>(i)] = kNoStructure;

  ObjectMapStatus status = ObjectMapStatus::ok;
  for (std::int32_t i = 0; i < cells; ++i) {
    if (ids_[static_cast<std::size_t>(i)] != kNoStructure) continue;
    if (!isObstacle(grid.cell(i).label)) continue;
    Structure s;
    const std::int32_t n = growComponent(grid, i, s);
    ++stats_.components;
    s.ignored = s.area_m2 < min_area_m2;

    std::uint16_t id = kNoStructure;
    if (!structures_.full()) {
      id = static_cast<std::uint16_t>(structures_.size());
      s.id = id;
      (void)structures_.push_back(s);  // cannot fail: checked not full
    } else if (!s.ignored) {
      // Full: displace the smallest ignored structure, if any (a large structure matters more
      // to the mission than an outlier blob found earlier in scan order).
      std::size_t victim = structures_.size();
      for (std::size_t k = 0; k < structures_.size(); ++k) {
        if (!structures_[k].ignored) continue;
        if (victim == structures_.size() || structures_[k].cell_count < structures_[victim].cell_count) {
          victim = k;
        }
      }
      if (victim < structures_.size()) {
        id = static_cast<std::uint16_t>(victim);
        stats_.untracked_cells += static_cast<std::uint32_t>(structures_[victim].cell_count);
        ++stats_.untracked_components;
        ++stats_.evicted_ignored;
        untrack(id, n);
        s.id = id;
        structures_[victim] = s;
      }
    }
    if (id == kNoStructure) {
      ++stats_.untracked_components;
      stats_.untracked_cells += static_cast<std::uint32_t>(n);
    }
    const std::uint16_t mark = id == kNoStructure ? kUntracked : id;
    for (std::int32_t k = 0; k < n; ++k) ids_[static_cast<std::size_t>(work_[static_cast<std::size_t>(k)])] = mark;
    if (stats_.untracked_components > 0) status = ObjectMapStatus::capacity_reached;
  }
  grid_revision_ = grid.revision();
  return status;
}

}  // namespace uvp
