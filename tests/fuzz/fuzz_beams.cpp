// fuzz_beams: sonar beams with arbitrary poses, bearings and ranges (including NaN, infinities,
// huge and denormal values) and camera footprints with arbitrary poses and camera parameters,
// into the OccupancyMapper over a fuzzed grid (firmware/core/map/occupancy_mapper.hpp).
//
// Input: geometry (origin, resolution, cells: up to 64 x 64, or a thin grid up to 1024 x 8 that
// reaches the side capacity), mapper parameters (mostly valid, sometimes not: configure() must
// refuse those and the mapper then answers not_configured), then up to 48 operations: a beam
// (bit 0 of the op byte clear) or a camera frame.
// Invariants after every operation, over every cell of the grid:
//   - the stored label equals OccupancyMapper::computeLabel (labels never go stale, also for the
//     neighbours whose occplane status depends on a cell that turned empty or back): checked
//     for the cells that changed and their neighbours, which is exact (see checkCells), and
//     for all cells at the start and the end of the input;
//   - counters only grow (saturating) and flags are never cleared;
//   - a rejected or not-configured beam changes nothing; camera results add up
//     (visible + hidden == obstacles in footprint, newly viewed <= visible);
//   - mapper counters add up: integrated + rejected + trace refused == beams in.
// fuzz-libs: uvp_map
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>

#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/core/map/occupancy_mapper.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace uvp;

