// Explorer: the inspection method of Vidal et al. (2017) as one pure, steppable object.
//
// It ties the core units together — beams into the labelled grid, camera footprints, structures,
// viewpoints, next-best view, risk map, RRT*, LOS control and the sonar sector — and is stepped with
// explicit time by the executive (uvp-fw) or by anything else that feeds it (replay, tests).
// No I/O, no clock, no allocation after configure(); deterministic given its inputs and seed.
//
// Thread-safety: not thread-safe; one thread configures and steps it.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/core/common/sensors.hpp"
#include "firmware/core/control/los_controller.hpp"
#include "firmware/core/map/occupancy_mapper.hpp"
#include "firmware/core/mission/face_run.hpp"
#include "firmware/core/plan/path.hpp"
#include "firmware/core/plan/path_join.hpp"
#include "firmware/core/plan/risk_map.hpp"
#include "firmware/core/plan/rrt_star.hpp"
#include "firmware/core/view/next_best_view.hpp"
#include "firmware/core/view/object_map.hpp"
#include "firmware/core/view/sonar_sector.hpp"
#include "firmware/core/view/viewpoints.hpp"

namespace uvp {

// MIS-21: of the headings from which `bearing_rad` lies at most `reach_rad` (clamped to [0, pi]) off
// the bow, the one nearest `arrival_rad`: `arrival_rad` itself when the bearing already does.
// Non-finite input returns `arrival_rad`. Both in [-pi, pi), clockwise from north.
float headingWithinReach(float arrival_rad, float bearing_rad, float reach_rad);

// What the operator gives (the mission command "configure") plus the vehicle's own specs.
struct MissionSpec {
  Vec2f box_origin_ne{0.0f, 0.0f};  // [m] south-west corner of the exploration box
  Vec2f box_size_ne{0.0f, 0.0f};    // [m] (north extent, east extent)
  float resolution_m = 0.5f;        // cell edge
  float depth_m = 1.5f;             // exploration depth, positive down
  SonarParams sonar{};
  CameraParams camera{};
  VehicleParams vehicle{};
  std::uint32_t seed = 1;           // planner PRNG seed
};

enum class ExplorerError : std::uint8_t {
  ok = 0,
  bad_box,            // see the GridConfigError in `grid_error`
  bad_depth,          // depth must be finite and > 0
  bad_sonar,          // ranges/step/sector out of order or non-finite
  bad_camera,
  bad_vehicle,
  bad_tuning,         // the fresh-return guard (MIS-20), pivot turn (MIS-19), range reach (MIS-21),
                      // inspection pass (MIS-25), risk map, viewed layer
  not_configured,
};
const char* describe(ExplorerError e);

enum class ExplorerPhase : std::uint8_t {
  idle = 0,       // not configured / not started
  searching,      // nothing detected yet: heading for the unseen part of the box
  inspecting,     // a viewpoint is chosen and being approached
  complete,       // no viewpoint left
};

// What the vehicle is doing, as the explorer decided it in its last step: for telemetry and for
// telling where camera frames are taken (uvp-sim's camera_frames.csv).
enum class ExplorerActivity : std::uint8_t {
  idle = 0,        // not configured, or not stepped yet
  initial_scan,    // the turn in place at the start
  holding,         // planning, or holding position between targets
  searching,       // flying to a search point (MIS-04)
  range_flight,    // flying to a range viewpoint
  camera_flight,   // flying to a camera viewpoint on its own (no face run)
  run_approach,    // a face run: on the way to its line (entry pivot, entry leg)
  run_line,        // a face run: on its line, within 1 m of it and heading along it
  run_exit,        // a face run: past the line's end, on the way to the exit pivot
  dwelling,        // at a camera viewpoint, until a frame has been taken
  complete,        // no viewpoint left
};
const char* describe(ExplorerActivity a);

// Outputs of one step, all bounded by the mission spec.
struct ExplorerOutput {
  float surge_mps = 0.0f;           // [0, vehicle.max_speed_mps]
  float heading_rad = 0.0f;         // desired heading, clockwise from north
  float depth_m = 0.0f;             // always the mission depth
  float sonar_sector_centre_rad = 0; // relative to the bow, within +-60 deg
  ExplorerPhase phase = ExplorerPhase::idle;
  bool has_target = false;
  Vec2f target_ne{0.0f, 0.0f};      // viewpoint being approached
  float target_heading_rad = 0.0f;
  std::uint16_t structures_total = 0;      // structures above the area threshold
  std::uint16_t structures_done = 0;       // of those, with no work left
  std::uint16_t viewpoints_left = 0;
};

// The interface the executive drives. Explorer (explorer.hpp's implementation, in this folder)
// is the real one; tests of the executive may substitute their own.
class MissionCore {
 public:
  virtual ~MissionCore() = default;
  // Resets all state and adopts a mission; refuses a bad spec (nothing changes then).
  // `grid_error` receives the grid's reason when the answer is bad_box. O(cells).
  virtual ExplorerError configure(const MissionSpec& spec, GridConfigError& grid_error) = 0;
  // Integrates one sonar beam (filter, ray trace, labels). O(max_range / resolution).
  virtual void addBeam(const Beam& beam) = 0;
  // addBeam on beams[0..count) in order; a core may integrate them faster as one batch.
  virtual void addBeams(const Beam* beams, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) addBeam(beams[i]);
  }
  // One control step at time `now_us` with the latest navigation state. Runs at most
  // `planner_iterations` RRT* iterations. Never fails; outputs are always bounded.
  virtual void step(TimeUs now_us, const NavState& nav, std::uint32_t planner_iterations,
                    ExplorerOutput& out) = 0;
  // The labelled map (for snapshots, telemetry and figures).
  virtual const Grid& grid() const = 0;
};

