// Fixed-capacity, anytime RRT* in R^2 over the risk map.
//
// - Node pool of config::kMaxTreeNodes, index-based tree (parent, first child, siblings).
// - Neighbour search without allocation: a kBucketSide x kBucketSide grid of buckets over the
//   box. The nodes are kept sorted by bucket (a counting sort, redone once kIndexTail nodes were
//   added since the last; the newest are scanned as a short list), so that the buckets of one
//   row of the grid are one contiguous run of positions: a search reads runs, not lists. k-NN
//   gathers the nodes within a radius (the last k-th distance, grown until k are inside) and
//   selects the k nearest (quickselect); nearest searches ring by ring.
// - Rewiring: k-nearest RRT*, the same rule as OMPL's RRTstar default:
//     k = ceil(rewire_factor * 2^(d+1) * e * (1 + 1/d) * ln(n + 1)), d = 2, rewire_factor = 1.1,
//   where n = nodes in the tree before the new one (k = 36 at n = 1 ... 324 at n = 8191).
//   Neighbours are not limited to the steering range (as in OMPL).
//   The parent is the neighbour of least cost-to-come + edge cost (RiskMap::edgeCost, neighbour
//   -> new: the risk integral plus the directed camera term when the map has one, PLAN-24)
//   whose motion is valid; a neighbour is re-parented to the new node when that (new ->
//   neighbour) is strictly cheaper and valid. Both steps
//   replace exact integrals by lower bounds tightened only when needed (length, end-clearance
//   bound, coarse then full risk floors, exact integral by chunks; RiskMap bound helpers): the
//   same choices as evaluating every neighbour (up to exact float ties), with few integrals
//   (sdd.md PLAN-18).
// - Goal bias: while no node reaches the goal, the goal itself is sampled with probability
//   goal_bias (OMPL samples a GoalState at most once too).
// - Sampler reusing the last best solution (Hernandez et al. 2016): once a path is known, a
//   sample falls with probability path_bias in a disc of path_bias_radius_m around a random point
//   of it; and a new start() on the same goal seeds the tree with the previous path (when still
//   valid), so that a re-plan never returns a costlier path on an unchanged map.
// - Anytime: iterate() runs a slice of a given number of iterations; the best path is updated at
//   the end of every slice (tree path, then shortcut: a segment replaces a run of waypoints only
//   when it is valid and cheaper). The best path is always valid on the map it was planned on.
// - Pool full: the tree stops growing, iterate() returns pool_full at once, the best path stays.
// - Deterministic for a given seed, inputs and call sequence (own xorshift64* generator).
//
// Memory: about 0.59 MB inside the object; place it in static storage. Not thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/config/uvp_config.hpp"
#include "firmware/core/common/geometry.hpp"
#include "firmware/core/plan/path.hpp"
#include "firmware/core/plan/risk_map.hpp"

