// Viewpoint generation: where the vehicle should go next to see more.
//
// Two kinds (Vidal et al. 2017, Sec. III-B):
//   - range viewpoints, from occplane cells next to an obstacle cell: standing there, the sonar
//     looks into the occluded frontier beside a known surface;
//   - camera viewpoints, from occupied cells next to viewed cells (the edge of what the camera has
//     covered), or from every surface cell of a structure the camera has not seen at all; and,
//     for a structure whose frontier yields no valid camera viewpoint although it still has
//     unviewed surface cells, from all of those cells (fallback, VIEW-22).
// Each candidate stands `*_standoff_m` out from its target cell along the surface normal
// (surface_normal.hpp), with the heading that puts the camera's optical axis (left or right side)
// on the target. Targets are surface cells only (a 4-neighbour is empty), so interior cells of a
// thick structure produce no candidate.
//
// Validity of a candidate (each failure counted by reason, see DiscardReason):
//   - the vehicle circle lies inside the box (centre at least vehicle_radius_m from every edge):
//     the motion planner only samples inside the box;
//   - the centre cell is empty (seen empty at least min_water_observations times), i.e. water
//     the sonar has seen: a goal is never put in the unknown;
//   - no obstacle cell (occupied or viewed) intersects the vehicle circle;
//   - the target is in line of sight: no obstacle cell on the segment from the centre to the
//     target cell's centre (cells traversed exactly, Amanatides-Woo).
//   Unseen and occluded cells are allowed under the circle's rim and on the line of sight: they
//   are what the vehicle is trying to see, the circle around a fresh goal almost always clips
//   some, and demanding them empty discards most viewpoints at the frontier. Safety does not rest
//   on it: the goal's own cell is known water, the path planner keeps the vehicle circle off
//   obstacles, and a viewpoint that becomes invalid as the map grows disappears from the next
//   generation (the next-best-view then re-chooses).
//
// Merging: valid candidates are taken in cell scan order; a candidate of the same kind and
// structure within merge_radius_m of an already kept viewpoint, with a heading within
// merge_max_heading_rad of it, is merged into it (its merged_count grows) instead of being kept.
// The kept viewpoint is the first of its group, unchanged (not an average), so every viewpoint
// in the set is itself a checked, valid candidate. Discarded candidates are merged the same way
// into a second bounded set, for figures and diagnosis.
//
// Complexity: O(cells) scan plus, per candidate, a bounded amount of work (normal: about
// pi * depth^2 cells; circle: (2r/res + 2)^2 cells; line of sight: standoff/res * 2 cells; merge: the
// kept viewpoints in 9 buckets of side max(merge radius, 2 cells)).
//
// Memory: fixed arrays in the generator (buckets), a few hundred KB: static storage.
// Thread-safety: not thread-safe; one owner.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/core/common/static_vector.hpp"
#include "firmware/core/view/object_map.hpp"
#include "firmware/core/view/surface_normal.hpp"

