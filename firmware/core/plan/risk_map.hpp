// Risk map: distance to the nearest obstacle, the risk derived from it, state and motion
// validity for the vehicle's bounding circle, and the risk-integral segment cost.
//
// The planner (RRT*), the view planner (reachability) and uvp-plancheck (through OMPL) all ask
// this one object, so "valid" and "cost" mean the same everywhere.
//
// Obstacles are the cells with isObstacle(label) (occupied or viewed). Unseen, occluded and
// occplane cells are free for validity, as in the paper (the vehicle plans over the known map and
// must be allowed to enter unexplored water; the sonar sees ahead before it gets there). See
// sdd.md (PLAN-02).
//
// Storage: fixed arrays of config::kMaxGridCells inside the object (about 1.9 MB): place the
// object in static storage. Not thread-safe: refresh() and the queries must not overlap.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/grid.hpp"

namespace uvp {

struct RiskParams {
  // Upper limit of risk_gain. Costs then stay within 1001 times a path's length, far from float
  // overflow, and the float rounding of a cost integral stays far below the planner's 1e-4
  // tolerances. The paper's k is of order 1 to 10. With k = 1.3e36, a segment's integral
  // evaluated in its two directions differed by 1.4 % (fuzz_planner).
  static constexpr float kMaxRiskGain = 1000.0f;
  float risk_gain = 10.0f;        // k in (1 + k * risk); dimensionless, in [0, kMaxRiskGain]
  float influence_m = 3.0f;       // hull-to-obstacle gap beyond which risk is exactly 0, > 0
  float vehicle_radius_m = 0.8f;  // bounding circle of the vehicle, >= 0
  // Camera exposure (PLAN-24): flying a -> b costs camera_weight times the length over which the
  // camera axis (fixed in the body frame, perpendicular to the track) meets an obstacle within
  // camera_range_m. A frame taken there on a track that is not along the face is oblique, so
  // paths that sweep the camera across structure cost more. 0 gives the paper's cost exactly.
  // The term depends on the direction of flight: it makes the edge cost directed.
  static constexpr float kMaxCameraWeight = 100.0f;
  float camera_weight = 0.0f;           // dimensionless, in [0, kMaxCameraWeight]
  float camera_axis_rad = 1.5707963f;   // camera axis bearing from the heading (+ = right), |.| <= pi
  float camera_range_m = 5.0f;          // camera's maximum range, > 0
};

enum class RiskMapError : std::uint8_t {
  ok = 0,
  grid_not_configured,  // the grid has no geometry yet
  bad_params,           // non-finite or out-of-range RiskParams
};
const char* describe(RiskMapError e);

// State of one segmentCost integral evaluated piecewise (RiskMap::beginSegment / advanceSegment).
// Evaluating all of it gives exactly segmentCost(a, b): same samples, same order, same sums.
// One 64-byte cache line (the planner keeps one per neighbour and starts about sixty per
// iteration at scattered slots): sample indices fit 16 bits (n <= kMaxCostSamples = 4096), the
// sample spacing is derived.
struct alignas(64) SegmentIntegral {
  Vec2f a_ne{0.0f, 0.0f};
  Vec2f ab_ne{0.0f, 0.0f};
  float length_m = 0.0f;
  float inv_n = 1.0f;
  float risk_sum = 0.0f;         // sum of the risks sampled so far
  float last_clearance_m = 0.0f; // clearance at the last sample (or at a before the first)
  float end_clearance_m = 0.0f;  // clearance at b (given by the caller)
  std::int32_t n = 0;            // samples in all
  std::int32_t i = 0;            // samples done
  // Risk floors (RiskMap::segmentFloorBound, in 1/255): of the samples before floor_i (all n
  // once floor_complete()), and of the samples before i as advanceSegment goes (inside only).
  std::uint32_t floor_sum = 0;
  std::uint32_t floor_before_i = 0;
  // Coarse risk floors (RiskMap::segmentCoarseFloorBound, in 1/255): of the groups of
  // coarse_group samples before coarse_i (all n once coarse_complete()).
  std::uint32_t coarse_sum = 0;
  std::int16_t floor_i = 0;
  std::int16_t coarse_i = 0;
  std::int8_t coarse_group = 0;  // samples per read, chosen at the first call (0: not yet)
  bool inside = false;           // both ends inside the box: no per-sample box test
  float h_m() const { return length_m * inv_n; }  // sample spacing, as segmentValue takes it
  bool done() const { return i >= n; }
  bool floor_complete() const { return inside && floor_i >= n; }
  bool coarse_complete() const { return inside && coarse_i >= n; }
};
static_assert(sizeof(SegmentIntegral) == 64, "SegmentIntegral: one cache line");

class RiskMap {
 public:
  // Distance reported where there is no obstacle at all in the box [m].
  static constexpr float kFarM = 1.0e6f;

