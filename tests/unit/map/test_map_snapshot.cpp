// MAP-13: snapshot export (ROS map_server PGM + YAML, label layer, planning query), checked by
// round trip through a memory sink.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/core/map/map_snapshot.hpp"
#include "tests/support/alloc_guard.hpp"

using namespace uvp;

namespace {
Grid g_grid;
std::uint8_t g_buffer[400 * 400 + 256];

struct Pgm {
  int width = 0, height = 0, maxval = 0;
  std::vector<std::uint8_t> pixels;
};

// Minimal binary PGM parser (P5, one whitespace after maxval), as a consumer would read it.
bool parsePgm(const std::uint8_t* data, std::size_t size, Pgm& out) {
  const std::string s(reinterpret_cast<const char*>(data), size);
  std::istringstream in(s);
  std::string magic;
  in >> magic >> out.width >> out.height >> out.maxval;
  if (magic != "P5" || !in) return false;
  in.get();  // the single whitespace byte before the raster
  const std::size_t offset = static_cast<std::size_t>(in.tellg());
  const std::size_t n = static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height);
  if (size - offset != n) return false;
  out.pixels.assign(data + offset, data + size);
  return true;
}

std::string text(const MemoryByteSink& sink) {
  return std::string(reinterpret_cast<const char*>(sink.data()), sink.size());
}
}  // namespace