namespace uvp {

enum class ViewpointKind : std::uint8_t { range = 0, camera = 1 };
const char* kindName(ViewpointKind k);

struct Viewpoint {
  Vec2f position_ne{0.0f, 0.0f};         // [m] where the vehicle should stand
  float heading_rad = 0.0f;              // vehicle yaw there (clockwise from north), camera on target
  CellCoord target{};                    // cell to be seen (occplane for range, occupied for camera)
  CellCoord anchor{};                    // an obstacle cell of the structure the viewpoint serves
  ViewpointKind kind = ViewpointKind::camera;
  std::uint16_t structure = kNoStructure;  // ObjectMap id, valid for the refresh it came from
  Vec2f normal_ne{1.0f, 0.0f};           // unit surface normal at the target
  std::uint16_t merged_count = 1;        // candidates this viewpoint stands for
};

using ViewpointSet = StaticVector<Viewpoint, config::kMaxViewpoints>;

enum class DiscardReason : std::uint8_t {
  no_normal = 0,      // surface normal could not be estimated
  outside_box,        // vehicle circle not inside the box
  centre_not_empty,   // centre cell is not known water
  collision,          // an obstacle cell intersects the vehicle circle
  no_line_of_sight,   // an obstacle cell lies between the viewpoint and its target
};
inline constexpr int kDiscardReasonCount = 5;
const char* describe(DiscardReason r);

struct DiscardedViewpoint {
  Viewpoint viewpoint{};  // for no_normal: position = target cell centre, heading 0
  DiscardReason reason = DiscardReason::no_normal;
};
using DiscardedSet = StaticVector<DiscardedViewpoint, config::kMaxViewpoints>;

inline constexpr float kFragmentReachM = 1.5f;
inline constexpr float kMaxFragmentReachM = 5.0f;

struct ViewParams {
  // Range viewpoints stand back far enough for the sonar (min range 0.5 m, max 20 m) to sweep the
  // frontier and the surface beside it, near enough to resolve it at 0.5 m cells.
  float range_standoff_m = 3.0f;
  // Camera viewpoints: inside the camera's 0.5..5 m range with margin on both sides; at 2.5 m the
  // 60 deg footprint is ~2.9 m wide, and the vehicle circle (0.8 m) keeps 1.7 m of water.
  float camera_standoff_m = 2.5f;
  // VIEW-27: the surface cells of a fragment too small to be a structure, within this of a
  // usable structure's obstacle cell, are camera candidates of that structure. On by default
  // at kFragmentReachM (1.5 m, the measured setting, host/sim/doc/monte-carlo.md; MIS-31);
  // 0 turns it off. Must lie in [0, kMaxFragmentReachM].
  float fragment_reach_m = kFragmentReachM;
  float camera_min_range_m = 0.5f;  // camera_standoff_m must lie in [min, max]
  float camera_max_range_m = 5.0f;
  // About half the camera footprint width: neighbouring camera viewpoints still overlap.
  float merge_radius_m = 1.5f;
  float merge_max_heading_rad = degToRad(45.0f);
  std::int32_t normal_depth_cells = kDefaultNormalDepthCells;
  CameraSide camera_side = CameraSide::right;
  float vehicle_radius_m = 0.8f;
  // Structures below this area get no viewpoints. Must equal the area passed to
  // ObjectMap::refresh (the generator also honours Structure::ignored).
  float min_structure_area_m2 = kDefaultMinStructureAreaM2;
  // The centre cell must be empty and seen empty at least this often. 1 (any empty cell) since
  // the map stops beams at confirmed surfaces (MAP-14); 2 or 3 discarded too many range
  // viewpoints in thinly observed water in closed-loop missions.
  std::uint16_t min_water_observations = 1;
  // VIEW-26: a camera candidate with a viewed cell along its surface normal (either way) within
  // this distance is skipped, taken for a layer that navigation drift painted beside a face the
  // camera has seen. It cannot tell that from the far face of a structure thinner than the
  // distance, which is why the mission leaves it off. 0 (the paper's rule) turns it off; at
  // most camera_max_range_m.
  float viewed_layer_m = 0.0f;
};

enum class ViewParamsError : std::uint8_t {
  ok = 0,
  standoff_not_positive,      // a standoff is not finite or <= 0
  camera_standoff_out_of_range,  // camera standoff outside the camera's range
  merge_radius_negative,
  merge_heading_out_of_range,   // must lie in [0, pi]
  normal_depth_out_of_range,    // 1..config::kMaxNormalDepthCells
  vehicle_radius_not_positive,
  min_area_negative,
  viewed_layer_out_of_range,  // must be finite, in [0, camera_max_range_m]
  fragment_reach_out_of_range,  // must be finite, in [0, kMaxFragmentReachM]
};
const char* describe(ViewParamsError e);
ViewParamsError validate(const ViewParams& p);

enum class GenerateStatus : std::uint8_t {
  ok = 0,
  not_configured,      // configure() has not succeeded: the output is empty
  grid_not_configured, // the grid has no geometry: the output is empty
  map_mismatch,        // the object map was refreshed from a grid of another geometry: empty
  map_stale,           // the object map was refreshed at another grid revision: empty
  capacity_reached,    // more viewpoints than config::kMaxViewpoints: later ones dropped, counted
};
const char* describe(GenerateStatus s);

struct GenerateStats {
  std::uint32_t range_candidates = 0;    // candidate targets examined
  std::uint32_t camera_candidates = 0;
  std::uint32_t camera_fallback_candidates = 0;  // surface cells tried for stuck structures
  std::uint32_t camera_fallback_kept = 0;        // viewpoints the fallback added
  std::uint32_t range_wide_candidates = 0;  // end-game frontier occplane cells tried (VIEW-25)
  std::uint32_t range_unseen_candidates = 0;  // end-game frontier unseen cells tried (VIEW-25)
  std::uint32_t range_wide_kept = 0;        // viewpoints the end-game frontier added
  std::uint32_t skipped_no_structure = 0;  // target's structure untracked or ignored
  std::uint32_t range_turned = 0;          // range viewpoints placed off the normal (VIEW-23)
  std::uint32_t camera_viewed_layer_skipped = 0;  // camera candidates beside a viewed face (VIEW-26)
  std::uint32_t flipped = 0;               // viewpoints placed on the opposite normal (VIEW-24)
  std::uint32_t camera_fragments = 0;      // camera candidates on a fragment beside a structure (VIEW-27)
  std::array<std::uint32_t, kDiscardReasonCount> discarded{};  // per DiscardReason
  std::uint32_t merged = 0;              // valid candidates merged into a kept viewpoint
  std::uint32_t dropped_capacity = 0;    // valid, unmerged, no room in the output
  std::uint32_t discarded_dropped = 0;   // discarded, unmerged, no room in the discarded set
};

// Line of sight from p_ne to the centre of `target`: true when no obstacle cell other than the
// target itself lies on the segment. Cells are traversed exactly (Amanatides-Woo), at most
// cells_north + cells_east + 2 steps. False for a non-finite point or one outside the box.
bool lineOfSightClear(const Grid& grid, const Vec2f& p_ne, const CellCoord& target);

// True when no obstacle cell intersects the circle (centre, radius_m). Cells outside the box are
// not obstacles. O((2 radius/res + 2)^2).
bool circleClearOfObstacles(const Grid& grid, const Vec2f& centre_ne, float radius_m);

// Yaw that puts the camera axis of `side` along the direction from `from_ne` to `to_ne`.
float cameraHeadingToward(const Vec2f& from_ne, const Vec2f& to_ne, CameraSide side);

class ViewpointGenerator {
 public:
  // Adopts the parameters if they validate; until then generate() returns not_configured.
  ViewParamsError configure(const ViewParams& params);
  const ViewParams& params() const { return params_; }

