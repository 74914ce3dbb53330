#include "firmware/core/mission/explorer.hpp"

#include <algorithm>
#include <cmath>

namespace uvp {

float headingWithinReach(float arrival_rad, float bearing_rad, float reach_rad) {
  if (!std::isfinite(arrival_rad) || !std::isfinite(bearing_rad) || !std::isfinite(reach_rad)) {
    return arrival_rad;
  }
  const float reach = std::min(std::max(reach_rad, 0.0f), kPi);
  const float off_bow = wrapPi(bearing_rad - arrival_rad);
  const float turn = off_bow > reach ? off_bow - reach : (off_bow < -reach ? off_bow + reach : 0.0f);
  return wrapPi(arrival_rad + turn);
}

const char* describe(ExplorerActivity a) {
  switch (a) {
    case ExplorerActivity::idle: return "idle";
    case ExplorerActivity::initial_scan: return "initial_scan";
    case ExplorerActivity::holding: return "holding";
    case ExplorerActivity::searching: return "searching";
    case ExplorerActivity::range_flight: return "range_flight";
    case ExplorerActivity::camera_flight: return "camera_flight";
    case ExplorerActivity::run_approach: return "run_approach";
    case ExplorerActivity::run_line: return "run_line";
    case ExplorerActivity::run_exit: return "run_exit";
    case ExplorerActivity::dwelling: return "dwelling";
    case ExplorerActivity::complete: return "complete";
  }
  return "invalid activity";
}

const char* describe(ExplorerError e) {
  switch (e) {
    case ExplorerError::ok: return "ok";
    case ExplorerError::bad_box: return "bounding box refused (see the grid error)";
    case ExplorerError::bad_depth: return "depth must be finite and > 0";
    case ExplorerError::bad_sonar:
      return "sonar: need 0 <= min_range < max_range, step > 0, 0 < sector <= 360 deg";
    case ExplorerError::bad_camera:
      return "camera: need 0 < hfov <= 180 deg, 0 <= min_range < max_range, frame period > 0";
    case ExplorerError::bad_vehicle:
      return "vehicle: radius, max speed and max yaw rate must be finite and > 0";
    case ExplorerError::bad_tuning:
      return "tuning: the fresh-return guard needs a finite range, finite clearance, lookahead and "
             "unmapped distance >= 0, and age and hold limit > 0; the run pivot turn and the "
             "range arrival reach must be finite and >= 0; the risk map needs 0 <= gain <= 1000, "
             "influence > 0 and 0 <= camera weight <= 100; the viewed layer distance must lie "
             "in [0, camera range]; the inspection speed must be finite and >= 0, its heading "
             "band in [0, pi]; the long-way turn's limit must lie in [0, 2 pi] and its time weight "
             "be finite and >= 0";
    case ExplorerError::not_configured: return "mission not configured";
  }
  return "invalid error code";
}

namespace {

bool positiveFinite(float v) { return std::isfinite(v) && v > 0.0f; }

ExplorerError checkSpec(const MissionSpec& s) {
  if (!positiveFinite(s.depth_m)) return ExplorerError::bad_depth;
  const SonarParams& so = s.sonar;
  if (!std::isfinite(so.min_range_m) || so.min_range_m < 0.0f || !positiveFinite(so.max_range_m) ||
      so.min_range_m >= so.max_range_m || !positiveFinite(so.step_rad) ||
      !positiveFinite(so.sector_rad) || so.sector_rad > kTwoPi ||
      !positiveFinite(so.beam_width_rad)) {
    return ExplorerError::bad_sonar;
  }
  const CameraParams& c = s.camera;
  if (!positiveFinite(c.hfov_rad) || c.hfov_rad > kPi || !std::isfinite(c.min_range_m) ||
      c.min_range_m < 0.0f || !positiveFinite(c.max_range_m) || c.min_range_m >= c.max_range_m ||
      c.frame_period_us <= 0) {
    return ExplorerError::bad_camera;
  }
  const VehicleParams& v = s.vehicle;
  if (!positiveFinite(v.radius_m) || !positiveFinite(v.max_speed_mps) ||
      !positiveFinite(v.max_yaw_rate_rad_s)) {
    return ExplorerError::bad_vehicle;
  }
  return ExplorerError::ok;
}

// Closest point of segment [a, b] to p.
Vec2f closestOnSegment(const Vec2f& a, const Vec2f& b, const Vec2f& p) {
  const Vec2f ab = b - a;
  const float len2 = ab.squaredNorm();
  if (len2 <= 0.0f) return a;
  const float t = std::min(1.0f, std::max(0.0f, (p - a).dot(ab) / len2));
  return a + t * ab;
}

}  // namespace

ExplorerError Explorer::configure(const MissionSpec& spec, GridConfigError& grid_error) {
  grid_error = GridConfigError::ok;
  const ExplorerError spec_error = checkSpec(spec);
  if (spec_error != ExplorerError::ok) return spec_error;
  if (!std::isfinite(tuning_.fresh_return_range_m) ||
      !std::isfinite(tuning_.fresh_return_clearance_m) || tuning_.fresh_return_clearance_m < 0.0f ||
      !std::isfinite(tuning_.fresh_return_lookahead_m) || tuning_.fresh_return_lookahead_m < 0.0f ||
      !std::isfinite(tuning_.fresh_return_unmapped_m) || tuning_.fresh_return_unmapped_m < 0.0f ||
      tuning_.fresh_return_age_us <= 0 || tuning_.fresh_return_hold_limit_us <= 0 ||
      !std::isfinite(tuning_.run_pivot_turn_rad) || tuning_.run_pivot_turn_rad < 0.0f ||
      !std::isfinite(tuning_.range_target_off_bow_rad) || tuning_.range_target_off_bow_rad < 0.0f ||
      !std::isfinite(tuning_.inspection_speed_mps) || tuning_.inspection_speed_mps < 0.0f ||
      !(tuning_.inspection_heading_rad >= 0.0f && tuning_.inspection_heading_rad <= kPi) ||
      !(tuning_.long_turn_max_rad >= 0.0f && tuning_.long_turn_max_rad <= kTwoPi) ||
      !(tuning_.long_turn_time_weight >= 0.0f && std::isfinite(tuning_.long_turn_time_weight))) {
    return ExplorerError::bad_tuning;
  }
  GridGeometry geometry;
  grid_error = GridGeometry::make(spec.box_origin_ne, spec.box_size_ne, spec.resolution_m, geometry);
  if (grid_error != GridConfigError::ok) return ExplorerError::bad_box;

  // Unit parameters derived from the spec, validated before anything changes.
  MapperParams mapper = tuning_.mapper;
  mapper.sonar = spec.sonar;
  mapper.mission_depth_m = spec.depth_m;
  ViewParams view = tuning_.view;
  view.camera_side = spec.camera.side;
  view.vehicle_radius_m = spec.vehicle.radius_m + tuning_.safety_margin_m;
  view.camera_min_range_m = spec.camera.min_range_m;
  view.camera_max_range_m = spec.camera.max_range_m;
  view.camera_standoff_m = std::min(std::max(view.camera_standoff_m, spec.camera.min_range_m),
                                    spec.camera.max_range_m);
  if (const ViewParamsError e = validate(view); e != ViewParamsError::ok) {
    // The layer distance and the fragment reach are the tuning's; the rest follows the camera
    // of the MissionSpec.
    return e == ViewParamsError::viewed_layer_out_of_range ||
                   e == ViewParamsError::fragment_reach_out_of_range
               ? ExplorerError::bad_tuning
               : ExplorerError::bad_camera;
  }
  RiskParams risk = tuning_.risk;
  risk.vehicle_radius_m = spec.vehicle.radius_m + tuning_.safety_margin_m;
  risk.camera_axis_rad = cameraAxisBearingRad(spec.camera.side);  // PLAN-24: the vehicle's camera
  risk.camera_range_m = spec.camera.max_range_m;
  LosParams los = tuning_.los;
  los.max_speed_mps = std::min(los.max_speed_mps, spec.vehicle.max_speed_mps);
  los.min_speed_mps = std::min(los.min_speed_mps, los.max_speed_mps);
  SectorParams sector = tuning_.sector;
  sector.max_range_m = spec.sonar.max_range_m;
  sector.sector_rad = spec.sonar.sector_rad;

  // Face runs (MIS-18) fly at the viewpoints' stand-off and turn beyond the camera's range.
  // The tuning's own fields first (gap, band, face lengths, square corners: bad_tuning), then
  // those the camera decides.
  if (validate(tuning_.face_run) != FaceRunParamsError::ok) return ExplorerError::bad_tuning;
  FaceRunParams face_run = tuning_.face_run;
  face_run.standoff_m = view.camera_standoff_m;
  face_run.lead_m = los.lookahead_m + 0.5f;  // straight before the LOS starts cutting the corner
  face_run.pivot_distance_m = spec.camera.max_range_m + 0.7f;  // 0.7 m for the drift
  face_run.pivot_clearance_m = spec.camera.max_range_m;
  face_run.line_clearance_m = std::min(face_run.line_clearance_m, face_run.standoff_m);
  if (validate(face_run) != FaceRunParamsError::ok) return ExplorerError::bad_camera;

  grid_error = grid_.configure(geometry);
  if (grid_error != GridConfigError::ok) return ExplorerError::bad_box;
  if (mapper_.configure(mapper, grid_) != MapperConfigError::ok) return ExplorerError::bad_sonar;
  fresh_filter_ = mapper_.filter();
  fresh_filter_.resetCounters();
  if (generator_.configure(view) != ViewParamsError::ok) return ExplorerError::bad_camera;
  if (nbv_.configure(tuning_.nbv) != NbvParamsError::ok) return ExplorerError::bad_vehicle;
  // The radius was checked with the vehicle: a refusal here is the tuning's (gain, influence,
  // camera weight).
  if (risk_.setParams(risk) != RiskMapError::ok) return ExplorerError::bad_tuning;
  if (planner_.setParams(tuning_.rrt) != RrtStatus::ok) return ExplorerError::bad_vehicle;
  if (los_.setParams(los) != LosError::ok) return ExplorerError::bad_vehicle;
  los_.setTurnAdvisor(this);
  tuning_.sector = sector;
  tuning_.view = view;
  tuning_.face_run = face_run;

  nbv_.reset();
  planner_.forgetSolution();
  los_.stop();
  (void)risk_.refresh(grid_);  // cannot fail: the grid is configured
  (void)objects_.refresh(grid_, view.min_structure_area_m2);
  viewpoints_.clear();
  flown_path_.clear();

  spec_ = spec;
  configured_ = true;
  phase_ = ExplorerPhase::searching;
  motion_ = Motion::initial_scan;
  has_target_ = false;
  target_is_search_ = false;
  replanning_ = false;
  run_active_ = false;
  run_earlier_flights_ = 0;
  recent_run_count_ = 0;
  next_recent_run_ = 0;
  pivot_count_ = 0;
  next_pivot_ = 0;
  search_done_ = false;
  search_visited_.fill(0);
  have_last_step_ = false;
  activity_ = ExplorerActivity::idle;
  scan_turned_rad_ = 0.0f;
  arrival_heading_rad_ = NAN;
  structures_total_ = 0;
  structures_done_ = 0;
  seed_ = spec.seed;
  counters_ = ExplorerCounters{};
  sector_centre_rad_ = 0.0f;
  fresh_count_ = 0;
  next_fresh_ = 0;
  fresh_holding_ = false;
  return ExplorerError::ok;
}

void Explorer::addBeam(const Beam& beam) {
  if (!configured_) return;
  ++counters_.beams_added;
  noteFreshReturn(beam);
  (void)mapper_.integrateBeam(beam);  // every outcome is counted by the mapper
}

void Explorer::noteFreshReturn(const Beam& beam) {
  if (!beam.detected || !(beam.range_m <= tuning_.fresh_return_range_m)) return;
  // The mapper's filter and projection, so the guard and the map agree on where a return is.
  ProjectedBeam pb;
  if (fresh_filter_.apply(beam, pb) != BeamVerdict::accepted) return;
  fresh_returns_[next_fresh_] = FreshReturn{pb.hit_ne, beam.ping_time_us};
  next_fresh_ = (next_fresh_ + 1) % kFreshReturns;
  fresh_count_ = std::min(fresh_count_ + 1, kFreshReturns);
  ++counters_.fresh_returns;
}

bool Explorer::freshReturnsAhead(TimeUs now_us, const Pose2& pose) const {
  const Vec2f bow = headingVector(pose.yaw_rad);
  const float length_m = tuning_.fresh_return_lookahead_m;
  const Vec2f run_end = pose.position_ne + length_m * bow;
  const float reach_m = spec_.vehicle.radius_m + tuning_.fresh_return_clearance_m;
  std::uint32_t in_the_way = 0;
  for (std::size_t i = 0; i < fresh_count_; ++i) {  // bound: kFreshReturns
    const FreshReturn& f = fresh_returns_[i];
    if (now_us - f.ping_us > tuning_.fresh_return_age_us) continue;
    const Vec2f rel = f.hit_ne - pose.position_ne;
    const float along = rel.dot(bow);
    if (along <= 0.0f) continue;  // abeam or behind: moving on does not bring the vehicle closer
    // A return on an obstacle the map has is the planner's business (its paths keep the
    // vehicle circle and margin clear of it); only the walls the map does not show count.
    if (risk_.clearanceM(f.hit_ne) <= tuning_.fresh_return_unmapped_m) continue;
    // Distance from the return to the run: to its line beside it, to its end beyond it.
    const float off = along <= length_m ? std::fabs(rel.x() * bow.y() - rel.y() * bow.x())
                                        : (f.hit_ne - run_end).norm();
    if (off < reach_m && ++in_the_way >= tuning_.fresh_return_min_count) return true;
  }
  return false;
}

void Explorer::addBeams(const Beam* beams, std::size_t count) {
  if (!configured_ || beams == nullptr) return;
  counters_.beams_added += count;
  for (std::size_t i = 0; i < count; ++i) noteFreshReturn(beams[i]);  // bound: count
  (void)mapper_.integrateBeams(beams, count);  // the same outcomes and counts as one by one
}

void Explorer::step(TimeUs now_us, const NavState& nav, std::uint32_t planner_iterations,
                    ExplorerOutput& out) {
  out = ExplorerOutput{};
  if (!configured_) return;
  ++counters_.steps;
  const Pose2 pose = nav.pose2();
  if (!have_last_step_) {
    have_last_step_ = true;
    last_step_us_ = now_us;
    next_view_cycle_us_ = now_us;
    next_camera_frame_us_ = now_us;
    hold_heading_rad_ = pose.yaw_rad;
    scan_last_yaw_rad_ = pose.yaw_rad;
  }
  const float dt_s = std::min(1.0f, std::max(1e-3f, static_cast<float>(now_us - last_step_us_) * 1e-6f));
  last_step_us_ = now_us;

  // Camera: the footprint of every frame taken near mission depth.
  if (now_us >= next_camera_frame_us_) {
    if (std::fabs(nav.depth_m - spec_.depth_m) <= tuning_.camera_depth_tolerance_m) {
      (void)mapper_.markCameraFootprint(pose, spec_.camera);
      ++counters_.camera_frames;
    }
    next_camera_frame_us_ += spec_.camera.frame_period_us;
    if (next_camera_frame_us_ <= now_us) next_camera_frame_us_ = now_us + spec_.camera.frame_period_us;
  }

  if (phase_ != ExplorerPhase::complete && now_us >= next_view_cycle_us_) {
    viewCycle(now_us, pose);
    next_view_cycle_us_ = now_us + tuning_.view_period_us;
  }
  updateMotion(now_us, pose, planner_iterations, dt_s, out);
  fillStatus(out);
  activity_ = classifyActivity(pose);
}

ExplorerActivity Explorer::classifyActivity(const Pose2& pose) const {
  if (phase_ == ExplorerPhase::complete) return ExplorerActivity::complete;
  switch (motion_) {
    case Motion::initial_scan: return ExplorerActivity::initial_scan;
    case Motion::dwelling: return ExplorerActivity::dwelling;
    case Motion::hold:
    case Motion::planning: return ExplorerActivity::holding;
    case Motion::following: break;
  }
  if (target_is_search_) return ExplorerActivity::searching;
  if (!run_active_) {
    return target_.kind == ViewpointKind::camera ? ExplorerActivity::camera_flight
                                                 : ExplorerActivity::range_flight;
  }
  const RunLineCoords c = runLineCoords(pose.position_ne);
  if (c.along_m > c.length_m) return ExplorerActivity::run_exit;
  const bool along_line =
      std::fabs(wrapPi(pose.yaw_rad - face_run_.heading_rad)) <= tuning_.aligned_heading_rad;
  return c.along_m >= 0.0f && c.off_m <= kOnRunLineM && along_line ? ExplorerActivity::run_line
                                                                  : ExplorerActivity::run_approach;
}

Explorer::RunLineCoords Explorer::runLineCoords(const Vec2f& p_ne) const {
  const Vec2f along = headingVector(face_run_.heading_rad);
  const Vec2f rel = p_ne - face_run_.line_start_ne;
  RunLineCoords c;
  c.along_m = rel.dot(along);
  c.length_m = (face_run_.line_end_ne - face_run_.line_start_ne).dot(along);
  c.off_m = std::fabs(rel.x() * along.y() - rel.y() * along.x());
  return c;
}

void Explorer::viewCycle(TimeUs now_us, const Pose2& pose) {
  ++counters_.view_cycles;
  (void)objects_.refresh(grid_, tuning_.view.min_structure_area_m2);  // capacity: counted inside
  bool refreshed = false;
  (void)risk_.refreshIfChanged(grid_, refreshed);  // grid is configured: cannot fail
  if (refreshed && motion_ == Motion::following && !flownPathStillValid(pose)) {
    ++counters_.paths_invalidated;
    replanning_ = false;
    los_.stop();
    motion_ = Motion::hold;
    if (has_target_) startPlanning(now_us, pose);
  }
  if (run_active_ && motion_ == Motion::following && !replanning_) extendFaceRun(pose);
  (void)generator_.generate(grid_, objects_, viewpoints_);  // capacity: counted in stats()
  // Viewpoints in water the vehicle cannot get to (inside a structure, behind a gap narrower
  // than the vehicle) are dropped before anyone plans to them (MIS-11): a plan there could only
  // fail after its whole iteration budget, with the vehicle waiting.
  if (!risk_.reachableKnown() || !risk_.reachable(pose.position_ne)) {
    (void)risk_.computeReachable(pose.position_ne);  // false only outside the box: all kept
  }
  // And through water the sonar has seen (MIS-17): labels change with every beam, so each cycle.
  (void)risk_.computeWaterReachable(pose.position_ne, grid_);  // false: unknown, all kept
  dropUnreachableViewpoints();
  // A structure without a fresh camera viewpoint -- all visited without resolving them, or all
  // dropped as unreachable -- is stuck: widen its candidates to every unviewed surface cell
  // (VIEW-22, MIS-05). The generator's own fallback cannot see the second case, since a
  // viewpoint in sealed water is valid on the grid and only the risk map knows it is not
  // reachable; a mission once ended with a face never looked at for that reason.
  ViewpointGenerator::StructureMask stuck{};
  ViewpointGenerator::StructureMask has_fresh{};
  for (const Viewpoint& v : viewpoints_) {
    if (v.kind != ViewpointKind::camera || v.structure >= has_fresh.size()) continue;
    if (!nbv_.isTabu(v)) has_fresh[v.structure] = true;
  }
  bool any_stuck = false;
  for (const Structure& st : objects_.structures()) {
    // A structure the camera has seen whole has nothing for the fallback: skip its grid pass.
    if (st.ignored || st.id >= stuck.size() || has_fresh[st.id] || st.occupied_cells == 0) continue;
    stuck[st.id] = true;
    any_stuck = true;
  }
  if (any_stuck) {
    counters_.fallback_viewpoints += generator_.appendFallback(grid_, objects_, stuck, viewpoints_);
    dropUnreachableViewpoints();
  }
  // Nothing fresh left: before the mission ends, the frontier one cell away from a structure
  // (VIEW-25, MIS-14). Only now, so that the inspection itself is unchanged.
  bool any_fresh = false;
  for (const Viewpoint& v : viewpoints_) {
    if (!nbv_.isTabu(v)) {
      any_fresh = true;
      break;
    }
  }
  if (!any_fresh) {
    counters_.wide_frontier_viewpoints +=
        generator_.appendWideRangeFrontier(grid_, objects_, viewpoints_);
    dropUnreachableViewpoints();
  }
  // The generator's statistics cover this cycle's generate() and appends (VIEW-26).
  counters_.viewed_layer_skips += generator_.stats().camera_viewed_layer_skipped;

  // Structures with work left: those that still own a viewpoint.
  structures_total_ = 0;
  structures_done_ = 0;
  for (const Structure& s : objects_.structures()) {
    if (s.ignored) continue;
    ++structures_total_;
    bool work_left = false;
    for (const Viewpoint& v : viewpoints_) {
      if (v.structure == s.id) {
        work_left = true;
        break;
      }
    }
    if (!work_left) ++structures_done_;
  }

  const Vec2f* focus = has_target_ ? &target_.position_ne : nullptr;
  const SectorChoice sector = chooseSonarSector(grid_, pose, tuning_.sector, focus);
  sector_centre_rad_ = sector.centre_offset_rad;

  if (motion_ == Motion::initial_scan || motion_ == Motion::dwelling) return;
  chooseTarget(now_us, pose);
}

void Explorer::dropUnreachableViewpoints() {
  // MIS-11: viewpoints the vehicle cannot get to at all go. MIS-17: those it can get to only
  // through unseen cells go too, but only while a fresh viewpoint in its own water is left;
  // at the end of the inspection they are what remains to be looked at.
  bool fresh_in_water = false;
  for (std::size_t i = viewpoints_.size(); i-- > 0;) {  // bound: the set's size
    const Viewpoint& v = viewpoints_[i];
    if (!risk_.reachable(v.position_ne)) {
      viewpoints_.swapRemove(i);
      ++counters_.viewpoints_unreachable;
    } else if (!fresh_in_water && risk_.waterReachable(v.position_ne) && !nbv_.isTabu(v)) {
      fresh_in_water = true;
    }
  }
  if (!fresh_in_water) return;
  for (std::size_t i = viewpoints_.size(); i-- > 0;) {  // bound: the set's size
    if (!risk_.waterReachable(viewpoints_[i].position_ne)) {
      viewpoints_.swapRemove(i);
      ++counters_.viewpoints_beyond_water;
    }
  }
}

void Explorer::chooseTarget(TimeUs now_us, const Pose2& pose) {
  // MIS-18: a face run is flown to its end; a new choice half-way would turn within camera range.
  if (run_active_ && has_target_ && (motion_ == Motion::planning || motion_ == Motion::following)) {
    return;
  }
  const NbvResult choice = nbv_.select(pose, viewpoints_, objects_);
  if (choice.status == NbvStatus::chosen) {
    phase_ = ExplorerPhase::inspecting;
    // A kept choice is the same viewpoint re-validated on the new map; it may have crept a little
    // as the map grew. Re-plan only when it is far enough from where the flown plan leads.
    const bool moved = (choice.viewpoint.position_ne - planned_target_.position_ne).norm() >
                       tuning_.replan_target_shift_m;
    const bool new_target = !has_target_ || target_is_search_ || !choice.kept;
    target_ = choice.viewpoint;
    has_target_ = true;
    target_is_search_ = false;
    if (new_target) ++counters_.targets_chosen;
    if (new_target || moved || motion_ == Motion::hold) startPlanning(now_us, pose);
    return;
  }
  // No viewpoint left. Before the mission ends, the parts of the box the sonar has not seen
  // yet are searched (MIS-04): a structure found so far may be a fragment or an outlier blob
  // (harsh noise: a one-square-metre "structure" after the initial scan once ended a harbor
  // mission with nothing inspected), or there may be more than one structure.
  if (search_done_) {
    phase_ = ExplorerPhase::complete;
    has_target_ = false;
    replanning_ = false;
    los_.stop();
    motion_ = Motion::hold;
    return;
  }
  // Search the box. The structures lie inside it, so the vehicle visits the centre and then
  // the centres of the four quadrants, nearest first, skipping those whose surroundings the
  // sonar has already seen, until the sonar finds something (then viewpoints appear and the
  // inspection starts) or no search point is left.
  if (!target_is_search_) {
    Vec2f point;
    if (!nextSearchPoint(pose, point)) {
      search_done_ = true;  // every search point visited or already seen: nothing more to find
      return;
    }
    target_ = Viewpoint{};
    // The nearest valid point (an outlier cell may sit on the point itself).
    if (!findValidStart(point, target_.position_ne)) target_.position_ne = point;
    target_.heading_rad = headingOf(target_.position_ne - pose.position_ne);
    has_target_ = true;
    target_is_search_ = true;
    phase_ = ExplorerPhase::searching;
    startPlanning(now_us, pose);
  }
}

bool Explorer::nextSearchPoint(const Pose2& pose, Vec2f& point) {
  // Search points: the centres of a lattice of square tiles over the box, tiles of
  // search_spacing_m or larger so that there are at most kSearchTilesPerSide a side. The
  // nearest tile centre whose surroundings are still unseen enough (and which the vehicle can
  // reach) is the next; a tile handed out, or found already seen, is never offered again
  // (an unseen cell never becomes unseen again once observed). O(tiles * (2 r / res)^2).
  const GridGeometry& g = grid_.geometry();
  const Vec2f size = g.sizeM();
  const std::int32_t tn = searchTilesAlong(size.x()), te = searchTilesAlong(size.y());
  const Vec2f tile(size.x() / static_cast<float>(tn), size.y() / static_cast<float>(te));
  std::int32_t best = -1;
  float best_d = INFINITY;
  for (std::int32_t i = 0; i < tn * te; ++i) {  // bound: kSearchTilesPerSide^2
    const std::size_t word = static_cast<std::size_t>(i) / 64u;
    const std::uint64_t bit = 1ull << (static_cast<std::uint32_t>(i) % 64u);
    if ((search_visited_[word] & bit) != 0) continue;
    const Vec2f c = g.origin_ne + Vec2f((static_cast<float>(i / te) + 0.5f) * tile.x(),
                                        (static_cast<float>(i % te) + 0.5f) * tile.y());
    const float d = (c - pose.position_ne).norm();
    if (d >= best_d) continue;
    if (!risk_.reachable(c) ||
        unseenFractionNear(c, tuning_.search_radius_m) < tuning_.search_min_unseen_fraction) {
      search_visited_[word] |= bit;  // seen already (or sealed off): nothing to search there
      continue;
    }
    best = i;
    best_d = d;
  }
  if (best < 0) return false;
  search_visited_[static_cast<std::size_t>(best) / 64u] |= 1ull << (static_cast<std::uint32_t>(best) % 64u);
  point = g.origin_ne + Vec2f((static_cast<float>(best / te) + 0.5f) * tile.x(),
                              (static_cast<float>(best % te) + 0.5f) * tile.y());
  return true;
}

std::int32_t Explorer::searchTilesAlong(float extent_m) const {
  const float spacing = tuning_.search_spacing_m > 0.0f ? tuning_.search_spacing_m : extent_m;
  const std::int32_t n = static_cast<std::int32_t>(std::ceil(extent_m / spacing));
  return std::max<std::int32_t>(1, std::min<std::int32_t>(n, kSearchTilesPerSide));
}

float Explorer::unseenFractionNear(const Vec2f& centre_ne, float radius_m) const {
  const GridGeometry& g = grid_.geometry();
  const CellCoord lo = g.cellOf(centre_ne - Vec2f(radius_m, radius_m));
  const CellCoord hi = g.cellOf(centre_ne + Vec2f(radius_m, radius_m));
  const std::int32_t n0 = std::max(lo.north, 0), n1 = std::min(hi.north, g.cells_north - 1);
  const std::int32_t e0 = std::max(lo.east, 0), e1 = std::min(hi.east, g.cells_east - 1);
  const float r2 = radius_m * radius_m;
  std::int32_t inside = 0, unseen = 0;
  // Bound: the clipped square around the circle, (2 radius / resolution + 1)^2 cells.
  for (std::int32_t n = n0; n <= n1; ++n) {
    for (std::int32_t e = e0; e <= e1; ++e) {
      const CellCoord c{n, e};
      if ((g.centreOf(c) - centre_ne).squaredNorm() > r2) continue;
      ++inside;
      if (grid_.label(c) == CellLabel::unseen) ++unseen;
    }
  }
  return inside > 0 ? static_cast<float>(unseen) / static_cast<float>(inside) : 0.0f;
}

bool Explorer::findValidStart(const Vec2f& near_ne, Vec2f& start_ne) const {
  // A point a motion can leave (PLAN-26), not merely a valid state: the planner refuses a start
  // at the very edge of validity, and the vehicle is stopped there by its guards.
  if (risk_.endpointValid(near_ne)) {
    start_ne = near_ne;
    return true;
  }
  // Rings of 16 directions every half cell out to 3 m: the nearest valid point, if any.
  constexpr int kDirections = 16;
  const float step_m = 0.5f * grid_.geometry().resolution_m;
  const int rings = static_cast<int>(std::ceil(kEscapeRadiusM / step_m));
  for (int r = 1; r <= rings; ++r) {
    const float radius = static_cast<float>(r) * step_m;
    for (int d = 0; d < kDirections; ++d) {
      const float a = kTwoPi * static_cast<float>(d) / static_cast<float>(kDirections);
      const Vec2f p = near_ne + radius * headingVector(a);
      if (risk_.endpointValid(p)) {
        start_ne = p;
        return true;
      }
    }
  }
  return false;
}

void Explorer::startPlanning(TimeUs now_us, const Pose2& pose) {
  Vec2f start = pose.position_ne;
  if (!findValidStart(pose.position_ne, start)) {
    motion_ = Motion::hold;  // boxed in on the current map: try again next cycle
    return;
  }
  if (start != pose.position_ne) ++counters_.start_escapes;
  Vec2f goal = target_.position_ne;
  approach_leg_ = false;
  const bool camera_target = !target_is_search_ && target_.kind == ViewpointKind::camera;
  // Camera viewpoint: the run along its face (MIS-18), planned afresh on the current map.
  const bool was_run = run_active_;
  run_active_ = false;
  // A viewpoint chosen again after a run of its own (the run did not resolve it: what was marked
  // visited does not cover it) gets no second run, so no run is repeated forever. When it lies
  // along the run's line, at least the lead (2.5 m) in from either end, the camera passed it
  // square and it turns tabu at once: a flight of its own, an RRT* path into the structure's
  // corners and gaps, swept the faces on the way (blocks4: 266 of 509 frames oblique). Beyond
  // that (a face's end corner, which the camera's footprint at the line's end does not reach) it
  // is flown to on its own, and turns tabu where the vehicle stood: harbor seed 42 left 2 m of
  // the reflex corner unseen (coverage 0.976) when those were dropped too.
  bool after_own_run = false;
  bool inside_own_run = false;
  for (std::size_t i = 0; i < recent_run_count_; ++i) {  // bound: kRecentRunTargets
    if ((recent_run_targets_[i] - target_.position_ne).norm() > kRunRepeatRadiusM) continue;
    after_own_run = true;
    inside_own_run = inside_own_run || withinRunLine(i, target_.position_ne);
  }
  if (camera_target && tuning_.face_runs && inside_own_run) {
    ++counters_.run_repeats_dropped;
    nbv_.markReached(target_);
    releaseTarget(now_us);
    return;
  }
  if (camera_target && tuning_.face_runs && !after_own_run) {
    FaceRun run;
    const bool planned =
        planFaceRun(grid_, risk_, target_, tuning_.face_run, run) == FaceRunStatus::ok;
    // MIS-23: cells of a flown face can turn occupied on the map after the run passed (drift,
    // slow counts), and each is a camera target whose run flies the whole face again (harsh
    // harbor seed 89: the 40 m quay 8 times, into the time limit with the coverage long complete).
    if (planned && !was_run && tuning_.max_face_flights > 0 &&
        flightsOfFace(run) >= tuning_.max_face_flights) {
      ++counters_.face_flights_capped;
      nbv_.markReached(target_);
      releaseTarget(now_us);
      return;
    }
    if (planned) {
      if (!was_run) {
        ++counters_.face_runs;
        // MIS-25: a face flown to its end before is flown again for what those passes missed
        // (cells turned occupied since); past inspection_flights of them, at the transit speed.
        run_earlier_flights_ = flightsOfFace(run);
      }
      face_run_ = run;
      run_active_ = true;
      if (!was_run) run_closest_ne_ = start;  // the vehicle's place nearest the viewpoint so far
      planned_target_ = target_;
      if (was_run && resumeFaceRun(start)) {
        ++counters_.face_run_resumes;
        return;
      }
      rememberPivots(run);
      if (run.wide_entry && flyPivotTransit(start)) return;
      goal = run.entry_ne;
    } else {
      ++counters_.face_runs_refused;
    }
  }
  // Otherwise aim at the start of the approach leg when the leg is free (MIS-10).
  const float leg_m = tuning_.camera_approach_leg_m;
  if (!run_active_ && camera_target && leg_m > 0.0f && (target_.position_ne - start).norm() > leg_m) {
    const Vec2f leg_start = target_.position_ne - leg_m * headingVector(target_.heading_rad);
    if (risk_.stateValid(leg_start) && risk_.motionValid(leg_start, target_.position_ne)) {
      goal = leg_start;
      approach_leg_ = true;
    }
  }
  planned_target_ = target_;
  const RrtStatus status = planner_.start(risk_, start, goal, seed_);
  seed_ = seed_ * 1664525u + 1013904223u;  // next plan, next stream; deterministic
  if (status != RrtStatus::ok) {
    ++counters_.planner_errors;
    last_planner_error_ = status;
    abandonTarget(now_us);
    return;
  }
  plan_iterations_ = 0;
  if (motion_ == Motion::following) {
    replanning_ = true;  // keep flying the current path until the new one is ready
  } else {
    motion_ = Motion::planning;
  }
}

void Explorer::abandonTarget(TimeUs now_us) {
  ++counters_.targets_unreachable;
  if (has_target_ && !target_is_search_) nbv_.markUnreachable();  // a search point: next one
  releaseTarget(now_us);
}

void Explorer::releaseTarget(TimeUs now_us) {
  has_target_ = false;
  target_is_search_ = false;
  replanning_ = false;
  run_active_ = false;
  los_.stop();
  motion_ = Motion::hold;
  next_view_cycle_us_ = now_us;  // choose again at once
}

bool Explorer::resumeFaceRun(const Vec2f& start_ne) {
  // On the line between its start and end, within a metre of it, with the rest of it free.
  const RunLineCoords c = runLineCoords(start_ne);
  if (!(c.along_m > 0.0f && c.along_m < c.length_m && c.off_m <= kOnRunLineM) ||
      !risk_.motionValid(start_ne, face_run_.line_end_ne)) {
    return false;
  }
  Path rest;
  (void)rest.points_ne.push_back(start_ne);  // empty path: room for the first points
  appendToPath(rest, face_run_.line_end_ne);
  appendToPath(rest, face_run_.exit_ne);
  return adoptStraightPath(rest);
}

int Explorer::preferredTurnSign(const Vec2f& position_ne, float from_rad, float to_rad) {
  // Harbor's reflex corner: from the end of one quay's run to the start of the next, a quarter
  // turn sweeps the camera through the corner across both quays, where the other way round it
  // looks at open water between a glance at each. The shorter way is the default: it is the
  // faster one, and the turn is in place, so either way is as safe.
  const float shorter_rad = wrapPi(to_rad - from_rad);
  const float longer_rad = shorter_rad >= 0.0f ? shorter_rad - kTwoPi : shorter_rad + kTwoPi;
  if (!(std::fabs(longer_rad) <= tuning_.long_turn_max_rad)) return 0;
  float new_shorter = 0.0f;
  float new_longer = 0.0f;
  const float oblique_shorter = obliqueSweepRad(position_ne, from_rad, shorter_rad, new_shorter);
  const float oblique_longer = obliqueSweepRad(position_ne, from_rad, longer_rad, new_longer);
  // A glance the shorter way at a cell not yet viewed may be the only one it gets (under drift,
  // a corner's last metre): the longer way must glance at as much that is new.
  if (tuning_.long_turn_keeps_new_views && new_shorter > new_longer) return 0;
  const float extra_rad = std::fabs(longer_rad) - std::fabs(shorter_rad);
  if (!(oblique_longer + tuning_.long_turn_time_weight * extra_rad < oblique_shorter)) return 0;
  ++counters_.long_way_turns;
  return longer_rad > 0.0f ? 1 : -1;
}

float Explorer::obliqueSweepRad(const Vec2f& position_ne, float from_rad, float sweep_rad,
                                float& unviewed_rad) const {
  unviewed_rad = 0.0f;
  const float axis_rad = cameraAxisBearingRad(spec_.camera.side);
  const std::int32_t samples =
      static_cast<std::int32_t>(std::ceil(std::fabs(sweep_rad) / kTurnSampleRad));
  if (samples <= 0) return 0.0f;
  const float step_rad = sweep_rad / static_cast<float>(samples);
  float oblique_rad = 0.0f;
  for (std::int32_t k = 0; k < samples; ++k) {  // bound: 2 pi / kTurnSampleRad + 1
    const float yaw_rad = from_rad + step_rad * (static_cast<float>(k) + 0.5f);
    CellCoord hit{};
    const RiskMap::AxisHit h = risk_.cameraAxisHit(position_ne, yaw_rad + axis_rad, kSquareViewRad, &hit);
    if (h == RiskMap::AxisHit::oblique) oblique_rad += std::fabs(step_rad);
    if (h != RiskMap::AxisHit::none && grid_.label(hit) == CellLabel::occupied) {
      unviewed_rad += std::fabs(step_rad);
    }
  }
  return oblique_rad;
}

bool Explorer::withinRunLine(std::size_t run, const Vec2f& p_ne) const {
  const Vec2f& a = recent_run_lines_[run][0];
  const Vec2f& b = recent_run_lines_[run][1];
  const float length_m = (b - a).norm();
  if (!(length_m > 0.0f)) return false;
  const float tau = (p_ne - a).dot(b - a) / length_m;
  const float margin_m = tuning_.face_run.lead_m;
  return tau >= margin_m && tau <= length_m - margin_m;
}

std::uint32_t Explorer::flightsOfFace(const FaceRun& run) const {
  std::uint32_t flights = 0;
  for (std::size_t i = 0; i < recent_run_count_; ++i) {  // bound: kRecentRunTargets
    if (sameFaceLine(recent_run_lines_[i][0], recent_run_lines_[i][1], run.line_start_ne,
                     run.line_end_ne)) {
      ++flights;
    }
  }
  return flights;
}

void Explorer::markPivots(const Path& path, LosController::PivotMask& pivots) {
  // MIS-19: a run whose line was cut short of its lead starts within camera range of the wall
  // ahead. Rounding the corner onto the line there, the vehicle converged on it at 5 to 15 deg
  // over its first metres, camera on the face (harbor: 294 of 436 oblique frames on run lines);
  // turning in place on the line's start puts it on the line square. Only where the cut is the
  // run's own structure (a reflex corner) or no structure (the box's edge): at a line cut by a
  // neighbouring structure across a gap (blocks4) the turn gained nothing on default noise
  // (views 0.835 -> 0.831, seeds 1-10) and harsh-noise missions ran into the time limit with it.
  pivots.reset();
  if (!run_active_ || !face_run_.cut_start) return;
  const float res = grid_.geometry().resolution_m;
  const Vec2f refused = face_run_.line_start_ne - res * headingVector(face_run_.heading_rad);
  std::uint16_t own = objects_.structureOf(target_.target);
  if (own == kNoStructure) own = objects_.structureOf(target_.anchor);
  if (classifyLineCut(grid_, objects_, refused, own, tuning_.face_run.line_clearance_m + res) ==
      LineCut::neighbour) {
    ++counters_.neighbour_cut_lines;
    return;
  }
  const auto& pts = path.points_ne;
  for (std::size_t i = 1; i + 1 < pts.size() && i < pivots.size(); ++i) {  // bound: path points
    if ((pts[i] - face_run_.line_start_ne).norm() >= 1.0e-3f) continue;
    const float turn = std::fabs(wrapPi(headingOf(pts[i + 1] - pts[i]) - headingOf(pts[i] - pts[i - 1])));
    pivots[i] = turn > tuning_.run_pivot_turn_rad;
    return;
  }
}

float Explorer::arrivalHeading(const Path& path) const {
  // A run ends at its exit, where the next target decides the heading; so does a search point.
  if (target_is_search_ || run_active_) return NAN;
  // A camera viewpoint's heading puts the camera square on its target.
  const auto& pts = path.points_ne;
  if (target_.kind == ViewpointKind::camera || pts.size() < 2) return target_.heading_rad;
  // A range viewpoint is for the sonar, whose sweep reaches round the bow: turn only until the
  // target lies within range_target_off_bow_rad of it (MIS-21). Turning on to the viewpoint's
  // own heading (camera on the target) swept the walls beside it obliquely: in the 5 m gaps
  // between blocks every direction meets a wall within camera range.
  const float arrival = headingOf(pts.back() - pts[pts.size() - 2]);
  const Vec2f to_target = grid_.geometry().centreOf(target_.target) - target_.position_ne;
  return headingWithinReach(arrival, headingOf(to_target), tuning_.range_target_off_bow_rad);
}

LosError Explorer::followPath(const Path& path, float final_heading_rad) {
  LosController::PivotMask pivots;
  markPivots(path, pivots);
  const LosError e = los_.follow(path, final_heading_rad, &pivots);
  if (e == LosError::ok) {
    arrival_heading_rad_ = final_heading_rad;
    if (pivots.any()) ++counters_.line_start_pivots;
  }
  return e;
}

bool Explorer::adoptStraightPath(const Path& path) {
  if (followPath(path, NAN) != LosError::ok) return false;  // the path flown stays as it was
  flown_path_ = path;
  replanning_ = false;
  motion_ = Motion::following;
  ++counters_.paths_flown;
  return true;
}

bool Explorer::isKnownPivot(const Vec2f& p_ne) const {
  bool known = false;
  for (std::size_t i = 0; i < pivot_count_; ++i) {  // bound: kKnownPivots
    known = known || (pivots_[i] - p_ne).norm() < kSamePivotM;
  }
  return known;
}

void Explorer::extendFaceRun(const Pose2& pose) {
  // The sonar keeps mapping the face while the vehicle flies along it: a run planned when only
  // part of it was known would end at the part's end and turn there, within camera range of the
  // rest. The same line found longer on the new map is flown on to its new end.
  FaceRun found;
  if (planFaceRun(grid_, risk_, target_, tuning_.face_run, found) != FaceRunStatus::ok) return;
  const Vec2f along = headingVector(face_run_.heading_rad);
  const Vec2f moved = found.line_end_ne - face_run_.line_end_ne;
  const float beyond_m = moved.dot(along);
  const float across_m = std::fabs(moved.x() * along.y() - moved.y() * along.x());
  constexpr float kSameLineM = 0.5f;
  constexpr float kSameLineRad = degToRad(3.0f);
  if (std::fabs(wrapPi(found.heading_rad - face_run_.heading_rad)) > kSameLineRad ||
      across_m > kSameLineM || beyond_m < grid_.geometry().resolution_m) {
    return;
  }
  const FaceRun flown = face_run_;
  face_run_.line_end_ne = found.line_end_ne;
  face_run_.exit_ne = found.exit_ne;
  face_run_.wide_exit = found.wide_exit;
  face_run_.face_end_ne = found.face_end_ne;
  face_run_.face_length_m += beyond_m;
  if (resumeFaceRun(pose.position_ne)) {
    ++counters_.face_run_extensions;
  } else {
    face_run_ = flown;  // not on the line yet (or its rest is blocked): the path stays as it is
  }
}

void Explorer::rememberPivots(const FaceRun& run) {
  const Vec2f pivots[2] = {run.entry_ne, run.exit_ne};
  const bool wide[2] = {run.wide_entry, run.wide_exit};
  for (int k = 0; k < 2; ++k) {
    if (!wide[k] || isKnownPivot(pivots[k])) continue;
    pivots_[next_pivot_] = pivots[k];  // the oldest goes
    next_pivot_ = (next_pivot_ + 1) % kKnownPivots;
    pivot_count_ = std::min(pivot_count_ + 1, kKnownPivots);
  }
}

bool Explorer::flyPivotTransit(const Vec2f& start_ne) {
  // From a pivot, to the run's entry pivot through known pivots: the legs between the pivots
  // round a structure run parallel to its faces, out of camera range at the turns, where an RRT*
  // path hugs the structure and turns within range of it. Dijkstra over at most kKnownPivots + 2
  // nodes; an edge is a valid straight motion. Node 0 = start, 1 = the entry, 2.. = pivots.
  if (!isKnownPivot(start_ne)) return false;
  constexpr std::size_t kNodes = kKnownPivots + 2;
  std::array<Vec2f, kNodes> node{};
  node[0] = start_ne;
  node[1] = face_run_.entry_ne;
  std::size_t n = 2;
  for (std::size_t i = 0; i < pivot_count_; ++i) {  // bound: kKnownPivots
    if ((pivots_[i] - start_ne).norm() < kSamePivotM || (pivots_[i] - node[1]).norm() < kSamePivotM) continue;
    node[n++] = pivots_[i];
  }
  std::array<float, kNodes> dist{};
  std::array<std::size_t, kNodes> prev{};
  std::array<bool, kNodes> done{};
  dist.fill(INFINITY);
  dist[0] = 0.0f;
  for (std::size_t round = 0; round < n; ++round) {  // bound: n <= kNodes rounds
    std::size_t u = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!done[i] && std::isfinite(dist[i]) && (u == n || dist[i] < dist[u])) u = i;
    }
    if (u == n || u == 1) break;
    done[u] = true;
    for (std::size_t v = 0; v < n; ++v) {
      if (done[v]) continue;
      const float d = dist[u] + (node[v] - node[u]).norm();
      if (d < dist[v] && risk_.motionValid(node[u], node[v])) {
        dist[v] = d;
        prev[v] = u;
      }
    }
  }
  if (!std::isfinite(dist[1])) return false;
  // Back from the entry to the start, then forward into the path.
  std::array<std::size_t, kNodes> chain{};
  std::size_t len = 0;
  for (std::size_t v = 1; v != 0 && len < kNodes; v = prev[v]) chain[len++] = v;
  Path path;
  (void)path.points_ne.push_back(start_ne);  // empty path: room for the first points
  for (std::size_t k = len; k-- > 0;) appendToPath(path, node[chain[k]]);
  appendToPath(path, face_run_.line_start_ne);
  appendToPath(path, face_run_.line_end_ne);
  appendToPath(path, face_run_.exit_ne);
  if (!adoptStraightPath(path)) return false;
  ++counters_.pivot_transits;
  return true;
}