// Risk weighting for the mission: the risk vanishes 1.5 m beyond the vehicle circle, so a camera
// viewpoint's stand-off line (2.5 m from the surface, 1.7 m of water beyond the circle) is
// risk-free and the path between neighbouring viewpoints runs straight along the surface.
inline RiskParams missionRiskParams() {
  RiskParams r;
  r.influence_m = 1.5f;
  r.camera_weight = 1.0f;  // PLAN-24, MIS-24: a metre flown with the camera across structure costs 2
  return r;
}

// Tuning of the method; every unit's own parameters plus the schedule that ties them together.
// Defaults are the ones the simulated missions were run with (see sdd.md).
// MIS-31: the inspection pass's speed on by default (ExplorerTuning::inspection_speed_mps).
inline constexpr float kInspectionSpeedMps = 0.15f;

struct ExplorerTuning {
  MapperParams mapper{};    // sonar, depth and camera fields are overwritten from the MissionSpec
  ViewParams view{};  // camera side, ranges, vehicle radius overwritten from the MissionSpec; VIEW-26 off
  NbvParams nbv{};
  RiskParams risk = missionRiskParams();  // vehicle radius, camera axis and range overwritten from the MissionSpec
  RrtParams rrt{};
  LosParams los{};          // speed limit overwritten from the MissionSpec
  SectorParams sector{};    // range and sector width overwritten from the MissionSpec
  TimeUs view_period_us = 1000000;       // objects, risk, viewpoints, next-best view: 1 Hz
  std::uint32_t min_plan_iterations = 300;  // RRT* iterations before the first path is flown
  // No path after this many iterations (or a full node pool): the viewpoint is unreachable.
  // Counted in iterations, not time, so that a busy computer, a fault pause or a late tick
  // only slows planning down and never turns a reachable viewpoint into an abandoned one.
  std::uint32_t max_plan_iterations = 40000;  // 20 s at the default 200 iterations per 100 ms tick
  // Camera viewpoints are approached along their own heading: the planner aims at a point this
  // far behind the viewpoint and the path ends with a straight leg to it, so the vehicle
  // arrives flying along the surface with the camera already square to it instead of turning
  // in place in front of it (0 = plan to the viewpoint itself). Used only when that leg is
  // free and the vehicle is farther away than the leg is long.
  float camera_approach_leg_m = 6.0f;
  // Camera viewpoints are flown as face runs (MIS-18, face_run.hpp): the whole straight face
  // through the viewpoint's target, entered and left at pivots out of camera range, and flown to
  // its end without a new choice of target. Off: each viewpoint is flown to on its own (MIS-10).
  // The run's stand-off, lead, pivot distance and clearance are set at configure() from the
  // camera and the LOS lookahead; the other fields are used as given.
  bool face_runs = true;
  FaceRunParams face_run{};
  // MIS-19: the vehicle turns in place onto a run's line at its start when the line was cut
  // there by the run's own structure or by none (not by a neighbouring one) and the path turns
  // onto it by more than this; pi: never.
  float run_pivot_turn_rad = degToRad(30.0f);
  // MIS-21: a range viewpoint is arrived at with its target at most this far off the bow, turned
  // to from the heading the path arrives with (the sonar's sweep can centre 60 deg off the bow
  // and reaches 120 deg); pi: the arrival heading is kept.
  float range_target_off_bow_rad = degToRad(90.0f);
  // MIS-23: a camera target gets no run when its run would fly, for the (max_face_flights + 1)-th
  // time, the face of earlier runs flown to their end (sameFaceLine, among the last
  // kRecentRunTargets); it turns tabu instead. 0: no cap.
  std::uint32_t max_face_flights = 4;
  // MIS-25: along a face run's face (between FaceRun::face_start_ne and face_end_ne) with the
  // heading within inspection_heading_rad of the run's, the camera is square on the face and the
  // surge is held to at most inspection_speed_mps: the face is imaged, and swept by the sonar,
  // more densely than at the transit speed (at 0.15 m/s, 2.7 times). Only a face's first
  // inspection_flights flights are slowed (MIS-23 counts the flights flown to their end); later
  // ones fly again only what the passes before missed (cells turned occupied since). On by
  // default at 0.15 m/s for two flights (MIS-31): with MIS-29 and VIEW-27 it is the setting
  // under which seeds 1-10 of every sample world reach views_within_5deg >= 0.90 (issue 7),
  // where the transit speed cannot (blocks4's ceiling is about 0.90); it does so by adding
  // square frames, and missions take 33-46 % longer (host/sim/doc/monte-carlo.md). 0, or a speed
  // at or above the vehicle's limit: off (the paper's flying); a negative or non-finite speed,
  // or a heading band outside [0, pi], is refused (bad_tuning).
  float inspection_speed_mps = kInspectionSpeedMps;
  float inspection_heading_rad = degToRad(5.0f);  // the views_within_5deg band
  std::uint32_t inspection_flights = 2;
  // MIS-28, off by default: a turn in place goes the longer way round when the camera then sweeps
  // less structure obliquely (see Explorer::preferredTurnSign), if that way is at most
  // long_turn_max_rad (0: always the shorter way; 270 deg, kLongTurnMaxRad, allows a quarter
  // turn the other way round) and it saves more than long_turn_time_weight radians of oblique
  // sweep per radian turned in addition (the extra turn is extra time). Off because, with the
  // glances weighed (below), it adds little by default (harbor +0.007) and harsh blocks4's
  // longest missions run into the time limit (3 against 1 of 100; host/sim/doc/monte-carlo.md).
  static constexpr float kLongTurnMaxRad = 4.71238898f;
  float long_turn_max_rad = 0.0f;
  float long_turn_time_weight = 0.1f;
  // ...and never when the shorter way would glance at more cells the camera has not marked viewed
  // than the longer way. False, the glances not weighed: harbor +0.026 by default, but under
  // harsh noise they were some missions' only look at a corner (4 of 200 single-block and harbor
  // missions ended below 0.98 coverage).
  bool long_turn_keeps_new_views = true;
  // Search (MIS-04): the box is tiled (tiles of search_spacing_m, at most 16 a side); a tile's
  // centre is visited only while at least search_min_unseen_fraction of the cells within
  // search_radius_m of it are still unseen (half the sonar's default range: from the centre the
  // sonar sees that far with margin).
  float search_spacing_m = 10.0f;
  float search_radius_m = 10.0f;
  float search_min_unseen_fraction = 0.2f;
  // Added to the vehicle's radius wherever validity is decided (risk map, viewpoints): the map
  // knows the structure only to a cell, the navigation drifts, and the autopilot lags the
  // setpoints, so a plan that just clears the map's obstacles at the bare radius can graze the
  // real one (1 grazing contact in 40 unseen-world runs without it).
  float safety_margin_m = 0.1f;
  float replan_target_shift_m = 1.0f;    // a kept viewpoint that crept farther is re-planned to
  float initial_scan_turn_rad = kTwoPi;  // turn in place at start so the sonar sees all round
  float camera_depth_tolerance_m = 0.5f; // camera footprints count only near mission depth
  // Heading error up to which the LOS surge is flown without a check of the run along the bow
  // (MIS-16): within it the vehicle moves along the path it follows.
  float aligned_heading_rad = degToRad(20.0f);
  // MIS-20, the guard on fresh sonar returns: the detections closer than fresh_return_range_m
  // are kept for fresh_return_age_us, in the navigation frame of their ping. Those farther than
  // fresh_return_unmapped_m from every obstacle of the map (risk-map clearance: a wall the map
  // does not show) are in the way when they lie within vehicle radius + fresh_return_clearance_m
  // of the straight run of fresh_return_lookahead_m along the bow. While at least
  // fresh_return_min_count are, the surge is held at 0; after fresh_return_hold_limit_us of
  // holding, the target is given up. A range <= 0 turns the guard off.
  float fresh_return_range_m = 4.0f;
  TimeUs fresh_return_age_us = 6000000;  // > one back-and-forth sweep, the bow is in every sweep
  std::uint32_t fresh_return_min_count = 3;  // an open-water outlier is one return, a wall many
  float fresh_return_clearance_m = 0.05f;
  float fresh_return_lookahead_m = 1.0f;  // the vehicle's stopping distance with margin
  float fresh_return_unmapped_m = 0.5f;   // two cells: a mapped surface's returns lie within it
  TimeUs fresh_return_hold_limit_us = 20000000;
};

