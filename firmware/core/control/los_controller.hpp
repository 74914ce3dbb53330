// Line-of-sight path follower: surge and heading set-points that lead the vehicle along a
// planned path, then turn it in place to the viewpoint heading.
//
// Each update: project the vehicle on the path (searching forward from the last projection, so
// the progress along the path never jumps back), take the point `lookahead_m` further along the
// path, steer towards it (plus an optional integral term against a steady current, as in
// integral LOS), and choose a surge that respects the speed limit and slows for large heading
// errors, for sharp corners ahead and for the end of the path. At a waypoint the caller marks
// as a pivot the vehicle does not round the corner: it stops on the waypoint and turns in place
// to the next leg's heading first. At the end: stop, turn in place to the final heading, report
// reached. Failure: no progress along the path for a time, too far
// off the path, or the final turn not completing in time.
//
// Pure and allocation-free: the path is copied into the object (fixed capacity). O(path points)
// per update at worst (bounded by config::kMaxPathPoints). Not thread-safe.
#pragma once

#include <bitset>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/static_vector.hpp"
#include "firmware/core/plan/path.hpp"

namespace uvp {

struct LosParams {
  float lookahead_m = 2.0f;                     // LOS lookahead distance along the path, > 0
  float max_speed_mps = 0.4f;                   // surge limit, > 0
  float min_speed_mps = 0.15f;                  // slowest surge while moving along the path
  float turn_in_place_rad = degToRad(90.0f);    // heading error beyond which surge is 0
  float corner_full_slow_rad = degToRad(90.0f); // corner angle ahead that brings surge to min
  float corner_lookahead_m = 3.0f;              // corners closer than this ahead slow the vehicle
  float approach_m = 3.0f;                      // surge falls to min over the last approach_m
  float position_tolerance_m = 0.5f;            // end reached within this distance
  float heading_tolerance_rad = degToRad(5.0f); // final heading reached within this error
  float integral_gain = 0.1f;                   // ILOS gain sigma (0 = pure LOS), >= 0
  float progress_timeout_s = 30.0f;             // no progress of progress_min_m in this time: fail
  float progress_min_m = 0.5f;
  float final_turn_timeout_s = 30.0f;           // final turn not done in this time: fail
  float max_cross_track_m = 8.0f;               // farther than this from the path: fail
};

enum class LosStatus : std::uint8_t { idle = 0, following, final_turn, reached, failed };
const char* describe(LosStatus s);

enum class LosError : std::uint8_t {
  ok = 0,
  empty_path,     // a path needs at least one waypoint
  non_finite,     // a waypoint or the final heading is NaN/inf (final heading may be NaN: see below)
  bad_params,     // LosParams out of range
};
const char* describe(LosError e);

enum class LosFailure : std::uint8_t { none = 0, no_progress, off_track, turn_timeout };
const char* describe(LosFailure f);

struct LosOutput {
  float surge_mps = 0.0f;       // forward speed set-point, in [0, max_speed_mps]
  float heading_rad = 0.0f;     // heading set-point, clockwise from north, wrapped to [-pi, pi)
  LosStatus status = LosStatus::idle;
  float cross_track_m = 0.0f;   // signed distance from the path, + = path lies to port (vehicle
                                // is to starboard of it)
  float along_track_m = 0.0f;   // progress along the path from its start
  float remaining_m = 0.0f;     // path length still ahead
  LosFailure failure = LosFailure::none;
  bool input_rejected = false;  // pose or dt not finite / dt <= 0: nothing was updated
};

// CTL-11: which way a turn in place goes. The controller alone turns the shorter way; a caller
// that knows the surroundings (the explorer: where the camera would sweep structure obliquely)
// may prefer the longer one. Asked once at the start of each turn in place (the final turn, a
// pivot), never during one.
class TurnAdvisor {
 public:
  // +1: turn clockwise (yaw increasing), -1: anticlockwise, 0: the shorter way. position_ne and
  // the headings are the vehicle's at the start of the turn and the heading to turn to.
  virtual int preferredTurnSign(const Vec2f& position_ne, float from_rad, float to_rad) = 0;

 protected:
  ~TurnAdvisor() = default;
};

class LosController {
 public:
  // Waypoints of a path (by index into Path::points_ne) to be turned at in place.
  using PivotMask = std::bitset<config::kMaxPathPoints>;