void Explorer::appendToPath(Path& path, const Vec2f& p_ne) const {
  auto& pts = path.points_ne;
  if (pts.empty() || pts.size() >= pts.capacity() || (pts.back() - p_ne).norm() < 1e-3f) return;
  path.cost += risk_.edgeCost(pts.back(), p_ne);
  (void)pts.push_back(p_ne);  // room checked above
}

bool Explorer::flownPathStillValid(const Pose2& pose) const {
  const auto& pts = flown_path_.points_ne;
  if (pts.size() < 2) return true;
  // From the vehicle's projection on the nearest segment to the end.
  std::size_t nearest = 0;
  float best = INFINITY;
  Vec2f from = pts[0];
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec2f q = closestOnSegment(pts[i], pts[i + 1], pose.position_ne);
    const float d = (q - pose.position_ne).squaredNorm();
    if (d < best) {
      best = d;
      nearest = i;
      from = q;
    }
  }
  if (!risk_.motionValid(from, pts[nearest + 1])) return false;
  for (std::size_t i = nearest + 1; i + 1 < pts.size(); ++i) {
    if (!risk_.motionValid(pts[i], pts[i + 1])) return false;
  }
  return true;
}

void Explorer::planSlice(TimeUs now_us, const Pose2& pose, std::uint32_t planner_iterations) {
  RrtSlice slice = planner_.iterate(risk_, planner_iterations);
  if (slice.status == RrtStatus::map_changed) {
    bool kept = false;
    if (planner_.revalidate(risk_, kept) != RrtStatus::ok) {
      // The map now blocks the start or the goal: plan afresh (or give the target up).
      replanning_ = false;
      los_.stop();
      motion_ = Motion::hold;
      startPlanning(now_us, pose);
      return;
    }
    slice = planner_.iterate(risk_, planner_iterations);
  }
  plan_iterations_ += slice.iterations;
  const bool enough =
      plan_iterations_ >= tuning_.min_plan_iterations || slice.status == RrtStatus::pool_full;
  if (planner_.hasSolution() && enough) {
    flown_path_ = planner_.bestPath();
    if (run_active_) {
      // The plan leads to the run's entry; the run itself is straight (MIS-18).
      appendToPath(flown_path_, face_run_.line_start_ne);
      appendToPath(flown_path_, face_run_.line_end_ne);
      appendToPath(flown_path_, face_run_.exit_ne);
    } else if (approach_leg_) {
      appendToPath(flown_path_, target_.position_ne);
    }
    if (!joinFromVehicle(pose)) {
      // The vehicle flew on while this was planned and no waypoint of the new path is in
      // valid reach from where it is now: stop and plan from here.
      ++counters_.stale_plan_restarts;
      replanning_ = false;
      los_.stop();
      motion_ = Motion::hold;
      startPlanning(now_us, pose);
      return;
    }
    replanning_ = false;
    if (followPath(flown_path_, arrivalHeading(flown_path_)) == LosError::ok) {
      motion_ = Motion::following;
      ++counters_.paths_flown;
    } else {
      abandonTarget(now_us);
    }
  } else if (plan_iterations_ >= tuning_.max_plan_iterations ||
             (slice.status == RrtStatus::pool_full && !planner_.hasSolution())) {
    abandonTarget(now_us);
  }
}