  // Rebuilds `out` (cleared first) from the grid and its object map, refreshed from this grid
  // at its current revision. Also rebuilds discarded() and stats(). O(cells) as described
  // above. Allocation-free. Only ok and capacity_reached produce a meaningful set: after any
  // other status `out` is empty and must not be read as "no work left".
  GenerateStatus generate(const Grid& grid, const ObjectMap& objects, ViewpointSet& out);

  // One flag per structure id (ObjectMap ids of the refresh `out` was generated with).
  using StructureMask = std::array<bool, config::kMaxStructures>;
  // Fallback (VIEW-22): appends camera candidates from every unviewed surface cell of the
  // structures flagged in `stuck` that have viewed cells. generate() calls it for structures
  // with no camera viewpoint; the caller may call it again, e.g. for structures whose camera
  // viewpoints were all visited without effect. Returns the viewpoints added. O(cells).
  std::uint32_t appendFallback(const Grid& grid, const ObjectMap& objects,
                               const StructureMask& stuck, ViewpointSet& out);

  // End-game frontier (VIEW-25): range candidates appended to `out` from
  //  - the occplane cells with no obstacle among their 8 neighbours but one of a usable
  //    structure two cells away (the 5 x 5 neighbourhood of VIEW-01): the end face of a wall
  //    seen only at grazing angles is mapped with a one-cell gap to its frontier;
  //  - the unseen cells with an obstacle of a usable structure among their 8 neighbours and an
  //    empty cell among their 4: a wall whose far end no beam has reached yet.
  // generate() looks at neither. For the caller to use once nothing else is left. Returns the
  // viewpoints added. O(cells).
  std::uint32_t appendWideRangeFrontier(const Grid& grid, const ObjectMap& objects,
                                        ViewpointSet& out);

