// MAP-10: the camera footprint marks the occupied cells it truly sees (line of sight).
#include <catch2/catch.hpp>

#include <cmath>

#include "firmware/core/map/occupancy_mapper.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/map/map_test_helpers.hpp"

using namespace uvp;

namespace {
Grid g_grid;
OccupancyMapper g_mapper;

OccupancyMapper& freshMapper() {
  REQUIRE(g_grid.configure(uvp::test::squareGeometry(20.0f)) == GridConfigError::ok);
  REQUIRE(g_mapper.configure(uvp::test::defaultMapperParams(), g_grid) == MapperConfigError::ok);
  return g_mapper;
}

// An occupied cell as beams would leave it (counters and label agree).
void makeOccupied(std::int32_t n, std::int32_t e) {
  Cell& k = g_grid.cell(CellCoord{n, e});
  k.occupied_count = 3;
  g_grid.setLabel(CellCoord{n, e}, CellLabel::occupied);
}
void makeEmpty(std::int32_t n, std::int32_t e) {
  Cell& k = g_grid.cell(CellCoord{n, e});
  k.empty_count = 3;
  g_grid.setLabel(CellCoord{n, e}, CellLabel::empty);
}
CellLabel at(std::int32_t n, std::int32_t e) { return g_grid.label(CellCoord{n, e}); }

// Camera at the centre of cell (10, 10), heading north: the right camera looks east.
const Pose2 kPose{Vec2f(5.25f, 5.25f), 0.0f};
}  // namespace

TEST_CASE("MAP-10 the camera sees the front wall, not the wall behind it", "[map][camera][MAP-10]") {
  OccupancyMapper& m = freshMapper();
  for (std::int32_t n = 0; n < 40; ++n) {
    for (std::int32_t e = 11; e < 14; ++e) makeEmpty(n, e);
  }
  for (std::int32_t n = 2; n <= 18; ++n) makeOccupied(n, 14);  // front wall, 2 m east
  for (std::int32_t n = 8; n <= 12; ++n) makeOccupied(n, 17);  // back wall, 3.5 m east
  CameraResult r;
  UVP_REQUIRE_NO_ALLOCATIONS({ r = m.markCameraFootprint(kPose, CameraParams{}); });
  REQUIRE(r.status == CameraStatus::ok);
  // Front wall: the cells within +-30 deg of the axis (lateral <= 2 m * tan 30 = 1.15 m).
  for (std::int32_t n = 8; n <= 12; ++n) CHECK(at(n, 14) == CellLabel::viewed);
  CHECK(at(3, 14) == CellLabel::occupied);   // outside the field of view
  CHECK(at(17, 14) == CellLabel::occupied);
  for (std::int32_t n = 8; n <= 12; ++n) CHECK(at(n, 17) == CellLabel::occupied);  // hidden
  CHECK(r.hidden == 5);
  CHECK(r.visible == r.newly_viewed);
  CHECK(r.visible >= 5);
  CHECK(m.counters().camera_cells_hidden == 5);
  // A second frame marks nothing new.
  const CameraResult again = m.markCameraFootprint(kPose, CameraParams{});
  CHECK(again.newly_viewed == 0);
  CHECK(again.visible == r.visible);
}

TEST_CASE("MAP-10 the back wall is seen once the front wall is gone", "[map][camera][MAP-10]") {
  OccupancyMapper& m = freshMapper();
  for (std::int32_t n = 8; n <= 12; ++n) makeOccupied(n, 17);
  const CameraResult r = m.markCameraFootprint(kPose, CameraParams{});
  CHECK(r.hidden == 0);
  for (std::int32_t n = 8; n <= 12; ++n) CHECK(at(n, 17) == CellLabel::viewed);
}

TEST_CASE("MAP-10 side, range and field of view limit the footprint", "[map][camera][MAP-10]") {
  OccupancyMapper& m = freshMapper();
  makeOccupied(10, 4);   // 3 m west: only the left camera could see it
  makeOccupied(10, 11);  // 0.5 m east: on the min-range edge (centre at 0.5 m: inside)
  makeOccupied(10, 30);  // 10 m east: beyond max range
  makeOccupied(16, 10);  // 3 m north: 90 deg off the right camera's axis
  CameraParams right;
  CameraResult r = m.markCameraFootprint(kPose, right);
  CHECK(at(10, 4) == CellLabel::occupied);
  CHECK(at(10, 11) == CellLabel::viewed);
  CHECK(at(10, 30) == CellLabel::occupied);
  CHECK(at(16, 10) == CellLabel::occupied);
  CHECK(r.visible == 1);
  CameraParams left;
  left.side = CameraSide::left;
  left.min_range_m = 1.0f;
  r = m.markCameraFootprint(kPose, left);
  CHECK(at(10, 4) == CellLabel::viewed);
  CHECK(r.visible == 1);
  CameraParams bad;
  bad.hfov_rad = 0.0f;
  CHECK(m.markCameraFootprint(kPose, bad).status == CameraStatus::camera_invalid);
  CHECK(m.markCameraFootprint(Pose2{Vec2f(std::nanf(""), 0.0f), 0.0f}, right).status ==
        CameraStatus::pose_invalid);
}

TEST_CASE("MAP-10 a wall across the field of view is marked out to the fov edges",
          "[map][camera][MAP-10]") {
  OccupancyMapper& m = freshMapper();
  // A wall running east-west at row 14 (2 m north of the camera); heading west, the right
  // camera looks north at it, and the outer cells are seen at up to 30 deg incidence.
  for (std::int32_t e = 0; e < 40; ++e) makeOccupied(14, e);
  const Pose2 west{Vec2f(5.25f, 5.25f), -0.5f * kPi};
  const CameraResult r = m.markCameraFootprint(west, CameraParams{});
  // +-30 deg at 2.25 m (to the cell centres): lateral <= 1.3 m, i.e. columns 8..12.
  for (std::int32_t e = 8; e <= 12; ++e) CHECK(at(14, e) == CellLabel::viewed);
  CHECK(at(14, 5) == CellLabel::occupied);
  CHECK(r.hidden == 0);
}