float Explorer::guardedSurge(TimeUs now_us, const Pose2& pose, const LosOutput& lo) {
  if (lo.surge_mps > 0.0f && freshReturnsAhead(now_us, pose)) {
    // A wall the sonar sees now is in the way, whatever the map says (the navigation drifted,
    // and a counting map needs many detections to turn water it has seen often into a wall):
    // stop. The vehicle still turns to the LOS heading and goes on once its bow is clear.
    if (!fresh_holding_) {
      fresh_holding_ = true;
      fresh_hold_since_us_ = now_us;
    }
    ++counters_.fresh_return_holds;
    return 0.0f;
  }
  fresh_holding_ = false;
  const float err = std::fabs(wrapPi(lo.heading_rad - pose.yaw_rad));
  if (!(lo.surge_mps > 0.0f) || err <= tuning_.aligned_heading_rad) return lo.surge_mps;
  // Still turning towards the path: the vehicle runs along its bow, not along the checked path,
  // for as long as the turn takes. Allow it only when that straight run is a valid motion.
  const float yaw_rate = spec_.vehicle.max_yaw_rate_rad_s;
  const float turn_s = yaw_rate > 0.0f ? err / yaw_rate : 0.0f;
  const Vec2f ahead = pose.position_ne + (lo.surge_mps * turn_s) * headingVector(pose.yaw_rad);
  if (risk_.motionValid(pose.position_ne, ahead)) return lo.surge_mps;
  ++counters_.turn_in_place_holds;
  return 0.0f;
}