  // Sets the parameters. bad_params (and no change) for k < 0, influence <= 0, radius < 0 or
  // non-finite values. Takes effect at once for risk() and validity (no refresh needed). O(1).
  RiskMapError setParams(const RiskParams& params);
  const RiskParams& params() const { return params_; }

  // Recomputes the obstacle mask and the distance field from the grid's labels: exact Euclidean
  // distance transform (Felzenszwalb-Huttenlocher, two separable 1-D lower-envelope passes, no
  // recursion), O(cells): about 4 ms for 400 x 400 cells on the (shared) build machine. Fails only for an
  // unconfigured grid (the map is then left as it was). Records grid.revision().
  RiskMapError refresh(const Grid& grid);
  // refresh() only when grid.revision() differs from the one last refreshed (or never refreshed).
  // `refreshed` tells whether work was done. O(1) when unchanged.
  RiskMapError refreshIfChanged(const Grid& grid, bool& refreshed);

  bool ready() const { return ready_; }
  const GridGeometry& geometry() const { return geometry_; }
  // Counts refreshes; the planner notices a changed map by it (wraps; compare for inequality).
  std::uint32_t revision() const { return revision_; }

  // Approximate distance from p to the nearest obstacle cell square [m], >= 0: bilinear
  // interpolation of the exact centre-to-centre distance minus half a cell. Within one cell
  // (resolution_m) of the true value (bound derived in sdd.md). kFarM without obstacles; 0 for
  // points outside the box or non-finite. O(1).
  float clearanceM(const Vec2f& p_ne) const;
  // Risk in [0, 1]: gap = clearanceM - vehicle_radius; risk = 1 at gap <= 0, (1 - gap/influence)^2
  // in between, exactly 0 for gap >= influence. 1 outside the box. O(1).
  float risk(const Vec2f& p_ne) const;