namespace uvp {

struct RrtParams {
  float steer_range_m = 4.0f;       // longest new edge towards a sample, > 0
  float goal_bias = 0.05f;          // P(sample = goal) while no node reaches the goal, [0, 1]
  float goal_tolerance_m = 0.01f;   // a node this close to the goal reaches it, >= 0
  float rewire_factor = 1.1f;       // s in k = s * k_rrt* * ln(n + 1), >= 1
  float path_bias = 0.3f;           // P(sample near the best path) once one exists, [0, 1]
  float path_bias_radius_m = 2.0f;  // radius of that disc, > 0
  bool shortcut = true;             // shortcut the best path at the end of each slice
  // Skip exact integrals with lower bounds (same choices as evaluating all). false evaluates
  // every neighbour's segment cost exactly, as OMPL does: for tests and comparisons.
  bool bound_pruning = true;
};

enum class RrtStatus : std::uint8_t {
  ok = 0,
  not_started,    // iterate()/revalidate() before a successful start()
  map_not_ready,  // the risk map was never refreshed
  bad_params,     // RrtParams out of range
  bad_input,      // non-finite start or goal
  start_invalid,  // the start fails RiskMap::endpointValid
  goal_invalid,   // the goal fails RiskMap::endpointValid
  map_changed,    // the risk map was refreshed since start()/revalidate(): call revalidate()
  pool_full,      // the node pool is full: the tree no longer grows, the best path is kept
};
const char* describe(RrtStatus s);

struct RrtSlice {
  RrtStatus status = RrtStatus::ok;
  std::uint32_t iterations = 0;   // iterations actually run
  std::uint32_t nodes_added = 0;
  bool improved = false;          // the best path got cheaper (or appeared) in this slice
};

// Work counters since start() (for benches and tests; they wrap only after 2^64 events).
struct RrtStats {
  std::uint64_t cost_evaluations = 0;  // segment integrals evaluated to the end
  std::uint64_t cost_samples = 0;      // risk samples taken by them (and by abandoned ones)
  std::uint64_t floor_samples = 0;     // sample points read by the risk-floor bound
  std::uint64_t coarse_floor_samples = 0;  // sample points covered by the coarse floor bound
  std::uint64_t motion_checks = 0;     // RiskMap::motionValid calls
  std::uint64_t rewire_cost_evaluations = 0;  // of which in the rewiring step
  std::uint64_t rewire_cost_samples = 0;      // samples taken in the rewiring step
  std::uint64_t cost_pruned = 0;       // segment costs settled by the bounds without an integral
  std::uint64_t rewires = 0;           // neighbours re-parented to a new node
  // Parent choices that ended without an exact least key and took the nearest node instead
  // (defined, never expected: each refinement makes progress, so the heap runs empty first).
  std::uint64_t parent_fallbacks = 0;
};

class RrtStar {
 public:
  static constexpr std::size_t kCapacity = config::kMaxTreeNodes;
  // Largest neighbourhood: k at n = kCapacity - 1 with rewire_factor 1.1 is 324.
  static constexpr std::size_t kMaxNeighbours = 400;
  static constexpr std::int32_t kBucketSide = 32;       // buckets per side of the box
  static constexpr std::size_t kIndexTail = 64;         // unsorted newest nodes before a re-sort
  static constexpr std::size_t kKnnBins = 64;           // k-NN selection: distance bins
  static constexpr std::size_t kShortcutWindow = 16;    // waypoints looked ahead per shortcut
  static constexpr float kFloorMinLengthCells = 8.0f;   // risk floors only on longer segments
  static constexpr std::int32_t kIntegralChunk = 16;    // exact integral: samples per bound update

  // Validates and adopts parameters (bad_params and no change otherwise). Takes effect at the
  // next start(). O(1).
  RrtStatus setParams(const RrtParams& params);
  const RrtParams& params() const { return params_; }

  // Starts a new plan: clears the tree, roots it at `start_ne`. If the previous best path leads
  // to the same goal and is still valid on `map`, it is joined to the new start (cheapest valid
  // connection to one of its waypoints) and seeds the tree: the plan starts with that solution.
  // Fails (and plans nothing) for non-finite input, an unready map, or an invalid start or goal.
  // O(capacity) to clear + O(path points) map queries.
  RrtStatus start(const RiskMap& map, const Vec2f& start_ne, const Vec2f& goal_ne,
                  std::uint32_t seed);

  // Runs up to `iterations` RRT* iterations on `map` (the one given to start()/revalidate()).
  // Each iteration: sample, nearest, steer, motion check, k-nearest, choose parent, insert,
  // rewire. Bounded: O(iterations * kMaxNeighbours * segment work). Never allocates.
  RrtSlice iterate(const RiskMap& map, std::uint32_t iterations);

  // After the map changed: if the best path is still valid it is kept (its cost recomputed on
  // the new map) and seeds a fresh tree; otherwise it is dropped. Either way the tree restarts
  // from the same start and goal, and later iterate() calls re-plan. `path_kept` tells which.
  // start_invalid / goal_invalid when the map now blocks them (best path dropped).
  RrtStatus revalidate(const RiskMap& map, bool& path_kept);

  // Forgets the remembered best path (a new goal or mission). O(1).
  void forgetSolution();

  bool started() const { return started_; }
  bool hasSolution() const { return has_best_; }
  const Path& bestPath() const { return best_; }
  // Cost of bestPath() (+infinity without solution).
  float bestCost() const;
  std::size_t nodeCount() const { return node_count_; }
  // Position of node i, i < nodeCount() (node 0 is the start).
  const Vec2f& nodePosition(std::size_t i) const { return pos_[i]; }
  bool poolFull() const { return node_count_ >= kCapacity; }
  std::uint64_t iterationsDone() const { return iterations_done_; }
  // Times a solution could not be stored because it had more than kMaxPathPoints waypoints.
  std::uint32_t pathOverflows() const { return path_overflows_; }
  const RrtStats& stats() const { return stats_; }
  const Vec2f& startPoint() const { return start_; }
  const Vec2f& goalPoint() const { return goal_; }