float Explorer::passSurgeLimit(const Pose2& pose) const {
  const float limit = spec_.vehicle.max_speed_mps;
  if (!run_active_ || run_earlier_flights_ >= tuning_.inspection_flights ||
      !(tuning_.inspection_speed_mps > 0.0f && tuning_.inspection_speed_mps < limit)) {
    return limit;
  }
  if (!(std::fabs(wrapPi(pose.yaw_rad - face_run_.heading_rad)) <= tuning_.inspection_heading_rad)) {
    return limit;  // turning onto the line or converging on it: the camera is not square yet
  }
  const Vec2f along = headingVector(face_run_.heading_rad);
  const float abreast_m = (pose.position_ne - face_run_.face_start_ne).dot(along);
  const float face_m = (face_run_.face_end_ne - face_run_.face_start_ne).dot(along);
  return abreast_m >= 0.0f && abreast_m <= face_m ? tuning_.inspection_speed_mps : limit;
}

bool Explorer::joinFromVehicle(const Pose2& pose) {
  const Vec2f& here = pose.position_ne;
  if (flown_path_.empty()) return false;
  if (!risk_.endpointValid(here)) {
    // Too close to an obstacle (drift, a fresh detection): no motion from here is valid. The
    // plan then begins at the escape point findValidStart chose (MIS-07), which the vehicle
    // must still be near for the escape to be the one planned.
    return (flown_path_.points_ne[0] - here).norm() <= kEscapeRadiusM + kJoinAtStartM;
  }
  const JoinResult r = joinPathFrom(risk_, here, flown_path_, flown_path_);
  if (r == JoinResult::joined) ++counters_.paths_joined;
  return r == JoinResult::at_start || r == JoinResult::joined;
}

