// Object map: the connected structures of the labelled grid.
//
// A structure is a set of obstacle cells (occupied or viewed) at most two cells apart (the 5 x 5
// neighbourhood: one cell of gap tolerated). A wall the sonar sees at a slant is a staircase whose
// cells touch only at corners, and a noisy sonar map of a wall has one-cell gaps (grazed face
// cells, glancing corners); tighter connectivity cut one block into fragments below the area
// threshold, which then got no viewpoints.
//
// Storage: one 16-bit structure id per grid cell and one work list of cell indices, both fixed
// arrays inside the object (about 960 KB at config::kMaxGridCells: place the object in static
// storage). No recursion: components are grown breadth-first over the work list, each cell
// entering it at most once.
//
// Ids are indices into structures() and are valid for one refresh only (a refresh after the map
// changed may renumber). To follow one structure across refreshes keep one of its cells and ask
// structureOf() again (the next-best-view selection does exactly that).
//
// Capacity: at most config::kMaxStructures structures are tracked. When the table is full, a
// new structure at or above the area threshold takes the slot of an ignored (small) one if there
// is one (the ignored one's cells then read as kNoStructure); otherwise the new component is not
// tracked: its cells read as kNoStructure, and it is counted in stats() and reported by the
// status capacity_reached. Untracked cells get no viewpoints, so the mission can end without
// them: the status tells the executive to report it.
//
// Thread-safety: not thread-safe; one owner (the core's planning step).
#pragma once

#include <array>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/static_vector.hpp"

namespace uvp {

// Structure id of a cell that is not an obstacle, or an obstacle cell left untracked.
inline constexpr std::uint16_t kNoStructure = 0xFFFF;

// Default area below which a structure is ignored: the metrics score only structures of at least
// 1 m^2 (../shared/worlds/FORMAT.md), and single outlier cells (0.25 m^2 at 0.5 m) fall below it.
inline constexpr float kDefaultMinStructureAreaM2 = 1.0f;

struct Structure {
  std::uint16_t id = kNoStructure;  // index in ObjectMap::structures()
  std::int32_t cell_count = 0;      // occupied + viewed cells
  std::int32_t occupied_cells = 0;  // not yet seen by the camera
  std::int32_t viewed_cells = 0;    // seen by the camera
  float area_m2 = 0.0f;             // cell_count * resolution^2
  Vec2f centroid_ne{0.0f, 0.0f};    // [m] mean of the cell centres
  CellCoord bbox_min{};             // inclusive cell bounding box
  CellCoord bbox_max{};
  std::int32_t seed_index = -1;     // linear index of one of its cells (first in scan order)
  bool ignored = false;             // area_m2 < the refresh's min_area_m2: no viewpoints for it

  bool hasViewedCells() const { return viewed_cells > 0; }
};

using StructureSet = StaticVector<Structure, config::kMaxStructures>;

enum class ObjectMapStatus : std::uint8_t {
  ok = 0,
  grid_not_configured,  // the grid has no geometry: the map is left empty
  bad_min_area,         // min_area_m2 not finite or negative: the map is left empty
  capacity_reached,     // more structures than config::kMaxStructures (see stats())
};
const char* describe(ObjectMapStatus s);

struct ObjectMapStats {
  std::uint32_t components = 0;            // connected components found in the last refresh
  std::uint32_t untracked_components = 0;  // not tracked for lack of capacity
  std::uint32_t untracked_cells = 0;       // their cells (read as kNoStructure)
  std::uint32_t evicted_ignored = 0;       // ignored structures displaced by larger ones
};

class ObjectMap {
 public:
  // Recomputes every structure from the grid's labels. O(cells): every cell is scanned once and
  // every obstacle cell enters the work list at most twice (once when found, once if its
  // structure is evicted). Cannot fail on a configured grid except by capacity (status).
  ObjectMapStatus refresh(const Grid& grid, float min_area_m2 = kDefaultMinStructureAreaM2);

  // Structure id of a cell, kNoStructure for non-obstacle, untracked or out-of-box cells. O(1).
  std::uint16_t structureOf(const CellCoord& c) const;

  // The structure with this id, or nullptr for kNoStructure or an id out of range. O(1).
  const Structure* find(std::uint16_t id) const;

  const StructureSet& structures() const { return structures_; }
  // Geometry of the grid the last refresh read (empty before a successful refresh).
  const GridGeometry& geometry() const { return geometry_; }
  const ObjectMapStats& stats() const { return stats_; }
  // Grid revision the last successful refresh saw (lets the caller skip a refresh).
  std::uint32_t gridRevision() const { return grid_revision_; }

 private:
  // Grows the component holding `seed` breadth-first into work_[0..), marking cells kPending.
  // Returns the number of cells, accumulating the statistics into `s`.
  std::int32_t growComponent(const Grid& grid, std::int32_t seed, Structure& s);
  // Marks every cell of structure `id` kUntracked, growing from its seed over work_[from..).
  void untrack(std::uint16_t id, std::int32_t from);

  GridGeometry geometry_{};
  StructureSet structures_{};
  ObjectMapStats stats_{};
  std::uint32_t grid_revision_ = 0;
  std::array<std::uint16_t, static_cast<std::size_t>(config::kMaxGridCells)> ids_{};
  std::array<std::int32_t, static_cast<std::size_t>(config::kMaxGridCells)> work_{};
};

}  // namespace uvp
