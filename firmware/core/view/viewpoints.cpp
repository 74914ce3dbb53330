#include "firmware/core/view/viewpoints.hpp"

#include <cmath>
#include <limits>

namespace uvp {

namespace {
constexpr std::int32_t kN8[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
constexpr std::int32_t kE8[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr std::int32_t kN4[4] = {-1, 1, 0, 0};
constexpr std::int32_t kE4[4] = {0, 0, -1, 1};

bool hasNeighbourLabelled4(const Grid& grid, const CellCoord& c, CellLabel label) {
  for (int k = 0; k < 4; ++k) {
    if (grid.label(CellCoord{c.north + kN4[k], c.east + kE4[k]}) == label) return true;
  }
  return false;
}

bool hasNeighbourLabelled8(const Grid& grid, const CellCoord& c, CellLabel label) {
  for (int k = 0; k < 8; ++k) {
    if (grid.label(CellCoord{c.north + kN8[k], c.east + kE8[k]}) == label) return true;
  }
  return false;
}

bool finiteParam(float v) { return std::isfinite(v); }

std::int32_t clampIndex(std::int32_t v, std::int32_t hi) {
  if (v < 0) return 0;
  if (v > hi) return hi;
  return v;
}
}  // namespace

const char* kindName(ViewpointKind k) {
  switch (k) {
    case ViewpointKind::range: return "range";
    case ViewpointKind::camera: return "camera";
  }
  return "invalid";
}

const char* describe(DiscardReason r) {
  switch (r) {
    case DiscardReason::no_normal: return "no surface normal";
    case DiscardReason::outside_box: return "vehicle circle not inside the box";
    case DiscardReason::centre_not_empty: return "centre cell is not known water";
    case DiscardReason::collision: return "obstacle cell inside the vehicle circle";
    case DiscardReason::no_line_of_sight: return "target hidden behind an obstacle";
  }
  return "invalid reason";
}

const char* describe(ViewParamsError e) {
  switch (e) {
    case ViewParamsError::ok: return "ok";
    case ViewParamsError::standoff_not_positive: return "standoff distances must be finite and > 0";
    case ViewParamsError::camera_standoff_out_of_range:
      return "camera standoff must lie within the camera's min..max range";
    case ViewParamsError::merge_radius_negative: return "merge radius must be finite and >= 0";
    case ViewParamsError::merge_heading_out_of_range: return "merge heading must lie in [0, pi]";
    case ViewParamsError::normal_depth_out_of_range:
      return "normal depth must lie in 1..kMaxNormalDepthCells";
    case ViewParamsError::vehicle_radius_not_positive: return "vehicle radius must be finite and > 0";
    case ViewParamsError::min_area_negative: return "minimum structure area must be finite and >= 0";
    case ViewParamsError::viewed_layer_out_of_range:
      return "viewed layer distance must be finite, >= 0 and at most the camera's maximum range";
    case ViewParamsError::fragment_reach_out_of_range:
      return "fragment reach must be finite, >= 0 and at most kMaxFragmentReachM (5 m)";
  }
  return "invalid error code";
}

const char* describe(GenerateStatus s) {
  switch (s) {
    case GenerateStatus::ok: return "ok";
    case GenerateStatus::not_configured: return "viewpoint generator not configured";
    case GenerateStatus::grid_not_configured: return "grid not configured";
    case GenerateStatus::map_mismatch: return "object map built from a grid of another geometry";
    case GenerateStatus::map_stale: return "object map not refreshed at the grid's revision";
    case GenerateStatus::capacity_reached:
      return "more viewpoints than kMaxViewpoints: later candidates dropped";
  }
  return "invalid status";
}

ViewParamsError validate(const ViewParams& p) {
  if (!finiteParam(p.range_standoff_m) || !finiteParam(p.camera_standoff_m) ||
      p.range_standoff_m <= 0.0f || p.camera_standoff_m <= 0.0f) {
    return ViewParamsError::standoff_not_positive;
  }
  if (!finiteParam(p.camera_min_range_m) || !finiteParam(p.camera_max_range_m) ||
      p.camera_standoff_m < p.camera_min_range_m || p.camera_standoff_m > p.camera_max_range_m) {
    return ViewParamsError::camera_standoff_out_of_range;
  }
  if (!finiteParam(p.merge_radius_m) || p.merge_radius_m < 0.0f) {
    return ViewParamsError::merge_radius_negative;
  }
  if (!finiteParam(p.merge_max_heading_rad) || p.merge_max_heading_rad < 0.0f ||
      p.merge_max_heading_rad > kPi) {
    return ViewParamsError::merge_heading_out_of_range;
  }
  if (p.normal_depth_cells < 1 || p.normal_depth_cells > config::kMaxNormalDepthCells) {
    return ViewParamsError::normal_depth_out_of_range;
  }
  if (!finiteParam(p.vehicle_radius_m) || p.vehicle_radius_m <= 0.0f) {
    return ViewParamsError::vehicle_radius_not_positive;
  }
  if (!finiteParam(p.min_structure_area_m2) || p.min_structure_area_m2 < 0.0f) {
    return ViewParamsError::min_area_negative;
  }
  if (!finiteParam(p.fragment_reach_m) || p.fragment_reach_m < 0.0f ||
      p.fragment_reach_m > kMaxFragmentReachM) {
    return ViewParamsError::fragment_reach_out_of_range;
  }
  if (!finiteParam(p.viewed_layer_m) || p.viewed_layer_m < 0.0f ||
      p.viewed_layer_m > p.camera_max_range_m) {
    return ViewParamsError::viewed_layer_out_of_range;
  }
  return ViewParamsError::ok;
}

bool lineOfSightClear(const Grid& grid, const Vec2f& p_ne, const CellCoord& target) {
  const GridGeometry& geo = grid.geometry();
  if (!isFinite(p_ne) || !geo.contains(p_ne) || !geo.inBounds(target)) return false;
  const float res = geo.resolution_m;
  // Work in cell units: cell (n, e) spans [n, n+1) x [e, e+1).
  const Vec2f start = (p_ne - geo.origin_ne) / res;
  const Vec2f end(static_cast<float>(target.north) + 0.5f, static_cast<float>(target.east) + 0.5f);
  const Vec2f d = end - start;
  CellCoord c = geo.cellOf(p_ne);
  const std::int32_t step_n = d.x() > 0.0f ? 1 : -1;
  const std::int32_t step_e = d.y() > 0.0f ? 1 : -1;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // Parameter t in [0, 1] along the segment at which the next north / east cell edge is crossed.
  const float delta_n = d.x() != 0.0f ? std::fabs(1.0f / d.x()) : kInf;
  const float delta_e = d.y() != 0.0f ? std::fabs(1.0f / d.y()) : kInf;
  const float frac_n = start.x() - std::floor(start.x());
  const float frac_e = start.y() - std::floor(start.y());
  float t_n = d.x() > 0.0f ? (1.0f - frac_n) * delta_n : (d.x() < 0.0f ? frac_n * delta_n : kInf);
  float t_e = d.y() > 0.0f ? (1.0f - frac_e) * delta_e : (d.y() < 0.0f ? frac_e * delta_e : kInf);
  // Bound: a segment inside the box crosses at most cells_north + cells_east cell edges.
  const std::int32_t max_steps = geo.cells_north + geo.cells_east + 2;
  for (std::int32_t step = 0; step <= max_steps; ++step) {
    if (c == target) return true;
    if (!geo.inBounds(c)) return false;
    if (isObstacle(grid.cell(c).label)) return false;
    if (t_n < t_e) {
      c.north += step_n;
      t_n += delta_n;
    } else {
      c.east += step_e;
      t_e += delta_e;
    }
  }
  return false;  // float noise kept us from landing on the target: treat as not visible
}

bool circleClearOfObstacles(const Grid& grid, const Vec2f& centre_ne, float radius_m) {
  const GridGeometry& geo = grid.geometry();
  if (!isFinite(centre_ne) || !std::isfinite(radius_m) || radius_m < 0.0f) return false;
  const CellCoord lo = geo.cellOf(centre_ne - Vec2f(radius_m, radius_m));
  const CellCoord hi = geo.cellOf(centre_ne + Vec2f(radius_m, radius_m));
  const std::int32_t n0 = clampIndex(lo.north, geo.cells_north - 1);
  const std::int32_t n1 = clampIndex(hi.north, geo.cells_north - 1);
  const std::int32_t e0 = clampIndex(lo.east, geo.cells_east - 1);
  const std::int32_t e1 = clampIndex(hi.east, geo.cells_east - 1);
  const float res = geo.resolution_m;
  const float r2 = radius_m * radius_m;
  // Bound: the clipped bounding square of the circle.
  for (std::int32_t n = n0; n <= n1; ++n) {
    for (std::int32_t e = e0; e <= e1; ++e) {
      const CellCoord c{n, e};
      if (!isObstacle(grid.cell(c).label)) continue;
      // Nearest point of the cell square to the centre.
      const float cn0 = geo.origin_ne.x() + static_cast<float>(n) * res;
      const float ce0 = geo.origin_ne.y() + static_cast<float>(e) * res;
      const float qn = std::fmin(std::fmax(centre_ne.x(), cn0), cn0 + res);
      const float qe = std::fmin(std::fmax(centre_ne.y(), ce0), ce0 + res);
      const float dn = qn - centre_ne.x();
      const float de = qe - centre_ne.y();
      if (dn * dn + de * de < r2) return false;
    }
  }
  return true;
}

float cameraHeadingToward(const Vec2f& from_ne, const Vec2f& to_ne, CameraSide side) {
  return wrapPi(headingOf(to_ne - from_ne) - cameraAxisBearingRad(side));
}

ViewParamsError ViewpointGenerator::configure(const ViewParams& params) {
  const ViewParamsError e = validate(params);
  if (e == ViewParamsError::ok) {
    params_ = params;
    configured_ = true;
  }
  return e;
}

bool ViewpointGenerator::checkValidity(const Grid& grid, const Viewpoint& vp,
                                       DiscardReason& reason) const {
  const GridGeometry& geo = grid.geometry();
  const float r = params_.vehicle_radius_m;
  const Vec2f rel = vp.position_ne - geo.origin_ne;
  const Vec2f size = geo.sizeM();
  if (!isFinite(vp.position_ne) || rel.x() < r || rel.y() < r || rel.x() > size.x() - r ||
      rel.y() > size.y() - r) {
    reason = DiscardReason::outside_box;
    return false;
  }
  const CellCoord centre = geo.cellOf(vp.position_ne);
  if (grid.label(centre) != CellLabel::empty ||
      grid.cell(centre).empty_count < params_.min_water_observations) {
    reason = DiscardReason::centre_not_empty;
    return false;
  }
  if (!circleClearOfObstacles(grid, vp.position_ne, r)) {
    reason = DiscardReason::collision;
    return false;
  }
  if (!lineOfSightClear(grid, vp.position_ne, vp.target)) {
    reason = DiscardReason::no_line_of_sight;
    return false;
  }
  return true;
}

void ViewpointGenerator::resetBuckets(Buckets& b, const GridGeometry& geo) const {
  const std::int32_t radius_cells =
      static_cast<std::int32_t>(std::ceil(params_.merge_radius_m / geo.resolution_m));
  b.side_cells = radius_cells > 2 ? radius_cells : 2;
  b.count_north = (geo.cells_north + b.side_cells - 1) / b.side_cells;
  b.count_east = (geo.cells_east + b.side_cells - 1) / b.side_cells;
  const std::size_t count = static_cast<std::size_t>(b.count_north * b.count_east);
  for (std::size_t i = 0; i < count && i < kMaxBuckets; ++i) b.head[i] = -1;
}

std::size_t ViewpointGenerator::bucketOf(const Buckets& b, const GridGeometry& geo,
                                         const Vec2f& p_ne) const {
  // Clamping keeps points outside the box (discarded ones) in the edge buckets; clamping is
  // monotone, so two points within the merge radius still land in adjacent buckets.
  const CellCoord c = geo.cellOf(p_ne);
  const std::int32_t bn = clampIndex(c.north / b.side_cells - (c.north < 0 ? 1 : 0), b.count_north - 1);
  const std::int32_t be = clampIndex(c.east / b.side_cells - (c.east < 0 ? 1 : 0), b.count_east - 1);
  return static_cast<std::size_t>(bn * b.count_east + be);
}

template <typename Set, typename Get>
std::int32_t ViewpointGenerator::findMerge(const Buckets& b, const GridGeometry& geo,
                                           const Set& set, Get get, const Viewpoint& vp) const {
  const std::size_t home = bucketOf(b, geo, vp.position_ne);
  const std::int32_t bn = static_cast<std::int32_t>(home) / b.count_east;
  const std::int32_t be = static_cast<std::int32_t>(home) % b.count_east;
  const float r2 = params_.merge_radius_m * params_.merge_radius_m;
  for (std::int32_t dn = -1; dn <= 1; ++dn) {
    for (std::int32_t de = -1; de <= 1; ++de) {
      const std::int32_t n = bn + dn;
      const std::int32_t e = be + de;
      if (n < 0 || e < 0 || n >= b.count_north || e >= b.count_east) continue;
      std::int16_t j = b.head[static_cast<std::size_t>(n * b.count_east + e)];
      // Bound: a list holds distinct indices of `set`, at most set.size() of them.
      for (std::size_t guard = 0; j >= 0 && guard < set.size(); ++guard) {
        const Viewpoint& k = get(set[static_cast<std::size_t>(j)]);
        if (k.kind == vp.kind && k.structure == vp.structure &&
            (k.position_ne - vp.position_ne).squaredNorm() <= r2 &&
            std::fabs(wrapPi(k.heading_rad - vp.heading_rad)) <= params_.merge_max_heading_rad) {
          return j;
        }
        j = b.next[static_cast<std::size_t>(j)];
      }
    }
  }
  return -1;
}

void ViewpointGenerator::discard(const GridGeometry& geo, const Viewpoint& vp,
                                 DiscardReason reason) {
  ++stats_.discarded[static_cast<std::size_t>(reason)];
  auto get = [](const DiscardedViewpoint& d) -> const Viewpoint& { return d.viewpoint; };
  const std::int32_t j = findMerge(discarded_buckets_, geo, discarded_, get, vp);
  if (j >= 0) {
    Viewpoint& k = discarded_[static_cast<std::size_t>(j)].viewpoint;
    if (k.merged_count < 0xFFFF) ++k.merged_count;
    return;
  }
  const std::size_t index = discarded_.size();
  if (!discarded_.push_back(DiscardedViewpoint{vp, reason})) {
    ++stats_.discarded_dropped;
    return;
  }
  const std::size_t b = bucketOf(discarded_buckets_, geo, vp.position_ne);
  discarded_buckets_.next[index] = discarded_buckets_.head[b];
  discarded_buckets_.head[b] = static_cast<std::int16_t>(index);
}

bool ViewpointGenerator::besideViewedFace(const Grid& grid, const CellCoord& target,
                                          const Vec2f& normal_ne) const {
  if (!(params_.viewed_layer_m > 0.0f)) return false;
  const GridGeometry& geo = grid.geometry();
  const Vec2f target_c = geo.centreOf(target);
  const float step_m = 0.5f * geo.resolution_m;
  // Bound: viewed_layer_m <= camera_max_range_m (validate); one cell each way per step.
  const std::int32_t steps = static_cast<std::int32_t>(params_.viewed_layer_m / step_m);
  for (std::int32_t j = 1; j <= steps; ++j) {
    const Vec2f offset = (step_m * static_cast<float>(j)) * normal_ne;
    for (const CellCoord c : {geo.cellOf(target_c + offset), geo.cellOf(target_c - offset)}) {
      if (c != target && geo.inBounds(c) && grid.cell(c).label == CellLabel::viewed) return true;
    }
  }
  return false;
}

void ViewpointGenerator::consider(const Grid& grid, Viewpoint& vp, ViewpointSet& out) {
  const GridGeometry& geo = grid.geometry();
  const Vec2f target_c = geo.centreOf(vp.target);
  const NormalResult nr = estimateSurfaceNormal(grid, vp.target, params_.normal_depth_cells);
  if (nr.status != NormalStatus::ok) {
    vp.position_ne = target_c;
    vp.heading_rad = 0.0f;
    discard(geo, vp, DiscardReason::no_normal);
    return;
  }
  if (vp.kind == ViewpointKind::camera && besideViewedFace(grid, vp.target, nr.normal_ne)) {
    ++stats_.camera_viewed_layer_skipped;
    return;
  }
  const float standoff =
      vp.kind == ViewpointKind::range ? params_.range_standoff_m : params_.camera_standoff_m;
  vp.normal_ne = nr.normal_ne;
  vp.position_ne = target_c + standoff * nr.normal_ne;
  vp.heading_rad = cameraHeadingToward(vp.position_ne, target_c, params_.camera_side);
  DiscardReason reason = DiscardReason::no_normal;
  if (!checkValidity(grid, vp, reason)) {
    // Alternatives, in order, each at the same standoff; the first valid one stands in:
    // - any viewpoint (VIEW-24): the opposite normal. Missed detections mark the inside of a
    //   structure as water, and a face the vehicle has not flown past has little water evidence
    //   outside, so the region growth can lean inwards and put the viewpoint in the structure;
    //   the opposite side keeps a camera view square.
    // - a range viewpoint (VIEW-23): directions turned from the normal, nearest first. The sonar
    //   need not look square, only see the target; without them a frontier whose normal points
    //   into unknown water (the end of the only face seen so far) yields no range viewpoint, and
    //   the mission ends with the rest of the structure never explored.
    auto tryDirection = [&](const Vec2f& dir) {
      Viewpoint alt = vp;
      alt.position_ne = target_c + standoff * dir;
      alt.heading_rad = cameraHeadingToward(alt.position_ne, target_c, params_.camera_side);
      DiscardReason alt_reason = DiscardReason::no_normal;
      if (!checkValidity(grid, alt, alt_reason)) return false;
      vp = alt;
      return true;
    };
    bool rescued = tryDirection(-nr.normal_ne);
    if (rescued) {
      vp.normal_ne = -nr.normal_ne;
      ++stats_.flipped;
    }
    if (!rescued && vp.kind == ViewpointKind::range) {
      constexpr float kTurnsRad[] = {degToRad(30.0f),  degToRad(-30.0f), degToRad(60.0f),
                                     degToRad(-60.0f), degToRad(90.0f),  degToRad(-90.0f)};
      for (const float turn : kTurnsRad) {  // bound: six tries
        const float c = std::cos(turn), s = std::sin(turn);
        rescued = tryDirection(Vec2f(c * nr.normal_ne.x() - s * nr.normal_ne.y(),
                                     s * nr.normal_ne.x() + c * nr.normal_ne.y()));
        if (rescued) {
          ++stats_.range_turned;
          break;
        }
      }
    }
    if (!rescued) {
      discard(geo, vp, reason);
      return;
    }
  }
  auto get = [](const Viewpoint& v) -> const Viewpoint& { return v; };
  const std::int32_t j = findMerge(kept_buckets_, geo, out, get, vp);
  if (j >= 0) {
    Viewpoint& k = out[static_cast<std::size_t>(j)];
    if (k.merged_count < 0xFFFF) ++k.merged_count;
    ++stats_.merged;
    return;
  }
  const std::size_t index = out.size();
  if (!out.push_back(vp)) {
    ++stats_.dropped_capacity;
    capacity_reached_ = true;
    return;
  }
  const std::size_t b = bucketOf(kept_buckets_, geo, vp.position_ne);
  kept_buckets_.next[index] = kept_buckets_.head[b];
  kept_buckets_.head[b] = static_cast<std::int16_t>(index);
}

GenerateStatus ViewpointGenerator::generate(const Grid& grid, const ObjectMap& objects,
                                            ViewpointSet& out) {
  out.clear();
  discarded_.clear();
  stats_ = GenerateStats{};
  capacity_reached_ = false;
  if (!configured_) return GenerateStatus::not_configured;
  if (!grid.configured()) return GenerateStatus::grid_not_configured;
  const GridGeometry& geo = grid.geometry();
  const GridGeometry& ogeo = objects.geometry();
  if (ogeo.cells_north != geo.cells_north || ogeo.cells_east != geo.cells_east ||
      ogeo.resolution_m != geo.resolution_m || ogeo.origin_ne != geo.origin_ne) {
    return GenerateStatus::map_mismatch;
  }
  if (objects.gridRevision() != grid.revision()) return GenerateStatus::map_stale;
  resetBuckets(kept_buckets_, geo);
  resetBuckets(discarded_buckets_, geo);


  const std::int32_t cells = geo.cellCount();
  // VIEW-27's reach in cells (0: off), fixed for the pass.
  const std::int32_t reach_cells =
      static_cast<std::int32_t>(params_.fragment_reach_m / geo.resolution_m + 1.0e-3f);
  // Bound: one pass over the box; per cell a bounded amount of work (see the header).
  for (std::int32_t i = 0; i < cells; ++i) {
    const CellLabel label = grid.cell(i).label;
    if (label != CellLabel::occplane && label != CellLabel::occupied) continue;
    const CellCoord c = geo.coordOf(i);
    Viewpoint vp;
    vp.target = c;
    if (label == CellLabel::occplane) {
      // Range: an occplane cell beside an obstacle cell; it serves that obstacle's structure.
      const AnchorSearch a = findRangeAnchor(grid, objects, c, 1, vp);
      if (a == AnchorSearch::no_obstacle) continue;
      ++stats_.range_candidates;
      if (a == AnchorSearch::no_usable_structure) {
        ++stats_.skipped_no_structure;
        continue;
      }
    } else {
      // Camera: a surface cell (4-neighbour empty) at the edge of the camera's coverage, or any
      // surface cell of a structure the camera has not seen yet.
      if (!hasNeighbourLabelled4(grid, c, CellLabel::empty)) continue;
      const std::uint16_t id = objects.structureOf(c);
      const Structure* s = objects.find(id);
      const bool untouched = s == nullptr || !s->hasViewedCells();
      if (!untouched && !hasNeighbourLabelled8(grid, c, CellLabel::viewed)) continue;
      ++stats_.camera_candidates;
      // VIEW-27 (off by default): a fragment too small to be a structure, within
      // fragment_reach_m of one, is a piece of that structure's face. Beams that graze a face
      // clear cells of it, so a face seen only along its length is mapped as a few cells apart
      // from the rest (harsh single-block seed 166: two cells of the east face, its only trace;
      // skipped, the mission ended complete with that face unseen, coverage 0.94).
      CellCoord anchor = c;
      std::uint16_t owner = id;
      if (!usableStructure(objects, id)) {
        owner = reach_cells > 0 ? usableStructureNear(grid, objects, c, reach_cells, anchor)
                                : kNoStructure;
      }
      if (owner == kNoStructure) {
        ++stats_.skipped_no_structure;
        continue;
      }
      if (owner != id) ++stats_.camera_fragments;
      vp.kind = ViewpointKind::camera;
      vp.anchor = anchor;  // a cell of the structure served (the fragment's is none's)
      vp.structure = owner;
    }
    consider(grid, vp, out);
  }

  // Fallback: a structure that still has unviewed surface cells but no valid camera viewpoint
  // on its camera frontier gets candidates from all its unviewed surface cells (VIEW-22).
  StructureMask stuck{};
  for (std::size_t id = 0; id < stuck.size(); ++id) stuck[id] = true;
  for (const Viewpoint& v : out) {
    if (v.kind == ViewpointKind::camera && v.structure < stuck.size()) stuck[v.structure] = false;
  }
  appendFallback(grid, objects, stuck, out);
  return capacity_reached_ ? GenerateStatus::capacity_reached : GenerateStatus::ok;
}

bool ViewpointGenerator::usableStructure(const ObjectMap& objects, std::uint16_t id) const {
  const Structure* s = objects.find(id);
  return s != nullptr && !s->ignored && s->area_m2 >= params_.min_structure_area_m2;
}

std::uint16_t ViewpointGenerator::usableStructureNear(const Grid& grid, const ObjectMap& objects,
                                                     const CellCoord& c, std::int32_t reach,
                                                     CellCoord& cell) const {
  for (std::int32_t dn = -reach; dn <= reach; ++dn) {  // bound: (2 reach + 1)^2 cells
    for (std::int32_t de = -reach; de <= reach; ++de) {
      const CellCoord nb{c.north + dn, c.east + de};
      if (!grid.geometry().inBounds(nb) || !isObstacle(grid.label(nb))) continue;
      const std::uint16_t id = objects.structureOf(nb);
      if (!usableStructure(objects, id)) continue;
      cell = nb;
      return id;
    }
  }
  return kNoStructure;
}

ViewpointGenerator::AnchorSearch ViewpointGenerator::findRangeAnchor(
    const Grid& grid, const ObjectMap& objects, const CellCoord& c, std::int32_t ring,
    Viewpoint& vp) const {
  // Only the cells at Chebyshev distance `ring` from c (1: the 8-neighbours).
  AnchorSearch result = AnchorSearch::no_obstacle;
  for (std::int32_t dn = -ring; dn <= ring; ++dn) {  // bound: (2 ring + 1)^2 cells
    for (std::int32_t de = -ring; de <= ring; ++de) {
      if (dn != -ring && dn != ring && de != -ring && de != ring) continue;
      const CellCoord nb{c.north + dn, c.east + de};
      if (!isObstacle(grid.label(nb))) continue;
      result = AnchorSearch::no_usable_structure;
      const std::uint16_t id = objects.structureOf(nb);
      if (!usableStructure(objects, id)) continue;
      vp.anchor = nb;
      vp.structure = id;
      vp.kind = ViewpointKind::range;
      return AnchorSearch::found;
    }
  }
  return result;
}

std::uint32_t ViewpointGenerator::appendWideRangeFrontier(const Grid& grid,
                                                         const ObjectMap& objects,
                                                         ViewpointSet& out) {
  if (!configured_ || !grid.configured() || objects.gridRevision() != grid.revision()) return 0;
  const GridGeometry& geo = grid.geometry();
  const std::size_t before = out.size();
  const std::int32_t cells = geo.cellCount();
  // Bound: one pass over the box, bounded work per candidate (as generate()).
  for (std::int32_t i = 0; i < cells; ++i) {
    const CellLabel label = grid.cell(i).label;
    if (label != CellLabel::occplane && label != CellLabel::unseen) continue;
    const CellCoord c = geo.coordOf(i);
    Viewpoint vp;
    vp.target = c;
    if (label == CellLabel::occplane) {
      // Cells beside an obstacle were generate()'s candidates already.
      if (findRangeAnchor(grid, objects, c, 1, vp) != AnchorSearch::no_obstacle) continue;
      if (findRangeAnchor(grid, objects, c, 2, vp) != AnchorSearch::found) continue;
      ++stats_.range_wide_candidates;
    } else {
      // A structure that runs on into cells no beam has reached: the unseen cells beside it
      // that touch mapped water are where the sonar must look next. Unseen cells behind a wall
      // touch no water and are left to the occplane frontier.
      if (!hasNeighbourLabelled4(grid, c, CellLabel::empty)) continue;
      if (findRangeAnchor(grid, objects, c, 1, vp) != AnchorSearch::found) continue;
      ++stats_.range_unseen_candidates;
    }
    consider(grid, vp, out);
  }
  const std::uint32_t added = static_cast<std::uint32_t>(out.size() - before);
  stats_.range_wide_kept += added;
  return added;
}

std::uint32_t ViewpointGenerator::appendFallback(const Grid& grid, const ObjectMap& objects,
                                                const StructureMask& stuck, ViewpointSet& out) {
  if (!configured_ || !grid.configured() || objects.gridRevision() != grid.revision()) return 0;
  const GridGeometry& geo = grid.geometry();
  const std::size_t before = out.size();
  const std::int32_t cells = geo.cellCount();
  // Bound: one pass over the box, bounded work per candidate (as generate()).
  for (std::int32_t i = 0; i < cells; ++i) {
    if (grid.cell(i).label != CellLabel::occupied) continue;
    const CellCoord c = geo.coordOf(i);
    const std::uint16_t id = objects.structureOf(c);
    if (id >= stuck.size() || !stuck[id]) continue;
    if (!usableStructure(objects, id)) continue;
    if (!objects.find(id)->hasViewedCells()) continue;  // untouched: generate() tried all its cells
    if (!hasNeighbourLabelled4(grid, c, CellLabel::empty)) continue;
    if (hasNeighbourLabelled8(grid, c, CellLabel::viewed)) continue;  // frontier: tried already
    ++stats_.camera_fallback_candidates;
    Viewpoint vp;
    vp.target = c;
    vp.kind = ViewpointKind::camera;
    vp.anchor = c;
    vp.structure = id;
    consider(grid, vp, out);
  }
  const std::uint32_t added = static_cast<std::uint32_t>(out.size() - before);
  stats_.camera_fallback_kept += added;
  return added;
}

}  // namespace uvp