void Explorer::updateMotion(TimeUs now_us, const Pose2& pose, std::uint32_t planner_iterations,
                            float dt_s, ExplorerOutput& out) {
  out.surge_mps = 0.0f;
  out.heading_rad = hold_heading_rad_;
  switch (motion_) {
    case Motion::hold:
      break;
    case Motion::initial_scan: {
      // Turn in place (the autopilot limits the yaw rate) while the sonar sweeps.
      scan_turned_rad_ += std::fabs(wrapPi(pose.yaw_rad - scan_last_yaw_rad_));
      scan_last_yaw_rad_ = pose.yaw_rad;
      if (scan_turned_rad_ >= tuning_.initial_scan_turn_rad) {
        motion_ = Motion::hold;
        hold_heading_rad_ = pose.yaw_rad;
        out.heading_rad = hold_heading_rad_;
        next_view_cycle_us_ = now_us;
      } else {
        out.heading_rad = wrapPi(pose.yaw_rad + degToRad(60.0f));
      }
      break;
    }
    case Motion::planning:
      planSlice(now_us, pose, planner_iterations);
      break;
    case Motion::following: {
      if (replanning_) planSlice(now_us, pose, planner_iterations);
      if (motion_ != Motion::following) break;  // the new plan failed: target abandoned
      const LosOutput lo = los_.update(pose, dt_s);
      if (run_active_ && (pose.position_ne - planned_target_.position_ne).norm() <
                             (run_closest_ne_ - planned_target_.position_ne).norm()) {
        run_closest_ne_ = pose.position_ne;
      }
      out.surge_mps = guardedSurge(now_us, pose, lo);
      if (const float pass_limit = passSurgeLimit(pose); pass_limit < spec_.vehicle.max_speed_mps) {
        ++counters_.inspection_pass_steps;
        out.surge_mps = std::min(out.surge_mps, pass_limit);
      }
      if (fresh_holding_ && now_us - fresh_hold_since_us_ > tuning_.fresh_return_hold_limit_us) {
        // Held in front of returns the map does not show for too long: the path leads into
        // them. Given up as a plan that fails is (MIS-08); the next choice plans on a newer map.
        ++counters_.fresh_return_give_ups;
        fresh_holding_ = false;
        abandonTarget(now_us);
        out.surge_mps = 0.0f;
        break;
      }
      out.heading_rad = lo.heading_rad;
      hold_heading_rad_ = lo.heading_rad;
      if (lo.status == LosStatus::reached && replanning_) {
        // The end of the old path, not the (moved or new) target being planned: wait there for
        // the new plan instead of marking a viewpoint reached that the vehicle never visited.
        los_.stop();
        replanning_ = false;
        motion_ = Motion::planning;
        out.surge_mps = 0.0f;
      } else if (lo.status == LosStatus::reached) {
        ++counters_.targets_reached;
        if (run_active_) {
          // The run passed its viewpoint: where it came closest is what turns tabu (MIS-13),
          // with the heading it flew there.
          planned_target_.position_ne = run_closest_ne_;
          planned_target_.heading_rad = face_run_.heading_rad;
          recent_run_targets_[next_recent_run_] = target_.position_ne;  // the oldest goes
          recent_run_lines_[next_recent_run_] = {face_run_.line_start_ne, face_run_.line_end_ne};
          next_recent_run_ = (next_recent_run_ + 1) % kRecentRunTargets;
          recent_run_count_ = std::min(recent_run_count_ + 1, kRecentRunTargets);
        }
        motion_ = Motion::dwelling;
        // Stay until the camera has taken a frame from the viewpoint.
        dwell_until_us_ = next_camera_frame_us_ + 1;
        out.surge_mps = 0.0f;
      } else if (lo.status == LosStatus::failed) {
        abandonTarget(now_us);
        out.surge_mps = 0.0f;
      }
      break;
    }
    case Motion::dwelling:
      if (std::isfinite(arrival_heading_rad_)) out.heading_rad = arrival_heading_rad_;
      if (now_us >= dwell_until_us_) {
        // The viewpoint flown to (a search point: the next one follows).
        if (!target_is_search_) nbv_.markReached(planned_target_);
        has_target_ = false;
        target_is_search_ = false;
        run_active_ = false;
        hold_heading_rad_ = pose.yaw_rad;
        motion_ = Motion::hold;
        next_view_cycle_us_ = now_us;
      }
      break;
  }
  out.surge_mps = std::min(std::max(out.surge_mps, 0.0f), spec_.vehicle.max_speed_mps);
  out.heading_rad = wrapPi(out.heading_rad);
}

void Explorer::fillStatus(ExplorerOutput& out) const {
  out.depth_m = spec_.depth_m;
  out.sonar_sector_centre_rad = sector_centre_rad_;
  out.phase = phase_;
  out.has_target = has_target_;
  out.target_ne = target_.position_ne;
  out.target_heading_rad = target_.heading_rad;
  out.structures_total = structures_total_;
  out.structures_done = structures_done_;
  out.viewpoints_left = static_cast<std::uint16_t>(viewpoints_.size());
}

}  // namespace uvp