  // Valid = p inside the box and no obstacle cell "within" the vehicle's circle, where a cell is
  // within when its closed square and the closed disc of radius vehicle_radius_m around p
  // intersect (distance from p to the square <= radius). Exact; a distance-field test decides
  // most queries in O(1), the rest scan the (2r/res + 2)^2 cells around p.
  bool stateValid(const Vec2f& p_ne) const;
  // Valid = both ends inside the box and no obstacle square within radius of ANY point of the
  // segment (the swept capsule, exact: a vehicle cannot slip through a diagonal gap between two
  // cells that share a corner, even with radius 0). Sphere-traces the distance field and scans
  // cells exactly only near obstacles; O(length / resolution) steps, each O(1) or O((r/res)^2).
  bool motionValid(const Vec2f& a_ne, const Vec2f& b_ne) const;
  // PLAN-26: whether a motion can begin or end at p: motionValid(p, p), the disc of the motion
  // check's radius (vehicle_radius_m and a rounding margin of 0.1 mm) free of obstacle squares.
  // Stricter than stateValid by that margin, so they differ only at the very edge of validity;
  // but there a valid state is one no motion leaves: a vehicle stopped by its guards exactly
  // vehicle_radius_m from a wall planned from there, grew no tree beyond its root in 40,000
  // iterations, again and again, and its mission ended "complete" with three blocks of four
  // uninspected (blocks4 seed 38 with MIS-25 at 0.15 m/s). The planner's start and goal, and the
  // explorer's escape point (MIS-07), are checked with this. O((r/res)^2).
  bool endpointValid(const Vec2f& p_ne) const { return motionValid(p_ne, p_ne); }
  // Integral of (1 + k * risk) ds along the straight segment, midpoint rule with sub-intervals of
  // at most half a cell (at most kMaxCostSamples). >= length. Symmetric in a and b (up to float
  // rounding). +infinity for non-finite input. O(length / resolution).
  float segmentCost(const Vec2f& a_ne, const Vec2f& b_ne) const;
  // Camera exposure of flying a -> b (PLAN-24): camera_weight x the length of the sub-segments
  // (at most one cell each) from whose midpoint the camera axis meets an obstacle within
  // camera_range_m (marched in half cells). >= 0; exactly 0 with camera_weight 0; directed.
  // O(length / resolution x range / resolution), and O(length / resolution) where the clearance
  // alone shows no obstacle within range.
  float cameraExposureCost(const Vec2f& a_ne, const Vec2f& b_ne) const;
  // The planner's edge cost of flying a -> b: segmentCost(a, b) + cameraExposureCost(a, b);
  // == segmentCost bit for bit with camera_weight 0.
  float edgeCost(const Vec2f& a_ne, const Vec2f& b_ne) const {
    return segmentCost(a_ne, b_ne) + cameraExposureCost(a_ne, b_ne);
  }
  bool cameraAware() const { return params_.camera_weight > 0.0f; }

  // Piecewise evaluation of segmentCost (for the planner: an integral can be abandoned as soon
  // as its lower bound shows it cannot win). clearance_a_m / clearance_b_m must be clearanceM(a)
  // and clearanceM(b). beginSegment: O(1). advanceSegment: up to max_samples samples, true when
  // complete. segmentValue: exact (== segmentCost) once complete. segmentPartialLowerBound: a
  // lower bound of the final value at any stage (exact once complete), O(1).
  void beginSegment(SegmentIntegral& s, const Vec2f& a_ne, const Vec2f& b_ne, float clearance_a_m,
                    float clearance_b_m) const;
  // The sampling of a segment: its length (|b - a|, as beginSegment computes it), its sample
  // count n and 1/n. beginSegment derives it through a chain of a square root and two
  // divisions (about fifty cycles its first reader waits for); the planner computes it for its
  // whole neighbourhood ahead, four segments per segmentSamplings4 call, and begins with it.
  struct Sampling {
    float length_m = 0.0f;
    std::int32_t n = 0;
    float inv_n = 1.0f;
  };
  // Lane l: the sampling of a segment of length length_m[l], equal to beginSegment's bit for bit
  // (the same operations). Reads four lengths, writes four samplings. O(1).
  void segmentSamplings4(const float* length_m, Sampling* out) const;
  // beginSegment with the sampling given: `sampling` must be segmentSamplings4's (or
  // beginSegment's) for length |b - a| computed as (b - a).norm() or as sqrt of (a - b)'s
  // squared norm, which are the same float. Then identical to beginSegment.
  void beginSegment(SegmentIntegral& s, const Vec2f& a_ne, const Vec2f& b_ne, float clearance_a_m,
                    float clearance_b_m, const Sampling& sampling) const;
  bool advanceSegment(SegmentIntegral& s, std::int32_t max_samples) const;
  float segmentValue(const SegmentIntegral& s) const;
  float segmentPartialLowerBound(const SegmentIntegral& s) const;