  // Checks one candidate pose against the validity rules. O(circle + line of sight).
  // Returns true when valid; otherwise `reason` says why.
  bool checkValidity(const Grid& grid, const Viewpoint& vp, DiscardReason& reason) const;

  const DiscardedSet& discarded() const { return discarded_; }
  const GenerateStats& stats() const { return stats_; }

 private:
  // VIEW-27: the first usable structure with an obstacle cell within `reach` cells (Chebyshev)
  // of c, and that cell (the viewpoint's anchor); kNoStructure when none. O((2 reach + 1)^2).
  std::uint16_t usableStructureNear(const Grid& grid, const ObjectMap& objects, const CellCoord& c,
                                    std::int32_t reach, CellCoord& cell) const;
  // A tracked structure, not ignored, of at least min_structure_area_m2.
  bool usableStructure(const ObjectMap& objects, std::uint16_t id) const;
  enum class AnchorSearch : std::uint8_t { no_obstacle, no_usable_structure, found };
  // An obstacle cell of a usable structure at Chebyshev distance `ring` from c: when found, sets
  // vp.anchor, vp.structure and vp.kind (range). O(ring) cells.
  AnchorSearch findRangeAnchor(const Grid& grid, const ObjectMap& objects, const CellCoord& c,
                               std::int32_t ring, Viewpoint& vp) const;

  // Fixed-side spatial buckets over the box for merging; each holds a singly linked list of
  // indices into one output set.
  static constexpr std::size_t kMaxBuckets =
      static_cast<std::size_t>(config::kMaxGridCells) / 4 +
      static_cast<std::size_t>(config::kMaxGridSideCells) + 1;
  struct Buckets {
    std::array<std::int16_t, kMaxBuckets> head{};
    std::array<std::int16_t, config::kMaxViewpoints> next{};
    std::int32_t side_cells = 2;
    std::int32_t count_north = 0;
    std::int32_t count_east = 0;
  };
  static_assert(config::kMaxViewpoints < 32767, "bucket links are int16");

  void resetBuckets(Buckets& b, const GridGeometry& geo) const;
  std::size_t bucketOf(const Buckets& b, const GridGeometry& geo, const Vec2f& p_ne) const;
  // Returns the index of a viewpoint in `set` (through buckets `b`) that `vp` merges into, or -1.
  template <typename Set, typename Get>
  std::int32_t findMerge(const Buckets& b, const GridGeometry& geo, const Set& set, Get get,
                         const Viewpoint& vp) const;
  void consider(const Grid& grid, Viewpoint& vp, ViewpointSet& out);
  // VIEW-26: a viewed cell within viewed_layer_m of the target along +-normal (half-cell steps).
  bool besideViewedFace(const Grid& grid, const CellCoord& target, const Vec2f& normal_ne) const;
  void discard(const GridGeometry& geo, const Viewpoint& vp, DiscardReason reason);

  ViewParams params_{};
  bool configured_ = false;
  bool capacity_reached_ = false;
  GenerateStats stats_{};
  DiscardedSet discarded_{};
  Buckets kept_buckets_{};
  Buckets discarded_buckets_{};
};

}  // namespace uvp