// Counters of the explorer's own decisions (the units keep theirs).
struct ExplorerCounters {
  std::uint64_t steps = 0;
  std::uint64_t view_cycles = 0;
  std::uint64_t beams_added = 0;
  std::uint64_t camera_frames = 0;
  std::uint64_t targets_chosen = 0;
  std::uint64_t targets_reached = 0;
  std::uint64_t targets_unreachable = 0;  // planning or following failed
  std::uint64_t paths_flown = 0;
  std::uint64_t paths_invalidated = 0;    // the followed path became invalid on a new map
  std::uint64_t start_escapes = 0;        // planned from a nearby valid point (start invalid)
  std::uint64_t paths_joined = 0;         // a new path joined from where the vehicle had got to
  std::uint64_t stale_plan_restarts = 0;  // a new path no valid motion reached: planned again
  std::uint64_t turn_in_place_holds = 0;  // ticks the surge was held at 0 by MIS-16
  std::uint64_t planner_errors = 0;
  std::uint64_t fallback_viewpoints = 0;  // camera viewpoints added for stuck structures
  std::uint64_t wide_frontier_viewpoints = 0;  // end-game range viewpoints (VIEW-25, MIS-14)
  std::uint64_t viewed_layer_skips = 0;  // camera candidates beside a viewed face, per cycle summed (VIEW-26)
  std::uint64_t viewpoints_unreachable = 0;  // dropped: in water the vehicle cannot reach
  std::uint64_t viewpoints_beyond_water = 0;  // dropped: reachable only through unseen cells (MIS-17)
  std::uint64_t face_runs = 0;            // camera targets flown as a face run (MIS-18)
  std::uint64_t face_runs_refused = 0;    // camera targets with no run: flown to on their own
  std::uint64_t face_flights_capped = 0;  // camera targets made tabu: their face flown enough (MIS-23)
  std::uint64_t run_repeats_dropped = 0;  // chosen again inside their own run's line: made tabu, not flown
  std::uint64_t face_run_resumes = 0;     // a re-plan on the run's line: the rest flown straight
  std::uint64_t long_way_turns = 0;       // MIS-28: turns in place made the longer way round
  std::uint64_t face_run_extensions = 0;  // the face found longer while flown: run on to its end
  std::uint64_t inspection_pass_steps = 0;  // steps flown along a face at the inspection speed (MIS-25)
  std::uint64_t pivot_transits = 0;       // runs entered through known pivots, not an RRT* path
  std::uint64_t fresh_returns = 0;        // close detections kept for the MIS-20 guard
  std::uint64_t fresh_return_holds = 0;   // ticks the surge was held at 0 by MIS-20
  std::uint64_t fresh_return_give_ups = 0;  // targets given up after holding too long (MIS-20)
  std::uint64_t line_start_pivots = 0;    // paths flown with a turn in place onto a cut run line (MIS-19)
  std::uint64_t neighbour_cut_lines = 0;  // cut run lines entered without it: cut by another structure
};