  // A lower bound of segmentCost from the risk floor of each sample's interpolation square (the
  // risk at the largest of its four centre distances, which bounds the interpolated clearance
  // from above), read at segmentCost's own sample points: one byte per sample instead of four
  // distances and the risk function. On a segment inside the box (the planner's nodes are);
  // otherwise returns a bound from the length alone. May stop early and return any bound >
  // stop_above; a later call goes on from there. Once all samples are floored
  // (s.floor_complete()), segmentPartialLowerBound bounds the samples not yet integrated by
  // their floors too. O(length / res) in all, no allocation.
  float segmentFloorBound(SegmentIntegral& s,
                          float stop_above = std::numeric_limits<float>::infinity()) const;
  // A weaker, about three times cheaper lower bound of the same kind: one read per group of up
  // to three consecutive samples, of the least floor of the 2 x 2 squares the group can fall in.
  // The group spans at most 2h < one cell along the segment, so from the first sample's square
  // its samples move at most one square per axis, in the direction of the segment: the 2 x 2
  // block anchored towards that direction holds them all (groups of two when 2h is within
  // 0.1 % of a cell, of one beyond). Each group adds (its samples) x (the block's least floor)
  // <= the floors of its samples, so the sum is at most segmentFloorBound's. Early stop and
  // resumption as segmentFloorBound; the length alone for a segment not inside the box. O(n/3).
  float segmentCoarseFloorBound(SegmentIntegral& s,
                                float stop_above = std::numeric_limits<float>::infinity()) const;

  // Bounds on segmentCost from the clearances at the two ends (for the planner's pruning; no
  // map access, O(1)). clearanceM is sqrt(2)-Lipschitz (bilinear interpolation of a 1-Lipschitz
  // field), so along the segment clearance <= end clearance + sqrt(2) * distance from that end,
  // which bounds the risk from below over each half (sdd.md, PLAN-05):
  //   segmentCostLowerBound <= segmentCost (a bound on the midpoint sum itself, not only on the
  //   exact integral; the risk part is taken at 99 % against float rounding).
  //   segmentRiskFree true => every sample point has clearance >= radius + influence, so
  //   segmentCost == length exactly.
  float segmentCostLowerBound(float clearance_a_m, float clearance_b_m, float length_m) const;
  // Four segmentCostLowerBound at once, lane l for clearances clearance_a_m[l] and clearance_b_m
  // and length length_m[l]: each lane equals the scalar call bit for bit (the same operations).
  // For the planner's neighbourhood, where the calls are independent and the scalar form waits
  // on its own chain of about twenty dependent operations. Reads and writes four entries. O(1).
  void segmentCostLowerBounds4(const float* clearance_a_m, float clearance_b_m,
                               const float* length_m, float* bound_out) const;
  bool segmentRiskFree(float clearance_a_m, float clearance_b_m, float length_m) const {
    // Along the segment clearance >= max(ca - sqrt2 s, cb - sqrt2 (len - s))
    // >= (ca + cb - sqrt2 len) / 2. Inline: asked once per neighbour of every new node.
    constexpr float kMarginM = 1.0e-3f;
    return 0.5f * (clearance_a_m + clearance_b_m - kSqrt2 * length_m) >=
           params_.vehicle_radius_m + params_.influence_m + kMarginM;
  }

  // Reachability (PLAN-09): the cells the vehicle can get to from `from_ne` on the last refresh,
  // by a 4-connected flood fill over the passable cells, those whose centre lies farther than
  // vehicle_radius_m from every obstacle cell centre. That is half a cell more permissive than
  // stateValid at the centre, so a viewpoint the planner could reach is never called
  // unreachable; a sealed region (the inside of a structure whose walls the sonar has seen, the
  // far side of a gap narrower than the vehicle) is. The flood starts at the cell of `from_ne`,
  // or, when that cell is not passable (the vehicle, or its drifting estimate, is close to a
  // wall), at the nearest passable cell within kReachSeedSearchCells.
  // O(cells) with a fixed queue. False, and reachability unknown (reachable() true everywhere),
  // before a refresh, for a point outside the box or non-finite, or with no passable cell near.
  bool computeReachable(const Vec2f& from_ne);
  static constexpr std::int32_t kReachSeedSearchCells = 8;
  // True when p's cell was reached by the last computeReachable on the current refresh. Before
  // any computation on this refresh: true (unknown is not evidence against a viewpoint). O(1).
  bool reachable(const Vec2f& p_ne) const;
  bool reachableKnown() const { return ready_ && reach_revision_ == revision_; }