TEST_CASE("MAP-13 label and occupancy layers round-trip, north row first",
          "[map][snapshot][MAP-13]") {
  GridGeometry geo;
  // 30 cells north x 45 east: a non-square box, so rows and columns cannot be confused.
  REQUIRE(GridGeometry::make(Vec2f(-20.0f, 7.5f), Vec2f(15.0f, 22.5f), 0.5f, geo) ==
          GridConfigError::ok);
  REQUIRE(g_grid.configure(geo) == GridConfigError::ok);
  std::mt19937 rng(5);
  for (std::int32_t i = 0; i < geo.cellCount(); ++i) {
    g_grid.setLabel(geo.coordOf(i), static_cast<CellLabel>(rng() % kCellLabelCount));
  }
  g_grid.setLabel(CellCoord{29, 0}, CellLabel::viewed);  // north-west corner
  g_grid.setLabel(CellCoord{0, 44}, CellLabel::empty);   // south-east corner

  MemoryByteSink sink(g_buffer, sizeof g_buffer);
  SnapshotError err = SnapshotError::ok;
  UVP_REQUIRE_NO_ALLOCATIONS({ err = writeLabelPgm(g_grid, sink); });
  REQUIRE(err == SnapshotError::ok);
  Pgm labels;
  REQUIRE(parsePgm(sink.data(), sink.size(), labels));
  CHECK(labels.width == 45);
  CHECK(labels.height == 30);
  CHECK(labels.maxval == 255);
  CHECK(labels.pixels[0] == static_cast<std::uint8_t>(CellLabel::viewed));  // row 0 = north
  CHECK(labels.pixels[labels.pixels.size() - 1] == static_cast<std::uint8_t>(CellLabel::empty));
  std::int32_t mismatches = 0;
  for (std::int32_t row = 0; row < 30; ++row) {
    for (std::int32_t col = 0; col < 45; ++col) {
      const CellLabel l = g_grid.label(CellCoord{29 - row, col});
      if (labels.pixels[static_cast<std::size_t>(row * 45 + col)] != static_cast<std::uint8_t>(l)) {
        ++mismatches;
      }
    }
  }
  CHECK(mismatches == 0);

  sink.clear();
  UVP_REQUIRE_NO_ALLOCATIONS({ err = writeOccupancyPgm(g_grid, sink); });
  REQUIRE(err == SnapshotError::ok);
  Pgm occ;
  REQUIRE(parsePgm(sink.data(), sink.size(), occ));
  REQUIRE(occ.pixels.size() == labels.pixels.size());
  mismatches = 0;
  for (std::size_t i = 0; i < occ.pixels.size(); ++i) {
    const auto l = static_cast<CellLabel>(labels.pixels[i]);
    const std::uint8_t expected = isObstacle(l) ? 0 : (l == CellLabel::empty ? 254 : 205);
    if (occ.pixels[i] != expected) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("MAP-13 the map and query YAML follow the shared format", "[map][snapshot][MAP-13]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(-20.0f, 7.5f), Vec2f(15.0f, 22.5f), 0.5f, geo) ==
          GridConfigError::ok);
  REQUIRE(g_grid.configure(geo) == GridConfigError::ok);
  MemoryByteSink sink(g_buffer, sizeof g_buffer);
  REQUIRE(writeMapYaml(g_grid, "mission_042", sink) == SnapshotError::ok);
  const std::string y = text(sink);
  CHECK(y.find("image: mission_042.pgm\n") != std::string::npos);
  CHECK(y.find("resolution: 0.5\n") != std::string::npos);
  CHECK(y.find("origin: [7.5, -20, 0.0]\n") != std::string::npos);  // [east, north, 0]
  CHECK(y.find("negate: 0\n") != std::string::npos);
  CHECK(y.find("occupied_thresh: 0.65\n") != std::string::npos);
  CHECK(y.find("free_thresh: 0.196\n") != std::string::npos);
  CHECK(y.find("labels: mission_042.labels.pgm\n") != std::string::npos);
  CHECK(y.find("frame: ned_box_x_east_y_north\n") != std::string::npos);

  sink.clear();
  PlanningQuery q;
  q.start_ne = Vec2f(-15.0f, 10.25f);
  q.goal_ne = Vec2f(-6.5f, 25.0f);
  q.vehicle_radius_m = 0.8f;
  q.risk_gain = 4.0f;
  q.risk_influence_m = 2.5f;
  q.camera_weight = 1.5f;
  q.camera_axis_deg = -90.0f;
  q.camera_range_m = 4.0f;
  REQUIRE(writeQueryYaml("mission_042", q, sink) == SnapshotError::ok);
  const std::string qy = text(sink);
  CHECK(qy.find("map: mission_042.yaml\n") != std::string::npos);
  CHECK(qy.find("start: [-15, 10.25]\n") != std::string::npos);
  CHECK(qy.find("goal: [-6.5, 25]\n") != std::string::npos);
  CHECK(qy.find("vehicle_radius_m: 0.800000012\n") != std::string::npos);  // float, round-trips
  CHECK(qy.find("risk_gain: 4\n") != std::string::npos);
  CHECK(qy.find("risk_influence_m: 2.5\n") != std::string::npos);
  CHECK(qy.find("camera_weight: 1.5\n") != std::string::npos);
  CHECK(qy.find("camera_axis_deg: -90\n") != std::string::npos);
  CHECK(qy.find("camera_range_m: 4\n") != std::string::npos);
}

TEST_CASE("MAP-13 a full sink, a bad stem or an unconfigured grid is reported",
          "[map][snapshot][MAP-13]") {
  static Grid unconfigured;
  std::uint8_t small[64];
  MemoryByteSink tiny(small, sizeof small);
  CHECK(writeLabelPgm(unconfigured, tiny) == SnapshotError::grid_not_configured);
  REQUIRE(g_grid.configure([] {
    GridGeometry geo;
    (void)GridGeometry::make(Vec2f(0, 0), Vec2f(10, 10), 0.5f, geo);
    return geo;
  }()) == GridConfigError::ok);
  CHECK(writeLabelPgm(g_grid, tiny) == SnapshotError::sink_failed);  // 400 px > 64 bytes
  MemoryByteSink sink(g_buffer, sizeof g_buffer);
  CHECK(writeMapYaml(g_grid, "", sink) == SnapshotError::stem_invalid);
  CHECK(writeMapYaml(g_grid, nullptr, sink) == SnapshotError::stem_invalid);
  CHECK(writeMapYaml(g_grid, "dir/name", sink) == SnapshotError::stem_invalid);
  CHECK(writeMapYaml(g_grid, "a\nb", sink) == SnapshotError::stem_invalid);
  const std::string long_stem(200, 'x');
  CHECK(writeMapYaml(g_grid, long_stem.c_str(), sink) == SnapshotError::stem_invalid);
  PlanningQuery q;
  q.goal_ne.x() = std::nanf("");
  CHECK(writeQueryYaml("ok", q, sink) == SnapshotError::query_invalid);
  q = PlanningQuery{};
  q.camera_weight = std::nanf("");
  CHECK(writeQueryYaml("ok", q, sink) == SnapshotError::query_invalid);
  CHECK(sink.size() == 0);
}