// The real MissionCore. About 3.5 MB of state: place it in static storage.
class Explorer final : public MissionCore, private TurnAdvisor {
 public:
  // Tuning applies at the next configure().
  void setTuning(const ExplorerTuning& tuning) { tuning_ = tuning; }
  const ExplorerTuning& tuning() const { return tuning_; }

  ExplorerError configure(const MissionSpec& spec, GridConfigError& grid_error) override;
  void addBeam(const Beam& beam) override;
  void addBeams(const Beam* beams, std::size_t count) override;  // OccupancyMapper::integrateBeams
  void step(TimeUs now_us, const NavState& nav, std::uint32_t planner_iterations,
            ExplorerOutput& out) override;
  const Grid& grid() const override { return grid_; }

  // Read-only views for telemetry, snapshots and figures.
  const ViewpointSet& viewpoints() const { return viewpoints_; }
  const NextBestView& nextBestView() const { return nbv_; }
  const DiscardedSet& discardedViewpoints() const { return generator_.discarded(); }
  const ObjectMap& objects() const { return objects_; }
  const GenerateStats& viewpointStats() const { return generator_.stats(); }
  const RiskMap& riskMap() const { return risk_; }
  const Path& flownPath() const { return flown_path_; }  // the path LOS follows (may be empty)
  // The face run being flown or planned to (MIS-18), or nullptr.
  const FaceRun* activeFaceRun() const { return run_active_ ? &face_run_ : nullptr; }
  // How often the active run's face was flown to its end before (MIS-23, MIS-25); 0 without one.
  std::uint32_t activeRunEarlierFlights() const { return run_active_ ? run_earlier_flights_ : 0; }
  const OccupancyMapper& mapper() const { return mapper_; }
  const ExplorerCounters& counters() const { return counters_; }
  ExplorerPhase phase() const { return phase_; }
  ExplorerActivity activity() const { return activity_; }  // as of the last step
  RrtStatus lastPlannerError() const { return last_planner_error_; }
  const MissionSpec& spec() const { return spec_; }