  // Test support: parents form a tree rooted at node 0, child lists match parents, every cost
  // equals parent cost + edge cost (relative 1e-4; map.edgeCost from parent to child) and every
  // edge passes map.motionValid.
  // O(nodes * depth); not for the control loop.
  bool invariantsHold(const RiskMap& map) const;
  // Test support: runs the k-NN search for q on the current tree and checks it against a scan
  // of every node: min(k, nodes) distinct nodes with their true squared distances, and no node
  // left out closer than one taken. Uses the neighbour scratch: not during iterate(). O(nodes).
  bool nearestKExact(const Vec2f& q, std::size_t k);
  // Test support: the shortcut's bounded cost test (costBelow) for the segment between nodes a
  // and b against `limit`, checked against the exact edgeCost (segmentCost, plus the camera term
  // when the map has one): true when it answers "below" exactly when edgeCost < limit, and then
  // with edgeCost's value, bit for bit. False
  // for a node index out of range. O(segment length).
  bool costBelowExact(const RiskMap& map, std::size_t a, std::size_t b, float limit);

 private:
  using Index = std::int32_t;
  static constexpr Index kNone = -1;

  std::uint32_t nextRandom();
  float uniform01();
  Vec2f sample(const RiskMap& map);
  void resetTree(const RiskMap& map);
  Index addNode(const RiskMap& map, const Vec2f& p, Index parent, float inc_cost);
  void linkChild(Index parent, Index child);
  void unlinkChild(Index child);
  void propagateCosts(Index root);
  // Re-parents `child` under `new_parent` with edge cost `inc_cost` (new_parent -> child) and
  // carries the change of cost down its subtree.
  void rewire(Index child, Index new_parent, float inc_cost);
  std::int32_t bucketOf(const Vec2f& p) const;
  void sortNodesByBucket();  // the bucket index: all nodes, counting sort by bucket, O(n + buckets)
  Index nearest(const Vec2f& q) const;
  float cost(const RiskMap& map, const Vec2f& a, const Vec2f& b) {
    ++stats_.cost_evaluations;
    return map.edgeCost(a, b);
  }
  // True, with the exact cost of the segment between nodes a and b (== cost()), when that
  // cost is below `limit`; false, the cost left unknown, when a lower bound reaches `limit`.
  bool costBelow(const RiskMap& map, std::size_t a, std::size_t b, float limit, float& cost_out);
  bool valid(const RiskMap& map, const Vec2f& a, const Vec2f& b) {
    ++stats_.motion_checks;
    return map.motionValid(a, b);
  }
  // The k nearest nodes of q into nb_idx_ / nb_d2_ (in no particular order); returns their count
  // (min(k, nodes)). Exact: every node closer than the k-th is among them.
  std::size_t nearestK(const Vec2f& q, std::size_t k);
  // Nodes within sqrt(r2) of q into cand_idx_ / cand_d2_; returns their count.
  std::size_t gatherWithin(const Vec2f& q, float r2);
  void step(const RiskMap& map, RrtSlice& slice);
  bool seedWithPath(const RiskMap& map, const Path& previous);
  bool updateBest(const RiskMap& map);

  RrtParams params_{};
  bool started_ = false;
  Vec2f start_{0.0f, 0.0f};
  Vec2f goal_{0.0f, 0.0f};
  std::uint32_t map_revision_ = 0;
  std::uint64_t rng_ = 1;
  std::uint64_t iterations_done_ = 0;
  std::uint32_t path_overflows_ = 0;
  RrtStats stats_{};