  // Reachability through known water (PLAN-20): the same flood, through the passable cells that
  // `grid` labels empty only (the sonar has seen water there), from the vehicle's cell or the
  // nearest such cell within kReachSeedSearchCells. A pocket of water the sonar cleared inside a
  // structure (missed echoes through a wall not yet confirmed) is reachable() while the
  // structure's far side is unseen, since unseen cells are passable; it is not water-reachable,
  // being walled off from the vehicle's water. `grid` must have the geometry of the last
  // refresh (its labels may be newer). O(cells) with the same fixed queue; its own result bit,
  // so reachable() is unchanged. False, and unknown (waterReachable() true everywhere), under
  // the conditions of computeReachable, for another geometry, or with no seed cell near.
  bool computeWaterReachable(const Vec2f& from_ne, const Grid& grid);
  bool waterReachable(const Vec2f& p_ne) const;
  bool waterReachableKnown() const { return ready_ && water_reach_revision_ == revision_; }

  // PLAN-25: whether the camera at p_ne, its axis along axis_rad (clockwise from north), meets an
  // obstacle cell within camera_range_m more than square_rad off the wall's normal there. The
  // normal is the distance field's gradient kWallNormalProbeM in front of the hit (nearer, the
  // interpolation mixes in the obstacle cells' own centres); no gradient (a ridge between two
  // walls) reads oblique. False before a refresh, beyond range, for non-finite input. O(range /
  // half a cell).
  bool cameraAxisOblique(const Vec2f& p_ne, float axis_rad, float square_rad) const {
    return cameraAxisHit(p_ne, axis_rad, square_rad, nullptr) == AxisHit::oblique;
  }
  enum class AxisHit : std::uint8_t { none = 0, square, oblique };
  // The same, telling a square hit from no hit, and the obstacle cell met (when not none and
  // hit_cell is not null).
  AxisHit cameraAxisHit(const Vec2f& p_ne, float axis_rad, float square_rad, CellCoord* hit_cell) const;
  static constexpr float kWallNormalProbeM = 1.0f;

  // Obstacle mask as the last refresh saw it (out-of-bounds reads false).
  bool obstacleAt(const CellCoord& c) const {
    return geometry_.inBounds(c) && obstacle_[static_cast<std::size_t>(geometry_.indexOf(c))] != 0;
  }

  static constexpr std::int32_t kMaxCostSamples = 4 * config::kMaxGridSideCells;
  static_assert(kMaxCostSamples <= INT16_MAX, "SegmentIntegral keeps sample indices in 16 bits");

