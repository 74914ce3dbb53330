#include <catch2/catch.hpp>

#include <string>

#include "firmware/core/view/object_map.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/unit/view/synthetic_maps.hpp"

using namespace uvp;
using namespace uvp::test;

namespace {
Grid g_grid;
ObjectMap g_objects;
}  // namespace

TEST_CASE("VIEW-O01 separate blocks become separate structures with their statistics",
          "[view][objects][VIEW-O01][VIEW-01]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f, Vec2f(-10.0f, -10.0f)));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 2, 3, 5, 8, CellLabel::occupied);      // 4 x 6 = 24 cells
  paintRect(g_grid, 2, 3, 2, 8, CellLabel::viewed);        // 6 of them viewed
  paintRect(g_grid, 20, 20, 29, 21, CellLabel::occupied);  // 10 x 2 = 20 cells
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  REQUIRE(g_objects.structures().size() == 2);
  const Structure& a = g_objects.structures()[0];  // scan order: the south block first
  CHECK(a.id == 0);
  CHECK(a.cell_count == 24);
  CHECK(a.viewed_cells == 6);
  CHECK(a.occupied_cells == 18);
  CHECK(a.area_m2 == Approx(24 * 0.25f));
  CHECK(a.bbox_min == CellCoord{2, 3});
  CHECK(a.bbox_max == CellCoord{5, 8});
  // Centre of cells 2..5 x 3..8 is cell (3.5, 5.5) -> -10 + 4.0 * 0.5, -10 + 6.0 * 0.5.
  CHECK(a.centroid_ne.x() == Approx(-8.0f));
  CHECK(a.centroid_ne.y() == Approx(-7.0f));
  CHECK_FALSE(a.ignored);
  CHECK(a.hasViewedCells());
  const Structure& b = g_objects.structures()[1];
  CHECK(b.cell_count == 20);
  CHECK_FALSE(b.hasViewedCells());
  CHECK(g_objects.structureOf(CellCoord{4, 4}) == 0);
  CHECK(g_objects.structureOf(CellCoord{2, 3}) == 0);  // viewed cells belong to it too
  CHECK(g_objects.structureOf(CellCoord{25, 21}) == 1);
  CHECK(g_objects.structureOf(CellCoord{10, 10}) == kNoStructure);  // water
  CHECK(g_objects.structureOf(CellCoord{-1, 4}) == kNoStructure);   // outside
  CHECK(g_objects.structureOf(CellCoord{4, 40}) == kNoStructure);
  CHECK(g_objects.find(1) == &g_objects.structures()[1]);
  CHECK(g_objects.find(2) == nullptr);
  CHECK(g_objects.find(kNoStructure) == nullptr);
  CHECK(g_objects.stats().components == 2);
  CHECK(g_objects.gridRevision() == g_grid.revision());
}

TEST_CASE("VIEW-O02 structures are 8-connected: a diagonal staircase is one structure",
          "[view][objects][VIEW-O02][VIEW-01]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  for (std::int32_t i = 5; i < 35; ++i) paint(g_grid, CellCoord{i, i}, CellLabel::occupied);
  // Two blocks touching only at a corner are one structure as well.
  paintRect(g_grid, 0, 30, 2, 32, CellLabel::occupied);
  paintRect(g_grid, 3, 33, 5, 35, CellLabel::viewed);
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  REQUIRE(g_objects.structures().size() == 2);
  const std::uint16_t diag = g_objects.structureOf(CellCoord{5, 5});
  CHECK(g_objects.structureOf(CellCoord{34, 34}) == diag);
  CHECK(g_objects.find(diag)->cell_count == 30);
  const std::uint16_t pair = g_objects.structureOf(CellCoord{0, 30});
  CHECK(pair != diag);
  CHECK(g_objects.structureOf(CellCoord{5, 35}) == pair);
  CHECK(g_objects.find(pair)->cell_count == 18);
}