  // Box and buckets (from the map at start()).
  Vec2f origin_ne_{0.0f, 0.0f};
  Vec2f size_ne_{0.0f, 0.0f};
  float bucket_m_ = 1.0f;
  std::int32_t buckets_north_ = 1;
  std::int32_t buckets_east_ = 1;
  // Bucket index: sorted_* hold nodes 0 .. sorted_count_ - 1 ordered by bucket (by node index
  // within one), bucket b's run is [bucket_start_[b], bucket_start_[b + 1]); nodes from
  // sorted_count_ on are the unsorted tail (fewer than kIndexTail).
  static constexpr std::size_t kBuckets = static_cast<std::size_t>(kBucketSide * kBucketSide);
  std::array<std::int32_t, kBuckets + 1> bucket_start_{};
  std::array<std::int32_t, kBuckets> bucket_fill_{};  // scratch of the sort
  std::size_t sorted_count_ = 0;
  float knn_r2_ = 0.0f;  // search radius^2 for the next k-NN: 1.3 x the last k-th distance^2

  // Node pool (struct of arrays).
  std::size_t node_count_ = 0;
  std::array<Vec2f, kCapacity> pos_{};
  std::array<float, kCapacity> cost_{};      // cost-to-come from the root [m]
  std::array<float, kCapacity> inc_{};       // cost of the edge from the parent [m]
  std::array<float, kCapacity> clear_{};     // RiskMap::clearanceM at the node [m]
  std::array<Index, kCapacity> parent_{};
  std::array<Index, kCapacity> first_child_{};
  std::array<Index, kCapacity> next_sibling_{};
  std::array<Index, kCapacity> prev_sibling_{};
  std::array<std::uint16_t, kCapacity> bucket_{};  // bucketOf(pos_)
  std::array<Index, kCapacity> sorted_idx_{};
  std::array<Vec2f, kCapacity> sorted_pos_{};
  // k-NN candidates (within the search radius; all nodes at most).
  std::array<Index, kCapacity> cand_idx_{};
  std::array<float, kCapacity> cand_d2_{};
  std::array<std::uint8_t, kCapacity> cand_bin_{};  // nearestK: each candidate's distance bin
  Index goal_node_ = kNone;
  float extracted_goal_cost_ = 0.0f;  // tree goal cost at the last extraction

  // Best path.
  bool has_best_ = false;
  Path best_{};

  // Scratch (per iteration / per extraction).
  std::array<Index, kMaxNeighbours> nb_idx_{};
  std::array<float, kMaxNeighbours> nb_d2_{};
  std::array<float, kMaxNeighbours> nb_len_{};  // sqrt(nb_d2_), once per iteration
  std::array<float, kMaxNeighbours> nb_clear_{};   // clear_ of the neighbour, copied in order
  std::array<RiskMap::Sampling, kMaxNeighbours> nb_sampling_{};  // of neighbour -> new
  std::array<float, kMaxNeighbours> nb_risk_{};    // exact risk integral once nb_exact_
  std::array<float, kMaxNeighbours> nb_inc_{};     // exact edge cost neighbour -> new once nb_exact_
                                                   // and nb_cam_done_ (camera term, PLAN-24)
  std::array<bool, kMaxNeighbours> nb_exact_{};
  std::array<bool, kMaxNeighbours> nb_cam_done_{};
  // 1: end-clearance bound; 2: risk floors; 3: exact integral (in progress until nb_exact_).
  std::array<std::uint8_t, kMaxNeighbours> nb_level_{};
  std::array<SegmentIntegral, kMaxNeighbours> nb_int_{};  // partial integrals neighbour -> new
  SegmentIntegral shortcut_int_{};                        // costBelow's integral
  std::array<std::int8_t, kMaxNeighbours> nb_valid_{};  // 0 unknown, 1 valid, -1 invalid
  std::array<float, kMaxNeighbours> nb_bound_{};   // lower bound of the edge cost (exact once nb_exact_)
  std::array<std::uint16_t, kMaxNeighbours> rewire_open_{};  // neighbours a rewire may improve
  // Parent-choice heap: each entry carries its key, so a sift compares without an indirection.
  struct HeapEntry {
    float key;
    std::uint16_t item;  // neighbour slot
  };
  static_assert(sizeof(HeapEntry) == 8, "heap entries are blended as 64-bit words");
  // The heap, then slots of infinite keys: one past the end while refining (the sentinel), up
  // to 2m during the construction.
  std::array<HeapEntry, 2 * kMaxNeighbours + 1> heap_{};
  std::array<Index, kCapacity> stack_{};
  std::array<Index, kCapacity> chain_{};
  Path candidate_{};
};

}  // namespace uvp
