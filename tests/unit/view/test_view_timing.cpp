// Timing figures of one planning cycle's view work (printed, never asserted: the unit tests run on
// shared machines). Run: build-*/tests/test_view "[timing]"
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>

#include "firmware/core/view/next_best_view.hpp"
#include "firmware/core/view/sonar_sector.hpp"
#include "firmware/core/view/viewpoints.hpp"
#include "tests/unit/view/synthetic_maps.hpp"

using namespace uvp;
using namespace uvp::test;

namespace {
Grid g_grid;
ObjectMap g_objects;
ViewpointGenerator g_gen;
ViewpointSet g_set;

// Blocks of `block` cells on a `pitch`-cell lattice, each with an occluded shadow to its north
// and occplane where that shadow meets the water; nothing viewed (every surface cell of every
// structure is a camera candidate: the heaviest case for generation).
void paintBlocks(float side_m, std::int32_t pitch, std::int32_t block) {
  REQUIRE(makeBox(g_grid, side_m, 0.5f));
  fill(g_grid, CellLabel::empty);
  const std::int32_t n_cells = g_grid.geometry().cells_north;
  for (std::int32_t n = pitch / 4; n + block < n_cells; n += pitch) {
    for (std::int32_t e = pitch / 4; e + block < n_cells; e += pitch) {
      paintRect(g_grid, n + block, e, n + block + pitch / 3, e + block - 1, CellLabel::occluded);
      paintRect(g_grid, n, e, n + block - 1, e + block - 1, CellLabel::occupied);
    }
  }
  markOccplane(g_grid);
}

double usSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

void timeCycle(const char* name) {
  REQUIRE(g_gen.configure(ViewParams{}) == ViewParamsError::ok);
  NextBestView nbv;
  const Pose2 pose{Vec2f(2.0f, 2.0f), 0.7f};
  constexpr int kRuns = 5;
  double t_obj = 0, t_gen = 0, t_nbv = 0, t_sec = 0;
  double min_cycle = 1e30;
  // Warm-up: the first pass touches the static arrays' pages for the first time.
  REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
  (void)g_gen.generate(g_grid, g_objects, g_set);
  GenerateStatus gs = GenerateStatus::not_configured;
  NbvResult r;
  for (int k = 0; k < kRuns; ++k) {
    const auto t_start = std::chrono::steady_clock::now();
    auto t0 = std::chrono::steady_clock::now();
    REQUIRE(g_objects.refresh(g_grid) == ObjectMapStatus::ok);
    t_obj += usSince(t0);
    t0 = std::chrono::steady_clock::now();
    gs = g_gen.generate(g_grid, g_objects, g_set);
    t_gen += usSince(t0);
    t0 = std::chrono::steady_clock::now();
    r = nbv.select(pose, g_set, g_objects);
    t_nbv += usSince(t0);
    t0 = std::chrono::steady_clock::now();
    const Vec2f focus = g_grid.geometry().centreOf(r.viewpoint.target);
    const SectorChoice s = chooseSonarSector(g_grid, pose, SectorParams{}, &focus);
    t_sec += usSince(t0);
    const double cycle = usSince(t_start);
    if (cycle < min_cycle) min_cycle = cycle;
    REQUIRE(s.status != SectorStatus::bad_input);
  }
  REQUIRE((gs == GenerateStatus::ok || gs == GenerateStatus::capacity_reached));
  REQUIRE(r.status == NbvStatus::chosen);
  const GenerateStats& st = g_gen.stats();
  std::printf(
      "VIEW timing %s (%dx%d cells, %zu structures, %u camera + %u range candidates, %zu kept, "
      "%zu discarded groups): objects %.0f us, viewpoints %.0f us, nbv %.0f us, sector %.0f us "
      "(mean of %d); whole cycle min %.0f us\n",
      name, g_grid.geometry().cells_north, g_grid.geometry().cells_east,
      g_objects.structures().size(), st.camera_candidates, st.range_candidates, g_set.size(),
      g_gen.discarded().size(), t_obj / kRuns, t_gen / kRuns, t_nbv / kRuns, t_sec / kRuns, kRuns, min_cycle);
}
}  // namespace

TEST_CASE("VIEW-T01 timing of refresh, generate, select and sector on 80x80 and 400x400 maps",
          "[view][timing][VIEW-T01][VIEW-21]") {
  std::printf("VIEW static memory: ObjectMap %zu B, ViewpointGenerator %zu B, ViewpointSet %zu B, "
              "NextBestView %zu B\n",
              sizeof(ObjectMap), sizeof(ViewpointGenerator), sizeof(ViewpointSet), sizeof(NextBestView));
  paintBlocks(40.0f, 40, 16);   // 80 x 80 cells: 4 blocks of 8 m
  timeCycle("80x80");
  paintBlocks(200.0f, 50, 20);  // 400 x 400 cells: 64 blocks of 10 m
  timeCycle("400x400");
}