TEST_CASE("VIEW-O03 a structure below the area threshold is ignored",
          "[view][objects][VIEW-O03][VIEW-02]") {
  REQUIRE(makeBox(g_grid, 20.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 5, 5, 5, 7, CellLabel::occupied);      // 3 cells = 0.75 m^2
  paintRect(g_grid, 20, 20, 21, 21, CellLabel::occupied);  // 4 cells = 1.0 m^2
  REQUIRE(g_objects.refresh(g_grid, 1.0f) == ObjectMapStatus::ok);
  REQUIRE(g_objects.structures().size() == 2);
  CHECK(g_objects.find(g_objects.structureOf(CellCoord{5, 5}))->ignored);
  CHECK_FALSE(g_objects.find(g_objects.structureOf(CellCoord{20, 20}))->ignored);
  REQUIRE(g_objects.refresh(g_grid, 0.5f) == ObjectMapStatus::ok);
  CHECK_FALSE(g_objects.find(g_objects.structureOf(CellCoord{5, 5}))->ignored);
  CHECK(g_objects.refresh(g_grid, -1.0f) == ObjectMapStatus::bad_min_area);
  CHECK(g_objects.structures().empty());
  CHECK(g_objects.structureOf(CellCoord{20, 20}) == kNoStructure);
}

TEST_CASE("VIEW-O04 beyond kMaxStructures: small ones give way, the rest is counted untracked",
          "[view][objects][capacity][VIEW-O04][VIEW-03]") {
  REQUIRE(makeBox(g_grid, 100.0f, 0.5f));  // 200 x 200 cells
  fill(g_grid, CellLabel::empty);
  const std::size_t cap = config::kMaxStructures;
  // Row 2: `cap` single-cell outliers (ignored), found first in scan order.
  for (std::size_t k = 0; k < cap; ++k) {
    paint(g_grid, CellCoord{2, static_cast<std::int32_t>(3 * k)}, CellLabel::occupied);
  }
  // Rows 10..11: cap + 5 blocks of 2 x 2 cells (1 m^2, kept).
  for (std::size_t k = 0; k < cap + 5; ++k) {
    const std::int32_t e = static_cast<std::int32_t>(4 * (k % 45));  // 2-cell gaps: separate
    const std::int32_t n = 10 + 4 * static_cast<std::int32_t>(k / 45);
    paintRect(g_grid, n, e, n + 1, e + 1, CellLabel::occupied);
  }
  REQUIRE(g_objects.refresh(g_grid, 1.0f) == ObjectMapStatus::capacity_reached);
  CHECK(g_objects.structures().size() == cap);
  const ObjectMapStats& st = g_objects.stats();
  CHECK(st.components == 2 * cap + 5);
  // Every outlier gave its slot to a block, and 5 blocks found no room.
  CHECK(st.evicted_ignored == cap);
  CHECK(st.untracked_components == cap + 5);
  CHECK(st.untracked_cells == cap * 1 + 5 * 4);
  for (const Structure& s : g_objects.structures()) {
    CHECK_FALSE(s.ignored);
    CHECK(s.cell_count == 4);
  }
  CHECK(g_objects.structureOf(CellCoord{2, 0}) == kNoStructure);  // evicted outlier
  CHECK(g_objects.structureOf(CellCoord{10, 0}) != kNoStructure); // first block
  // The last block in scan order found no room.
  const std::int32_t last = static_cast<std::int32_t>(cap + 4);
  CHECK(g_objects.structureOf(CellCoord{10 + 4 * (last / 45), 4 * (last % 45)}) == kNoStructure);
  // Ids still index structures() and agree with structureOf.
  for (const Structure& s : g_objects.structures()) {
    CHECK(g_objects.structureOf(g_grid.geometry().coordOf(s.seed_index)) == s.id);
  }
  CHECK(std::string(describe(ObjectMapStatus::capacity_reached)).find("kMaxStructures") !=
        std::string::npos);
}

TEST_CASE("VIEW-O05 one structure filling the whole 400 x 400 grid needs no recursion",
          "[view][objects][VIEW-O05][VIEW-04]") {
  REQUIRE(makeBox(g_grid, 200.0f, 0.5f));
  REQUIRE(g_grid.geometry().cellCount() == config::kMaxGridCells);
  fill(g_grid, CellLabel::occupied);
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  REQUIRE(g_objects.structures().size() == 1);
  CHECK(g_objects.structures()[0].cell_count == config::kMaxGridCells);
  // A serpentine one cell wide (the longest work list shape) is one structure too.
  fill(g_grid, CellLabel::empty);
  for (std::int32_t n = 0; n < 400; n += 2) {
    paintRect(g_grid, n, 0, n, 399, CellLabel::occupied);
    const std::int32_t e = (n / 2) % 2 == 0 ? 399 : 0;
    if (n + 1 < 400) paint(g_grid, CellCoord{n + 1, e}, CellLabel::occupied);
  }
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  CHECK(g_objects.structures().size() == 1);
}

TEST_CASE("VIEW-O06 object refresh does not allocate and an unconfigured grid is refused",
          "[view][objects][alloc][VIEW-O06][VIEW-19][VIEW-20]") {
  REQUIRE(makeBox(g_grid, 40.0f, 0.5f));
  fill(g_grid, CellLabel::empty);
  paintRect(g_grid, 10, 10, 20, 30, CellLabel::occupied);
  paintRect(g_grid, 50, 50, 60, 52, CellLabel::viewed);
  ObjectMapStatus st = ObjectMapStatus::grid_not_configured;
  UVP_REQUIRE_NO_ALLOCATIONS({ st = g_objects.refresh(g_grid); });
  CHECK(st == ObjectMapStatus::ok);
  CHECK(g_objects.structures().size() == 2);
  static Grid unconfigured;
  CHECK(g_objects.refresh(unconfigured) == ObjectMapStatus::grid_not_configured);
  CHECK(g_objects.structures().empty());
}