namespace {

constexpr std::size_t kMaxCheckedCells = 8192;

// Static storage: the grid (about 1 MB) and a copy of the cells in use before each operation.
Grid g_grid;
Cell g_before[kMaxCheckedCells];
alignas(OccupancyMapper) unsigned char g_mapper_storage[sizeof(OccupancyMapper)];

NavState fuzzPose(fuzz::Reader& in, const GridGeometry& geo, float depth_m) {
  const Vec2f size = geo.sizeM();
  NavState s;
  s.time_us = static_cast<TimeUs>(in.u32());
  s.north_m = in.value(geo.origin_ne.x() - 10.0f, geo.origin_ne.x() + size.x() + 10.0f);
  s.east_m = in.value(geo.origin_ne.y() - 10.0f, geo.origin_ne.y() + size.y() + 10.0f);
  s.depth_m = in.value(depth_m - 1.5f, depth_m + 1.5f);
  s.yaw_rad = in.value(-7.0f, 7.0f);
  s.roll_rad = in.value(-0.25f, 0.25f);
  s.pitch_rad = in.value(-0.25f, 0.25f);
  s.surge_mps = in.value(-1.0f, 1.0f);
  return s;
}

void snapshot(std::int32_t n) {
  std::memcpy(g_before, &g_grid.cell(0), static_cast<std::size_t>(n) * sizeof(Cell));
}

void checkLabel(const OccupancyMapper& m, const GridGeometry& geo, const CellCoord& c) {
  if (!geo.inBounds(c)) return;
  const Cell& k = g_grid.cell(c);
  UVP_FUZZ_CHECK(static_cast<int>(k.label) < kCellLabelCount);
  UVP_FUZZ_CHECK(m.computeLabel(c) == k.label);
}

// Every cell against its state before the operation, and every label against computeLabel.
// The label check is exact but incremental: computeLabel(c) reads c and its four neighbours
// only, and every label agreed before the operation (checked after the previous one, or in
// full at the start), so only a changed cell or a neighbour of one can disagree now. The harness
// itself is not instrumented for coverage: its loops would only slow the search down.
__attribute__((no_sanitize("coverage"))) void checkCells(const OccupancyMapper& m,
                                                        bool changes_allowed) {
  const GridGeometry& geo = g_grid.geometry();
  const std::int32_t n = geo.cellCount();
  const Cell* const cells = &g_grid.cell(0);
  if (std::memcmp(cells, g_before, static_cast<std::size_t>(n) * sizeof(Cell)) == 0) return;
  for (std::int32_t i = 0; i < n; ++i) {
    const Cell& k = cells[i];
    const Cell& b = g_before[i];
    if (k.empty_count == b.empty_count && k.occupied_count == b.occupied_count &&
        k.flags == b.flags && k.label == b.label) {
      continue;
    }
    UVP_FUZZ_CHECK(changes_allowed);
    UVP_FUZZ_CHECK(k.empty_count >= b.empty_count);
    UVP_FUZZ_CHECK(k.occupied_count >= b.occupied_count);
    UVP_FUZZ_CHECK((k.flags & b.flags) == b.flags);
    if (!m.configured()) continue;
    const CellCoord c = geo.coordOf(i);
    checkLabel(m, geo, c);
    checkLabel(m, geo, CellCoord{c.north + 1, c.east});
    checkLabel(m, geo, CellCoord{c.north - 1, c.east});
    checkLabel(m, geo, CellCoord{c.north, c.east + 1});
    checkLabel(m, geo, CellCoord{c.north, c.east - 1});
  }
}

// Every label against computeLabel (at the start and at the end of an input).
__attribute__((no_sanitize("coverage"))) void checkAllLabels(const OccupancyMapper& m) {
  if (!m.configured()) return;
  const GridGeometry& geo = g_grid.geometry();
  for (std::int32_t i = 0; i < geo.cellCount(); ++i) checkLabel(m, geo, geo.coordOf(i));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Reader in(data, size);

  // Geometry.
  const std::uint8_t shape = in.u8();
  std::int32_t cn = 1 + in.u8() % 64;
  std::int32_t ce = 1 + in.u8() % 64;
  if ((shape & 1u) != 0) {  // thin grid up to the side capacity
    cn = 1 + static_cast<std::int32_t>(in.u16() % 1024);
    ce = 1 + in.u8() % 8;
    if ((shape & 2u) != 0) {
      const std::int32_t t = cn;
      cn = ce;
      ce = t;
    }
  }
  const float res = in.uniform(0.05f, 2.0f);
  Vec2f origin(in.uniform(-200.0f, 200.0f), in.uniform(-200.0f, 200.0f));
  if ((shape & 4u) != 0) origin = Vec2f(in.value(-1e6f, 1e6f), in.value(-1e6f, 1e6f));
  GridGeometry geo;
  const Vec2f box(static_cast<float>(cn) * res * 0.999f, static_cast<float>(ce) * res * 0.999f);
  if (GridGeometry::make(origin, box, res, geo) != GridConfigError::ok ||
      geo.cellCount() > static_cast<std::int32_t>(kMaxCheckedCells)) {
    if (GridGeometry::make(Vec2f(-10.0f, -10.0f), Vec2f(20.0f, 20.0f), 0.5f, geo) !=
        GridConfigError::ok) {
      std::abort();
    }
  }
  UVP_FUZZ_CHECK(g_grid.configure(geo) == GridConfigError::ok);

  // Mapper parameters: the defaults, each perturbed or broken on request.
  MapperParams p;
  const std::uint8_t pmode = in.u8();
  if ((pmode & 1u) != 0) {
    p.sonar.min_range_m = in.value(0.0f, 2.0f);
    p.sonar.max_range_m = in.value(2.0f, 40.0f);
    p.sonar.beam_width_rad = in.value(0.0f, 0.2f);
  }
  if ((pmode & 2u) != 0) p.tau_threshold = in.value(0.0f, 1.0f);
  if ((pmode & 4u) != 0) {
    p.filter.min_range_margin_m = in.value(0.0f, 1.0f);
    p.filter.max_range_margin_m = in.value(0.0f, 1.0f);
    p.filter.depth_tolerance_m = in.value(0.0f, 3.0f);
    p.filter.max_roll_rad = in.value(0.0f, 1.7f);
    p.filter.max_pitch_rad = in.value(0.0f, 1.7f);
  }
  if ((pmode & 8u) != 0) p.mission_depth_m = in.value(0.0f, 10.0f);

  OccupancyMapper* m = new (g_mapper_storage) OccupancyMapper();
  const MapperConfigError ce_err = m->configure(p, g_grid);
  UVP_FUZZ_CHECK((ce_err == MapperConfigError::ok) == m->configured());
  if (ce_err == MapperConfigError::ok) {
    UVP_FUZZ_CHECK(std::isfinite(p.tau_threshold) && p.tau_threshold > 0.0f &&
                   p.tau_threshold < 1.0f);
  }

  const std::int32_t n = geo.cellCount();
  checkAllLabels(*m);
  snapshot(n);
  std::uint64_t beams = 0;
  for (int op = 0; op < 48 && !in.empty(); ++op) {
    const std::uint8_t kind = in.u8();
    if ((kind & 1u) == 0) {
      Beam b;
      b.pose = fuzzPose(in, geo, p.mission_depth_m);
      b.ping_time_us = b.pose.time_us;
      b.head_bearing_rad = in.value(-3.5f, 3.5f);
      b.detected = (kind & 2u) != 0;
      b.range_m = in.value(0.0f, p.sonar.max_range_m * 1.2f);
      b.intensity = in.u8();
      const std::uint32_t rev = g_grid.revision();
      const IntegrateResult r = m->integrateBeam(b);
      ++beams;
      const bool changed = r.status == IntegrateStatus::integrated;
      if (!m->configured()) {
        UVP_FUZZ_CHECK(r.status == IntegrateStatus::not_configured);
      } else {
        const MapperCounters& c = m->counters();
        UVP_FUZZ_CHECK(c.beams_in == beams);
        UVP_FUZZ_CHECK(c.beams_integrated + c.beams_rejected + c.beams_trace_refused == c.beams_in);
        if (r.status == IntegrateStatus::rejected) {
          UVP_FUZZ_CHECK(r.verdict != BeamVerdict::accepted);
        }
      }
      if (!changed) UVP_FUZZ_CHECK(g_grid.revision() == rev);
      checkCells(*m, changed);
    } else {
      const NavState s = fuzzPose(in, geo, p.mission_depth_m);
      CameraParams cam;
      cam.side = (kind & 2u) != 0 ? CameraSide::left : CameraSide::right;
      if ((kind & 4u) != 0) {
        cam.hfov_rad = in.value(0.0f, 3.5f);
        cam.min_range_m = in.value(-1.0f, 3.0f);
        cam.max_range_m = in.value(0.0f, 12.0f);
      }
      const CameraResult r = m->markCameraFootprint(s.pose2(), cam);
      if (!m->configured()) UVP_FUZZ_CHECK(r.status == CameraStatus::not_configured);
      if (r.status == CameraStatus::ok) {
        UVP_FUZZ_CHECK(r.visible + r.hidden == r.obstacles_in_footprint);
        UVP_FUZZ_CHECK(r.newly_viewed <= r.visible);
      } else {
        UVP_FUZZ_CHECK(r.obstacles_in_footprint == 0 && r.newly_viewed == 0);
      }
      checkCells(*m, r.status == CameraStatus::ok);
    }
    snapshot(n);
  }
  checkAllLabels(*m);
  if (fuzz::debugEnabled()) {
    const MapperCounters& c = m->counters();
    std::fprintf(stderr,
                 "grid %dx%d res %g: configure %s; beams %llu integrated %llu rejected %llu "
                 "refused %llu, occupied updates %llu, label changes %llu, camera viewed %llu\n",
                 geo.cells_north, geo.cells_east, static_cast<double>(geo.resolution_m),
                 describe(ce_err), static_cast<unsigned long long>(c.beams_in),
                 static_cast<unsigned long long>(c.beams_integrated),
                 static_cast<unsigned long long>(c.beams_rejected),
                 static_cast<unsigned long long>(c.beams_trace_refused),
                 static_cast<unsigned long long>(c.occupied_updates),
                 static_cast<unsigned long long>(c.label_changes),
                 static_cast<unsigned long long>(c.camera_cells_viewed));
  }
  m->~OccupancyMapper();
  return 0;
}
