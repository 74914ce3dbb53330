#include "firmware/core/common/grid.hpp"

#include <cmath>

namespace uvp {

const char* labelName(CellLabel label) {
  switch (label) {
    case CellLabel::unseen: return "unseen";
    case CellLabel::empty: return "empty";
    case CellLabel::occluded: return "occluded";
    case CellLabel::occplane: return "occplane";
    case CellLabel::occupied: return "occupied";
    case CellLabel::viewed: return "viewed";
  }
  return "invalid";
}

const char* describe(GridConfigError e) {
  switch (e) {
    case GridConfigError::ok: return "ok";
    case GridConfigError::resolution_not_positive: return "resolution must be finite and > 0";
    case GridConfigError::origin_not_finite: return "origin must be finite";
    case GridConfigError::size_not_positive: return "size must be finite and at least one cell";
    case GridConfigError::exceeds_side_capacity:
      return "a side of the box exceeds the compiled grid side capacity (kMaxGridSideCells)";
    case GridConfigError::exceeds_cell_capacity:
      return "the box has more cells than the compiled grid capacity (kMaxGridCells)";
  }
  return "invalid error code";
}

GridConfigError GridGeometry::make(const Vec2f& origin_ne, const Vec2f& size_ne,
                                   float resolution_m, GridGeometry& out) {
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0f) {
    return GridConfigError::resolution_not_positive;
  }
  if (!isFinite(origin_ne)) return GridConfigError::origin_not_finite;
  if (!isFinite(size_ne) || size_ne.x() < resolution_m || size_ne.y() < resolution_m) {
    return GridConfigError::size_not_positive;
  }
  // Round up, tolerating float noise (40 m / 0.5 m must give exactly 80 cells).
  const double n = std::ceil(static_cast<double>(size_ne.x()) / static_cast<double>(resolution_m) - 1e-4);
  const double e = std::ceil(static_cast<double>(size_ne.y()) / static_cast<double>(resolution_m) - 1e-4);
  if (n > config::kMaxGridSideCells || e > config::kMaxGridSideCells) {
    return GridConfigError::exceeds_side_capacity;
  }
  if (n * e > static_cast<double>(config::kMaxGridCells)) {
    return GridConfigError::exceeds_cell_capacity;
  }
  out.origin_ne = origin_ne;
  out.resolution_m = resolution_m;
  out.cells_north = static_cast<std::int32_t>(n);
  out.cells_east = static_cast<std::int32_t>(e);
  return GridConfigError::ok;
}

GridConfigError Grid::configure(const GridGeometry& geometry) {
  if (geometry.cells_north <= 0 || geometry.cells_east <= 0) {
    return GridConfigError::size_not_positive;
  }
  if (geometry.cells_north > config::kMaxGridSideCells ||
      geometry.cells_east > config::kMaxGridSideCells) {
    return GridConfigError::exceeds_side_capacity;
  }
  if (geometry.cellCount() > config::kMaxGridCells) return GridConfigError::exceeds_cell_capacity;
  geometry_ = geometry;
  clear();
  return GridConfigError::ok;
}

void Grid::clear() {
  const std::int32_t n = geometry_.cellCount();
  for (std::int32_t i = 0; i < n; ++i) cells_[static_cast<std::size_t>(i)] = Cell{};
  ++revision_;
}

}  // namespace uvp
