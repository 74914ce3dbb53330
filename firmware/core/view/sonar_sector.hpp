// Sonar sector choice: where to centre the profiling sonar's 120-degree sweep.
//
// The sweep is re-centred toward the part of the map that still needs scanning, never more than
// max_offset_rad (60 deg) off the bow, so the sweep always covers straight ahead (DESIGN.md).
//
// Method: every cell within the sonar's max range of the vehicle that still needs scanning adds
// its weight (occplane: the frontier the range viewpoints chase; unseen: not yet reached by any
// beam; occluded: behind a detection, weight 0 by default since a sweep from here cannot see
// through the obstacle) to a 1-degree histogram of bearings relative to the bow. With a focus
// (e.g. the chosen viewpoint's target), only cells within focus_radius_m of it count, so the
// sweep serves the structure being inspected; if none of them needs scanning, all cells in range
// count. The centre is the 1-degree offset in [-max, +max] that maximises the work inside the
// sweep weighted by a triangular kernel (1 on the centre line, 0 at the edges), so the sweep is
// centred on the work rather than merely containing it; ties go to the offset nearest the bow
// (then to the left), and no work at all gives 0. Work that no reachable sweep covers (behind the
// vehicle) turns the centre fully (+-max) toward the side that holds more of it.
//
// Complexity: O((2 * max_range / res)^2) cells + 121 offsets * 120 bins; about 6,600 cells at
// 20 m and 0.5 m. Pure function; thread-safe on a grid that is not being written.
#pragma once

#include <cstdint>

#include "firmware/core/common/grid.hpp"

namespace uvp {

struct SectorParams {
  float max_range_m = 20.0f;                  // sonar max range
  float sector_rad = degToRad(120.0f);        // full width of the sweep
  float max_offset_rad = degToRad(60.0f);     // |centre| limit relative to the bow
  float occplane_weight = 1.0f;
  float unseen_weight = 0.1f;
  float occluded_weight = 0.0f;
  float focus_radius_m = 8.0f;                // used only when a focus is given
};

enum class SectorStatus : std::uint8_t {
  ok = 0,        // centre chosen toward work
  no_work,       // nothing to scan within range: centre 0 (straight ahead)
  bad_input,     // grid not configured, pose or parameters not finite/positive: centre 0
};
const char* describe(SectorStatus s);

struct SectorChoice {
  SectorStatus status = SectorStatus::no_work;
  float centre_offset_rad = 0.0f;  // relative to the bow, clockwise +, |.| <= max_offset_rad
  float score = 0.0f;              // weight inside the chosen sweep
  float total_weight = 0.0f;       // weight of all counted cells
  bool focused = false;            // true when the focus region supplied the weight
  bool covered = false;            // false when no reachable sweep holds any of the work
};

// Chooses the sweep centre. `focus_ne` may be nullptr (no focus).
SectorChoice chooseSonarSector(const Grid& grid, const Pose2& pose, const SectorParams& params,
                               const Vec2f* focus_ne = nullptr);

}  // namespace uvp