  // Validates and adopts parameters (bad_params and no change otherwise). O(1).
  LosError setParams(const LosParams& params);
  const LosParams& params() const { return params_; }

  // Starts following `path`. Consecutive waypoints closer than 1 mm are merged. A path of one
  // waypoint is joined from the pose of the first update. `final_heading_rad`: heading to turn
  // to at the end; NaN means none (reached on arrival). Errors leave the controller idle.
  // O(path points).
  // `pivots` (optional): marked waypoints other than the first and the last are pivots: the
  // vehicle stops within position_tolerance_m of it (the lookahead does not pass it), turns in
  // place to the next leg's heading within heading_tolerance_rad (failure turn_timeout after
  // final_turn_timeout_s), and goes on along that leg.
  LosError follow(const Path& path, float final_heading_rad, const PivotMask* pivots = nullptr);
  // Stops: status idle, zero surge.
  void stop();
  // CTL-11: the advisor asked at the start of each turn in place (nullptr: the shorter way). Not
  // owned; it must outlive its use here.
  void setTurnAdvisor(TurnAdvisor* advisor) { advisor_ = advisor; }
  // CTL-11: while turning the long way, the set-point leads the yaw by this much in the turn's
  // direction, so an autopilot that turns the shorter way to its set-point turns this way.
  static constexpr float kTurnLeadRad = 1.5707963f;  // 90 deg

  // One control step with the current pose and the time since the last step. O(points).
  LosOutput update(const Pose2& pose, float dt_s);

  LosStatus status() const { return status_; }
  LosFailure failure() const { return failure_; }

 private:
  struct Projection {
    std::size_t segment = 0;
    float along_m = 0.0f;
    float cross_m = 0.0f;
  };
  Projection project(const Vec2f& p, std::size_t last_segment) const;
  // The first pivot after the current segment (not the last waypoint), or 0 when there is none.
  // O(points).
  std::size_t nextPivot() const;
  Vec2f pointAt(float along_m) const;
  float maxCornerAhead(float from_m, float to_m) const;
  LosOutput finish(LosOutput out);
  // One tick of a turn in place towards heading_rad (the final turn, a pivot): surge 0; true
  // once within heading_tolerance_rad; past final_turn_timeout_s the path fails (turn_timeout).
  bool turnInPlace(float heading_rad, const Pose2& pose, float dt_s, LosOutput& out);
  // CTL-11: the advisor's answer when it is the longer way round (+-1), else 0. error_rad is the
  // shorter way's signed error (+ = clockwise).
  int longerWayAdvised(const Vec2f& position_ne, float yaw_rad, float heading_rad, float error_rad);
  // While more than half a turn is still to go the longer way (sign != 0), the set-point leads
  // the yaw by kTurnLeadRad that way.
  void leadTheLongerWay(int sign, float error_rad, float yaw_rad, LosOutput& out) const;

  LosParams params_{};
  StaticVector<Vec2f, config::kMaxPathPoints> points_{};
  StaticVector<float, config::kMaxPathPoints> arc_m_{};  // arc length at each waypoint
  float final_heading_rad_ = 0.0f;
  bool has_final_heading_ = false;
  bool needs_anchor_ = false;
  LosStatus status_ = LosStatus::idle;
  LosFailure failure_ = LosFailure::none;
  std::size_t segment_ = 0;
  float last_along_m_ = 0.0f;  // progress at the last update (the projection searches ahead of it)
  float best_along_m_ = 0.0f;
  float stall_s_ = 0.0f;
  float turn_s_ = 0.0f;
  float integral_ = 0.0f;
  float last_heading_rad_ = 0.0f;
  PivotMask pivots_{};          // by index into points_ (after merging)
  bool pivot_turning_ = false;  // stopped on a pivot, turning to the next leg
  TurnAdvisor* advisor_ = nullptr;
  // CTL-11: the longer way advised for the turn in place under way (+-1), or 0: the shorter way,
  // the controller's own set-points untouched.
  int turn_sign_ = 0;
  int following_turn_sign_ = 0;       // the same for a turn in place while following
  bool following_turn_asked_ = false; // that turn has begun (the advisor was asked)
};

}  // namespace uvp