 private:
  enum class Motion : std::uint8_t { hold, initial_scan, planning, following, dwelling };

  void viewCycle(TimeUs now_us, const Pose2& pose);
  void chooseTarget(TimeUs now_us, const Pose2& pose);
  void dropUnreachableViewpoints();
  void startPlanning(TimeUs now_us, const Pose2& pose);
  void planSlice(TimeUs now_us, const Pose2& pose, std::uint32_t planner_iterations);
  bool findValidStart(const Vec2f& near_ne, Vec2f& start_ne) const;
  // MIS-18: on a re-plan while the vehicle is on the run's line, fly the rest of it straight.
  bool resumeFaceRun(const Vec2f& start_ne);
  // MIS-28 (TurnAdvisor, asked by the LOS at the start of each turn in place): the longer way
  // when its sweep of the camera axis, sampled every kTurnSampleRad on the current risk map,
  // meets structure obliquely (more than kSquareViewRad off the wall's normal) over less angle
  // than the shorter way's, by more than long_turn_time_weight times the extra angle, and (with
  // long_turn_keeps_new_views) meets unviewed cells over no less angle; 0 (the shorter way)
  // otherwise, and always when the longer way exceeds long_turn_max_rad.
  // O(2 pi / kTurnSampleRad x camera range / half a cell).
  int preferredTurnSign(const Vec2f& position_ne, float from_rad, float to_rad) override;
  // The angle of a turn from from_rad by sweep_rad (signed, + = clockwise) over which the camera
  // axis meets structure obliquely, sampled at the middle of every kTurnSampleRad; unviewed_rad:
  // the angle over which it meets an occupied cell the camera has not marked viewed.
  float obliqueSweepRad(const Vec2f& position_ne, float from_rad, float sweep_rad,
                        float& unviewed_rad) const;
  static constexpr float kTurnSampleRad = 0.08726646f;  // 5 deg: half a frame at 10 deg/s
  static constexpr float kSquareViewRad = 0.08726646f;  // 5 deg: the views_within_5deg band
  // A point in the active run's line frame: along it from its start, the line's length, and the
  // distance off it [m]. O(1).
  struct RunLineCoords {
    float along_m = 0.0f;
    float length_m = 0.0f;
    float off_m = 0.0f;
  };
  RunLineCoords runLineCoords(const Vec2f& p_ne) const;
  // Within this of the run's line the vehicle is on it (resumeFaceRun, activity()) [m].
  static constexpr float kOnRunLineM = 1.0f;
  // MIS-18: the run's face found longer on the new map: fly on to the new end.
  void extendFaceRun(const Pose2& pose);
  void rememberPivots(const FaceRun& run);
  bool isKnownPivot(const Vec2f& p_ne) const;  // within kSamePivotM of a remembered pivot
  // Hands a path built here (not by the planner) to the LOS, final heading free; false, with
  // the flown path unchanged, when the LOS refuses it.
  bool adoptStraightPath(const Path& path);
  // The LOS pivots of a path about to be flown (MIS-19): a run's line start, when the line was
  // cut there and the path turns onto it by more than run_pivot_turn_rad; not at a line cut by a
  // neighbouring structure (classifyLineCut, counted). O(path points + (2 * 2 m / res + 1)^2).
  void markPivots(const Path& path, LosController::PivotMask& pivots);
  // The heading to end `path` with: a camera viewpoint's own, none after a run or at a search
  // point, and for a range viewpoint the arrival heading turned only as far as MIS-21 needs. O(1).
  float arrivalHeading(const Path& path) const;
  // Hands `path` to the LOS with its pivots (markPivots), counting a path flown with one.
  LosError followPath(const Path& path, float final_heading_rad);
  // p projects onto recent run `run`'s line at least the lead in from both ends. O(1).
  bool withinRunLine(std::size_t run, const Vec2f& p_ne) const;
  // MIS-23: how many of the recent runs flew the face `run` would fly. O(kRecentRunTargets).
  std::uint32_t flightsOfFace(const FaceRun& run) const;
  // From a known pivot to the run's entry through known pivots, when they connect: flown at once.
  bool flyPivotTransit(const Vec2f& start_ne);
  // Appends p to `path` with its segment cost (nothing when full or p is the last point).
  void appendToPath(Path& path, const Vec2f& p_ne) const;
  // findValidStart's search radius: an escape leads at most this far [m].
  static constexpr float kEscapeRadiusM = 3.0f;
  // MIS-15: makes flown_path_ start where the vehicle is, through a valid motion. False when no
  // waypoint can be reached that way (the caller plans again from here).
  bool joinFromVehicle(const Pose2& pose);
  // MIS-16: the LOS surge, or 0 while the heading is more than aligned_heading_rad off and the
  // straight run along the bow until aligned is not a valid motion (turn in place instead).
  // MIS-20 first: 0 while fresh close returns lie in the way of the bow.
  float guardedSurge(TimeUs now_us, const Pose2& pose, const LosOutput& lo);
  // MIS-25: inspection_speed_mps while the vehicle flies along the face of the active run with
  // its heading within inspection_heading_rad of the run's, on the face's first
  // inspection_flights flights; otherwise the speed limit. O(1).
  float passSurgeLimit(const Pose2& pose) const;
  // What the motion of this step was (activity()). O(1).
  ExplorerActivity classifyActivity(const Pose2& pose) const;
  // MIS-20: keeps the beam's detection when it is accepted and close. O(1).
  void noteFreshReturn(const Beam& beam);
  // MIS-20: at least fresh_return_min_count fresh returns lie in the way of the straight run of
  // fresh_return_lookahead_m along the bow. O(kFreshReturns).
  bool freshReturnsAhead(TimeUs now_us, const Pose2& pose) const;
  static constexpr std::int32_t kSearchTilesPerSide = 16;  // search lattice: at most 16 x 16 tiles
  // The next search point not yet visited (false when all are); marks it visited.
  bool nextSearchPoint(const Pose2& pose, Vec2f& point);
  float unseenFractionNear(const Vec2f& centre_ne, float radius_m) const;
  std::int32_t searchTilesAlong(float extent_m) const;
  void abandonTarget(TimeUs now_us);
  // No target: stop, hold, and choose again at the next step (after marking it done or given up).
  void releaseTarget(TimeUs now_us);
  void updateMotion(TimeUs now_us, const Pose2& pose, std::uint32_t planner_iterations,
                    float dt_s, ExplorerOutput& out);
  bool flownPathStillValid(const Pose2& pose) const;
  void fillStatus(ExplorerOutput& out) const;

