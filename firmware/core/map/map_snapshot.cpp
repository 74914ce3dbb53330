#include "firmware/core/map/map_snapshot.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace uvp {

const char* describe(SnapshotError e) {
  switch (e) {
    case SnapshotError::ok: return "ok";
    case SnapshotError::grid_not_configured: return "grid has no cells";
    case SnapshotError::sink_failed: return "the byte sink refused data; output incomplete";
    case SnapshotError::stem_invalid:
      return "stem must be 1..128 characters without '/', quotes or control characters";
    case SnapshotError::query_invalid: return "query values must be finite";
  }
  return "invalid error code";
}

std::uint8_t occupancyPixel(CellLabel label) {
  switch (label) {
    case CellLabel::occupied:
    case CellLabel::viewed: return kPgmOccupied;
    case CellLabel::empty: return kPgmEmpty;
    case CellLabel::unseen:
    case CellLabel::occluded:
    case CellLabel::occplane: return kPgmUnknown;
  }
  return kPgmUnknown;
}

namespace {

bool writeText(ByteSink& sink, const char* text, int length) {
  if (length < 0) return false;
  return sink.write(reinterpret_cast<const std::uint8_t*>(text), static_cast<std::size_t>(length));
}

bool stemValid(const char* stem) {
  if (stem == nullptr) return false;
  const std::size_t n = strnlen(stem, kMaxSnapshotStem + 1);
  if (n == 0 || n > kMaxSnapshotStem) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char ch = static_cast<unsigned char>(stem[i]);
    if (ch < 0x20 || ch == 0x7f || ch == '/' || ch == '"' || ch == '\'' || ch == '\\') return false;
  }
  return true;
}

// PGM writer shared by both layers: header, then rows north-most first.
template <typename PixelOf>
SnapshotError writePgm(const Grid& grid, ByteSink& sink, PixelOf pixel_of) {
  if (!grid.configured()) return SnapshotError::grid_not_configured;
  const GridGeometry& geo = grid.geometry();
  char header[64];
  const int len = std::snprintf(header, sizeof header, "P5\n%d %d\n255\n",
                                static_cast<int>(geo.cells_east), static_cast<int>(geo.cells_north));
  if (!writeText(sink, header, len)) return SnapshotError::sink_failed;
  std::array<std::uint8_t, static_cast<std::size_t>(config::kMaxGridSideCells)> row{};
  for (std::int32_t n = geo.cells_north - 1; n >= 0; --n) {  // bounded by the side capacity
    for (std::int32_t e = 0; e < geo.cells_east; ++e) {
      row[static_cast<std::size_t>(e)] = pixel_of(grid.cell(CellCoord{n, e}).label);
    }
    if (!sink.write(row.data(), static_cast<std::size_t>(geo.cells_east))) {
      return SnapshotError::sink_failed;
    }
  }
  return SnapshotError::ok;
}

}  // namespace

SnapshotError writeOccupancyPgm(const Grid& grid, ByteSink& sink) {
  return writePgm(grid, sink, [](CellLabel l) { return occupancyPixel(l); });
}

SnapshotError writeLabelPgm(const Grid& grid, ByteSink& sink) {
  return writePgm(grid, sink, [](CellLabel l) { return static_cast<std::uint8_t>(l); });
}

SnapshotError writeMapYaml(const Grid& grid, const char* stem, ByteSink& sink) {
  if (!grid.configured()) return SnapshotError::grid_not_configured;
  if (!stemValid(stem)) return SnapshotError::stem_invalid;
  const GridGeometry& geo = grid.geometry();
  char text[768];
  // %.9g: float values round-trip exactly. map x axis = east, y axis = north.
  const int len = std::snprintf(
      text, sizeof text,
      "image: %s.pgm\nresolution: %.9g\norigin: [%.9g, %.9g, 0.0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\nlabels: %s.labels.pgm\n"
      "frame: ned_box_x_east_y_north\n",
      stem, static_cast<double>(geo.resolution_m), static_cast<double>(geo.origin_ne.y()),
      static_cast<double>(geo.origin_ne.x()), stem);
  if (len < 0 || static_cast<std::size_t>(len) >= sizeof text) return SnapshotError::stem_invalid;
  return writeText(sink, text, len) ? SnapshotError::ok : SnapshotError::sink_failed;
}

SnapshotError writeQueryYaml(const char* stem, const PlanningQuery& q, ByteSink& sink) {
  if (!stemValid(stem)) return SnapshotError::stem_invalid;
  if (!isFinite(q.start_ne) || !isFinite(q.goal_ne) || !std::isfinite(q.vehicle_radius_m) ||
      !std::isfinite(q.risk_gain) || !std::isfinite(q.risk_influence_m) ||
      !std::isfinite(q.camera_weight) || !std::isfinite(q.camera_axis_deg) ||
      !std::isfinite(q.camera_range_m)) {
    return SnapshotError::query_invalid;
  }
  char text[768];
  const int len = std::snprintf(
      text, sizeof text,
      "map: %s.yaml\nstart: [%.9g, %.9g]\ngoal: [%.9g, %.9g]\nvehicle_radius_m: %.9g\n"
      "risk_gain: %.9g\nrisk_influence_m: %.9g\ncamera_weight: %.9g\ncamera_axis_deg: %.9g\n"
      "camera_range_m: %.9g\n",
      stem, static_cast<double>(q.start_ne.x()), static_cast<double>(q.start_ne.y()),
      static_cast<double>(q.goal_ne.x()), static_cast<double>(q.goal_ne.y()),
      static_cast<double>(q.vehicle_radius_m), static_cast<double>(q.risk_gain),
      static_cast<double>(q.risk_influence_m), static_cast<double>(q.camera_weight),
      static_cast<double>(q.camera_axis_deg), static_cast<double>(q.camera_range_m));
  if (len < 0 || static_cast<std::size_t>(len) >= sizeof text) return SnapshotError::stem_invalid;
  return writeText(sink, text, len) ? SnapshotError::ok : SnapshotError::sink_failed;
}

}  // namespace uvp
