#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/static_vector.hpp"
#include "tests/support/alloc_guard.hpp"

using uvp::CellCoord;
using uvp::CellLabel;
using uvp::Grid;
using uvp::GridConfigError;
using uvp::GridGeometry;
using uvp::Vec2f;

namespace {
Grid g_grid;  // static storage, as on the vehicle
}

TEST_CASE("geometry of the sample box rounds to whole cells", "[grid]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(-20, -20), Vec2f(40, 40), 0.5f, geo) == GridConfigError::ok);
  REQUIRE(geo.cells_north == 80);
  REQUIRE(geo.cells_east == 80);
  REQUIRE(geo.cellOf(Vec2f(-20, -20)) == CellCoord{0, 0});
  REQUIRE(geo.cellOf(Vec2f(19.99f, 19.99f)) == CellCoord{79, 79});
  REQUIRE(geo.cellOf(Vec2f(0.25f, -0.25f)) == CellCoord{40, 39});
  const Vec2f c = geo.centreOf(CellCoord{40, 39});
  REQUIRE(c.x() == Approx(0.25f));
  REQUIRE(c.y() == Approx(-0.25f));
  REQUIRE(geo.contains(Vec2f(0, 0)));
  REQUIRE_FALSE(geo.contains(Vec2f(20, 0)));
  REQUIRE_FALSE(geo.contains(Vec2f(std::nanf(""), 0)));
}

TEST_CASE("a bad or oversized box is refused with a named reason", "[grid]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(10, 10), 0.0f, geo) ==
          GridConfigError::resolution_not_positive);
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(10, 10), -1.0f, geo) ==
          GridConfigError::resolution_not_positive);
  REQUIRE(GridGeometry::make(Vec2f(std::numeric_limits<float>::infinity(), 0), Vec2f(10, 10),
                             0.5f, geo) == GridConfigError::origin_not_finite);
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(0.1f, 10), 0.5f, geo) ==
          GridConfigError::size_not_positive);
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(1000, 10), 0.5f, geo) ==
          GridConfigError::exceeds_side_capacity);
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(500, 500), 0.5f, geo) ==
          GridConfigError::exceeds_cell_capacity);
  REQUIRE(std::string(uvp::describe(GridConfigError::exceeds_cell_capacity)).find("capacity") !=
          std::string::npos);
}

TEST_CASE("wild points saturate instead of overflowing", "[grid]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(10, 10), 0.5f, geo) == GridConfigError::ok);
  REQUIRE_FALSE(geo.inBounds(geo.cellOf(Vec2f(1e30f, -1e30f))));
  REQUIRE_FALSE(geo.inBounds(geo.cellOf(Vec2f(std::nanf(""), 0))));
}

TEST_CASE("labels change only through setLabel, which bumps the revision", "[grid]") {
  GridGeometry geo;
  REQUIRE(GridGeometry::make(Vec2f(0, 0), Vec2f(10, 10), 0.5f, geo) == GridConfigError::ok);
  REQUIRE(g_grid.configure(geo) == GridConfigError::ok);
  const std::uint32_t r0 = g_grid.revision();
  UVP_REQUIRE_NO_ALLOCATIONS({
    g_grid.setLabel(CellCoord{3, 4}, CellLabel::occupied);
    g_grid.setLabel(CellCoord{3, 4}, CellLabel::occupied);  // no change, no bump
  });
  REQUIRE(g_grid.revision() == r0 + 1);
  REQUIRE(g_grid.label(CellCoord{3, 4}) == CellLabel::occupied);
  REQUIRE(g_grid.label(CellCoord{-1, 4}) == CellLabel::unseen);
  REQUIRE(uvp::isObstacle(CellLabel::viewed));
  REQUIRE_FALSE(uvp::isObstacle(CellLabel::occplane));
}

TEST_CASE("static vector refuses when full and never allocates", "[static_vector]") {
  uvp::StaticVector<int, 3> v;
  UVP_REQUIRE_NO_ALLOCATIONS({
    REQUIRE(v.push_back(1));
    REQUIRE(v.push_back(2));
    REQUIRE(v.push_back(3));
  });
  REQUIRE_FALSE(v.push_back(4));
  REQUIRE(v.size() == 3);
  v.swapRemove(0);
  REQUIRE(v.size() == 2);
  REQUIRE(v[0] == 3);
}