 private:
  // The camera's range, clamped to the box's diagonal [m].
  float cameraReachM() const;
  // The first obstacle cell the ray from p_ne along axis_ne (unit) meets within reach_m, marched
  // in half cells from where the clearance allows one (shared by PLAN-24 and PLAN-25): true with
  // its distance and cell, false when none (or the ray leaves the box first).
  bool firstObstacleOnAxis(const Vec2f& p_ne, const Vec2f& axis_ne, float reach_m, float& hit_m,
                           CellCoord& hit_cell) const;
  float centreDistM(const CellCoord& c) const {
    return dist_m_[static_cast<std::size_t>(geometry_.indexOf(c))];
  }
  float riskFromClearance(float clearance_m) const;
  // Everything one sample point of a cost integral reads, copied by value: the integrals' inner
  // loops keep it in registers (the compiler must otherwise assume that a store to a float, a
  // running sum, may change the members it reads through `this`). The one definition of the
  // interpolated centre distance, clearance and risk (clearanceM and risk use it too).
  struct SampleKernel {
    const float* dist_m;  // dist_m_, row-major north x east
    float origin_north_m, origin_east_m, inv_res, half_cell_m;
    std::int32_t rows, cols;
    float radius_m, influence_m, inv_influence;
    // The interpolation square of a point: its lower-left centre (i0, j0), clamped into the
    // grid, and the fractions towards the next row and column.
    struct Square {
      std::int32_t i0, j0;
      float fu, fw;
    };
    Square square(float north_m, float east_m) const;
    // Four points at once (GCC vector extensions: SSE2 on x86-64, NEON on aarch64).
    typedef float V4f __attribute__((vector_size(16)));
    typedef std::int32_t V4i __attribute__((vector_size(16)));
    // The slot of a point's square in a table padded by one row and column below the grid
    // (risk_floor_ with stride cols + 1; the coarse table adds its own offset): t_i * stride +
    // t_j, t = trunc(u + 1) of the point's cell coordinates u, square() before its clamp, with
    // the same operations. For a point of the box t is in [0, rows] x [0, cols]. The four-lane
    // form computes each lane as the scalar one does.
    std::int32_t squareSlot(float north_m, float east_m, std::int32_t stride) const;
    V4i squareSlots4(V4f north_m, V4f east_m, std::int32_t stride) const;
    // Sample points first, first + stride, first + 2 stride, first + 3 stride of a segment from
    // a along ab, at (j + 1/2) / n as SegmentIntegral defines them.
    struct Points4 {
      V4f north_m, east_m;
    };
    static Points4 samplePoints4(std::int32_t first, std::int32_t stride, float inv_n,
                                 float a_north_m, float a_east_m, float ab_north_m,
                                 float ab_east_m);
    float centreDistM(const Square& sq) const;
    float centreDistM(float north_m, float east_m) const { return centreDistM(square(north_m, east_m)); }
    __attribute__((always_inline)) float clearanceM(const Square& sq) const {
      const float d = centreDistM(sq) - half_cell_m;
      return d > 0.0f ? d : 0.0f;
    }
    __attribute__((always_inline)) float clearanceM(float north_m, float east_m) const {
      return clearanceM(square(north_m, east_m));
    }
    __attribute__((always_inline)) float riskFromClearance(float clearance_m) const {
      // Written as selects: the sign of the gap changes along a segment near obstacles.
      const float gap = clearance_m - radius_m;
      const float x = 1.0f - gap * inv_influence;
      const float inner = gap >= influence_m ? 0.0f : x * x;
      return gap <= 0.0f ? 1.0f : inner;
    }
  };
  SampleKernel sampleKernel() const {
    return SampleKernel{dist_m_.data(), geometry_.origin_ne.x(), geometry_.origin_ne.y(), inv_res_,
                        0.5f * geometry_.resolution_m, geometry_.cells_north, geometry_.cells_east,
                        params_.vehicle_radius_m, params_.influence_m, inv_influence_};
  }
  bool circleHitsObstacle(const Vec2f& p_ne, float radius_m) const;  // exact scan
  bool capsuleHitsObstacle(const Vec2f& a_ne, const Vec2f& b_ne, float radius_m) const;

