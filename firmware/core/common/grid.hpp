// The bounded 2D grid over the exploration box: geometry, cells, labels.
//
// The grid is the shared map every firmware unit reads. Storage is a fixed array of
// config::kMaxGridCells cells inside the object (place the object in static storage); the
// run-time box uses the first cells_north * cells_east of them. configure() refuses a box that
// does not fit, with a reason that names the problem.
//
// Cell coordinates: `north` counts cells from the box's south edge, `east` from its west edge.
// Linear index = north * cells_east + east.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/geometry.hpp"

namespace uvp {

// Paper labels (Vidal et al. 2017, Fig. 3). Values are stable: they are exported in snapshots.
enum class CellLabel : std::uint8_t {
  unseen = 0,    // nothing known
  empty = 1,     // detected at least once, tau <= threshold
  occluded = 2,  // never detected, within reach behind a detection
  occplane = 3,  // occluded and touching an empty cell: the frontier of the unseen surface
  occupied = 4,  // tau > threshold
  viewed = 5,    // occupied and seen by the camera
};
inline constexpr int kCellLabelCount = 6;

// Occupied or viewed: a cell the vehicle must not enter.
inline constexpr bool isObstacle(CellLabel l) {
  return l == CellLabel::occupied || l == CellLabel::viewed;
}

const char* labelName(CellLabel label);

// Cell flags.
inline constexpr std::uint8_t kCellOccluded = 0x01;    // lies behind a detection, within reach
inline constexpr std::uint8_t kCellCameraSeen = 0x02;  // inside a camera footprint at least once

struct Cell {
  std::uint16_t empty_count = 0;     // beams that passed through (saturating)
  std::uint16_t occupied_count = 0;  // beams that ended here (saturating)
  std::uint8_t flags = 0;            // kCellOccluded | kCellCameraSeen
  CellLabel label = CellLabel::unseen;
};

struct CellCoord {
  std::int32_t north = 0;
  std::int32_t east = 0;
  bool operator==(const CellCoord& o) const { return north == o.north && east == o.east; }
  bool operator!=(const CellCoord& o) const { return !(*this == o); }
};

enum class GridConfigError : std::uint8_t {
  ok = 0,
  resolution_not_positive,   // resolution must be finite and > 0
  origin_not_finite,
  size_not_positive,         // both extents must be finite and >= one cell
  exceeds_side_capacity,     // a side is longer than config::kMaxGridSideCells
  exceeds_cell_capacity,     // cells_north * cells_east > config::kMaxGridCells
};
const char* describe(GridConfigError e);

// Geometry of the box: where it is and how it is cut into cells. Pure value type.
struct GridGeometry {
  Vec2f origin_ne{0.0f, 0.0f};  // [m] south-west corner (min north, min east)
  float resolution_m = 1.0f;    // cell edge
  std::int32_t cells_north = 0;
  std::int32_t cells_east = 0;

  // Builds the geometry of a box of size_ne metres; extents are rounded up to whole cells.
  static GridConfigError make(const Vec2f& origin_ne, const Vec2f& size_ne, float resolution_m,
                              GridGeometry& out);

  std::int32_t cellCount() const { return cells_north * cells_east; }
  bool inBounds(const CellCoord& c) const {
    return c.north >= 0 && c.east >= 0 && c.north < cells_north && c.east < cells_east;
  }
  // Inside the box; false for non-finite points: a NaN fails every comparison below and an
  // infinity one of them, so no separate finiteness test (inline: the planner asks it for both
  // ends of every segment integral).
  bool contains(const Vec2f& p_ne) const {
    const float d_north_m = p_ne.x() - origin_ne.x();
    const float d_east_m = p_ne.y() - origin_ne.y();
    return d_north_m >= 0.0f && d_east_m >= 0.0f &&
           d_north_m < static_cast<float>(cells_north) * resolution_m &&
           d_east_m < static_cast<float>(cells_east) * resolution_m;
  }
  // Cell holding p; may be out of bounds (check inBounds). Saturates for wild or NaN input.
  // Inline: every validity check asks it.
  CellCoord cellOf(const Vec2f& p_ne) const {
    const Vec2f d = (p_ne - origin_ne) / resolution_m;
    return CellCoord{floorToCell(d.x()), floorToCell(d.y())};
  }
  // floor() to int32, saturating at +-1e9 cells (NaN to -1e9) so that a wild point cannot
  // overflow. By truncation and one compare, not std::floor (a call or a long sequence on
  // baseline x86-64): |c| <= 1e9, and a float beyond 2^23 is a whole number, so float(t) is
  // exact wherever it is compared.
  static std::int32_t floorToCell(float cells) {
    constexpr float kLimit = 1.0e9f;
    const float c = cells > -kLimit ? (cells < kLimit ? cells : kLimit) : -kLimit;
    const std::int32_t t = static_cast<std::int32_t>(c);
    return t - (static_cast<float>(t) > c ? 1 : 0);
  }
  Vec2f centreOf(const CellCoord& c) const {
    return origin_ne + Vec2f((static_cast<float>(c.north) + 0.5f) * resolution_m,
                             (static_cast<float>(c.east) + 0.5f) * resolution_m);
  }
  std::int32_t indexOf(const CellCoord& c) const { return c.north * cells_east + c.east; }
  CellCoord coordOf(std::int32_t index) const {
    return CellCoord{index / cells_east, index % cells_east};
  }
  Vec2f sizeM() const {
    return Vec2f(static_cast<float>(cells_north) * resolution_m,
                 static_cast<float>(cells_east) * resolution_m);
  }
};

class Grid {
 public:
  // Adopts a geometry (from GridGeometry::make) and clears every cell.
  GridConfigError configure(const GridGeometry& geometry);
  // Clears every cell to unseen, keeps the geometry. O(cells).
  void clear();

  const GridGeometry& geometry() const { return geometry_; }
  bool configured() const { return geometry_.cellCount() > 0; }

  // Unchecked access: callers check inBounds first (every firmware loop is clipped to the box).
  Cell& cell(const CellCoord& c) { return cells_[static_cast<std::size_t>(geometry_.indexOf(c))]; }
  const Cell& cell(const CellCoord& c) const {
    return cells_[static_cast<std::size_t>(geometry_.indexOf(c))];
  }
  Cell& cell(std::int32_t index) { return cells_[static_cast<std::size_t>(index)]; }
  const Cell& cell(std::int32_t index) const { return cells_[static_cast<std::size_t>(index)]; }

  // Label of a cell; out-of-bounds cells read as unseen.
  CellLabel label(const CellCoord& c) const {
    return geometry_.inBounds(c) ? cell(c).label : CellLabel::unseen;
  }

  // Sets a label and, if it changed, bumps the revision. The one way labels change, so that
  // consumers (risk map, object map, viewpoints) can tell when to refresh.
  void setLabel(const CellCoord& c, CellLabel label) {
    Cell& k = cell(c);
    if (k.label != label) {
      k.label = label;
      ++revision_;
    }
  }
  // Incremented on every label change (wraps; compare for inequality only).
  std::uint32_t revision() const { return revision_; }

 private:
  GridGeometry geometry_{};
  std::uint32_t revision_ = 0;
  std::array<Cell, static_cast<std::size_t>(config::kMaxGridCells)> cells_{};
};

}  // namespace uvp