  ExplorerTuning tuning_{};
  MissionSpec spec_{};
  bool configured_ = false;
  ExplorerPhase phase_ = ExplorerPhase::idle;
  Motion motion_ = Motion::hold;

  Grid grid_{};
  OccupancyMapper mapper_{};
  ObjectMap objects_{};
  ViewpointGenerator generator_{};
  ViewpointSet viewpoints_{};
  NextBestView nbv_{};
  RiskMap risk_{};
  RrtStar planner_{};
  LosController los_{};
  Path flown_path_{};

  bool has_target_ = false;
  Viewpoint target_{};
  // Where the current plan leads (target_ when it was planned). A kept target creeps as the map
  // grows; it is re-planned once it is replan_target_shift_m from here, and on arrival this,
  // the viewpoint actually flown to, is what the next-best view remembers as visited (MIS-13).
  Viewpoint planned_target_{};
  bool target_is_search_ = false;   // heading for the box centre, nothing found yet
  bool replanning_ = false;         // following the old path while planning to a new target
  bool approach_leg_ = false;       // the plan aims at the approach point: append the leg
  bool run_active_ = false;         // the target is flown as face_run_ (MIS-18)
  ExplorerActivity activity_ = ExplorerActivity::idle;
  std::uint32_t run_earlier_flights_ = 0;  // flightsOfFace(face_run_) when it was planned (MIS-25)
  FaceRun face_run_{};
  Vec2f run_closest_ne_{0.0f, 0.0f};  // on the run, where the vehicle came closest to its viewpoint
  // Targets of the last runs flown to their end; a viewpoint within kRunRepeatRadiusM of one
  // gets no second run; inside the run's line it turns tabu at once (MIS-18).
  static constexpr std::size_t kRecentRunTargets = 8;
  static constexpr float kRunRepeatRadiusM = 1.5f;
  std::array<Vec2f, kRecentRunTargets> recent_run_targets_{};
  std::array<std::array<Vec2f, 2>, kRecentRunTargets> recent_run_lines_{};  // their lines, start and end
  std::size_t recent_run_count_ = 0;
  std::size_t next_recent_run_ = 0;  // the oldest entry, replaced next when all are in use
  // Wide pivots of the runs planned so far (the newest kKnownPivots), for pivot transits.
  static constexpr std::size_t kKnownPivots = 16;
  static constexpr float kSamePivotM = 1.0f;
  std::array<Vec2f, kKnownPivots> pivots_{};
  std::size_t pivot_count_ = 0;
  std::size_t next_pivot_ = 0;
  bool search_done_ = false;
  std::array<std::uint64_t, kSearchTilesPerSide * kSearchTilesPerSide / 64> search_visited_{};  // bit i: tile i done
  std::uint64_t plan_iterations_ = 0;
  TimeUs last_step_us_ = 0;
  bool have_last_step_ = false;
  TimeUs next_view_cycle_us_ = 0;
  TimeUs next_camera_frame_us_ = 0;
  TimeUs dwell_until_us_ = 0;
  float scan_turned_rad_ = 0.0f;
  float scan_last_yaw_rad_ = 0.0f;
  float hold_heading_rad_ = 0.0f;
  float arrival_heading_rad_ = NAN;  // the heading the path flown ends with (arrivalHeading)
  std::uint16_t structures_total_ = 0;
  std::uint16_t structures_done_ = 0;
  std::uint32_t seed_ = 1;
  float sector_centre_rad_ = 0.0f;
  RrtStatus last_planner_error_ = RrtStatus::ok;
  ExplorerCounters counters_{};
  // MIS-20: the newest close detections (a ring: the oldest is replaced) and the hold's start.
  struct FreshReturn {
    Vec2f hit_ne{0.0f, 0.0f};  // in the navigation frame of the ping
    TimeUs ping_us = 0;
  };
  static constexpr std::size_t kFreshReturns = 256;  // 9 s of pings at 27 Hz, every one close
  std::array<FreshReturn, kFreshReturns> fresh_returns_{};
  std::size_t fresh_count_ = 0;
  std::size_t next_fresh_ = 0;
  BeamFilter fresh_filter_{};  // configured as the mapper's, counting apart from the map's
  bool fresh_holding_ = false;
  TimeUs fresh_hold_since_us_ = 0;
};

}  // namespace uvp