  RiskParams params_{};
  float inv_influence_ = 1.0f / RiskParams{}.influence_m;
  GridGeometry geometry_{};
  float inv_res_ = 1.0f;  // 1 / resolution of the last refresh
  bool ready_ = false;
  bool have_grid_revision_ = false;
  std::uint32_t grid_revision_ = 0;
  std::uint32_t revision_ = 0;
  // Per cell: distance from its centre to the nearest obstacle cell centre [m] (kFarM if none).
  std::array<float, static_cast<std::size_t>(config::kMaxGridCells)> dist_m_{};
  // Per interpolation square (by its lower-left centre (i, j)): the risk at the largest of its
  // four centre distances, in 1/kRiskFloorScale, rounded down. Every point of the square has at
  // least this risk. Stored for i in -1 .. rows - 1 and j in -1 .. cols - 1, row-major, (cols +
  // 1) per row, at (i + 1, j + 1), a square below the grid holding its clamped square's floor:
  // a sample point's truncated coordinate t = i + 1 (SampleKernel::square before its clamp)
  // addresses it directly. Rebuilt by refresh and setParams.
  static constexpr float kRiskFloorScale = 255.0f;
  static constexpr std::size_t kRiskFloorSlots =
      static_cast<std::size_t>(config::kMaxGridCells) +
      2 * static_cast<std::size_t>(config::kMaxGridSideCells) + 1;
  std::array<std::uint8_t, kRiskFloorSlots> risk_floor_{};
  // Per 2 x 2 block of squares: the least risk_floor_ of its squares, the block anchored at
  // square (a, b) covering rows a, a + 1 and columns b, b + 1, each clamped into the grid. Stored
  // for anchors -2 .. rows - 1 and -2 .. cols - 1, row-major, (cols + 2) per row, at
  // (a + 2, b + 2): a sample point's unclamped square index then addresses it with no clamp
  // (segmentCoarseFloorBound). Rebuilt with risk_floor_.
  static constexpr std::size_t kCoarseFloorSlots =
      static_cast<std::size_t>(config::kMaxGridCells) +
      4 * static_cast<std::size_t>(config::kMaxGridSideCells) + 4;
  std::array<std::uint8_t, kCoarseFloorSlots> risk_floor_min2_{};
  void rebuildRiskFloor();
  // advanceSegment; with kTrackFloors false the floors of the samples are not summed
  // (floor_before_i is then left as it was), for segmentCost.
  template <bool kTrackFloors>
  bool advanceSamples(SegmentIntegral& s, std::int32_t max_samples) const;
  // The segment-cost bound from a sum of floors (in 1/kRiskFloorScale) over s's samples, or over
  // groups of them each counted once per sample: both floor passes' answer. O(1).
  float floorSumBound(const SegmentIntegral& s, std::uint32_t floor_sum) const;
  // Per cell: 1 if the cell was an obstacle at the last refresh.
  std::array<std::uint8_t, static_cast<std::size_t>(config::kMaxGridCells)> obstacle_{};
  // Per cell: kReachedAny if reached by the last computeReachable (valid while reach_revision_
  // == revision_), kReachedWater by the last computeWaterReachable (water_reach_revision_).
  static constexpr std::uint8_t kReachedAny = 1u;
  static constexpr std::uint8_t kReachedWater = 2u;
  std::array<std::uint8_t, static_cast<std::size_t>(config::kMaxGridCells)> reached_{};
  // Flood-fill queue: every cell enters at most once, so kMaxGridCells entries always suffice.
  std::array<std::int32_t, static_cast<std::size_t>(config::kMaxGridCells)> flood_queue_{};
  std::uint32_t reach_revision_ = 0;
  std::uint32_t water_reach_revision_ = 0;
  // The flood of both: marks `bit` in reached_ for the cells connected to from_ne's cell (or the
  // nearest admitted cell) through admitted cells. False when no seed is found.
  template <typename Admit>
  bool flood(const Vec2f& from_ne, std::uint8_t bit, Admit&& admit);
  // The answer of either: true while unknown, else whether p's cell carries `bit`.
  bool reachedAt(const Vec2f& p_ne, bool known, std::uint8_t bit) const;
  // Scratch of the 1-D lower-envelope pass (one row or column at a time).
  std::array<float, static_cast<std::size_t>(config::kMaxGridSideCells)> line_f_{};
  std::array<float, static_cast<std::size_t>(config::kMaxGridSideCells)> line_d_{};
  std::array<std::int32_t, static_cast<std::size_t>(config::kMaxGridSideCells)> env_v_{};
  std::array<float, static_cast<std::size_t>(config::kMaxGridSideCells) + 1> env_z_{};
};

}  // namespace uvp
