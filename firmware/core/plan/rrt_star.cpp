#include "firmware/core/plan/rrt_star.hpp"

#include <cmath>
#include <limits>

namespace uvp {

namespace {

constexpr float kE = 2.71828182845904523536f;
// k_rrt* for d = 2: 2^(d+1) * e * (1 + 1/d).
constexpr float kKrrtStar2d = 8.0f * kE * 1.5f;
constexpr float kInfCost = std::numeric_limits<float>::infinity();

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

float clampF(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

}  // namespace

const char* describe(RrtStatus s) {
  switch (s) {
    case RrtStatus::ok: return "ok";
    case RrtStatus::not_started: return "planner not started (call start() first)";
    case RrtStatus::map_not_ready: return "risk map never refreshed";
    case RrtStatus::bad_params: return "RRT* parameters out of range";
    case RrtStatus::bad_input: return "start or goal not finite";
    case RrtStatus::start_invalid: return "start state invalid on the risk map";
    case RrtStatus::goal_invalid: return "goal state invalid on the risk map";
    case RrtStatus::map_changed: return "risk map refreshed since start: call revalidate()";
    case RrtStatus::pool_full: return "node pool full: tree no longer grows, best path kept";
  }
  return "invalid status";
}

RrtStatus RrtStar::setParams(const RrtParams& p) {
  const bool finite = std::isfinite(p.steer_range_m) && std::isfinite(p.goal_bias) &&
                      std::isfinite(p.goal_tolerance_m) && std::isfinite(p.rewire_factor) &&
                      std::isfinite(p.path_bias) && std::isfinite(p.path_bias_radius_m);
  if (!finite || p.steer_range_m <= 0.0f || p.goal_bias < 0.0f || p.goal_bias > 1.0f ||
      p.goal_tolerance_m < 0.0f || p.rewire_factor < 1.0f || p.path_bias < 0.0f ||
      p.path_bias > 1.0f || p.path_bias_radius_m <= 0.0f) {
    return RrtStatus::bad_params;
  }
  // The neighbourhood must fit the scratch arrays at full pool.
  const float k_max = std::ceil(p.rewire_factor * kKrrtStar2d *
                                std::log(static_cast<float>(kCapacity)));
  if (k_max > static_cast<float>(kMaxNeighbours)) return RrtStatus::bad_params;
  params_ = p;
  return RrtStatus::ok;
}

float RrtStar::bestCost() const { return has_best_ ? best_.cost : kInfCost; }

void RrtStar::forgetSolution() {
  has_best_ = false;
  best_.clear();
}

std::uint32_t RrtStar::nextRandom() {
  // xorshift64* (Vigna): fixed arithmetic, identical on every platform.
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  return static_cast<std::uint32_t>((rng_ * 0x2545F4914F6CDD1Dull) >> 32);
}

float RrtStar::uniform01() {
  return static_cast<float>(nextRandom() >> 8) * (1.0f / 16777216.0f);
}

void RrtStar::resetTree(const RiskMap& map) {
  const GridGeometry& g = map.geometry();
  origin_ne_ = g.origin_ne;
  size_ne_ = g.sizeM();
  const float side = size_ne_.x() > size_ne_.y() ? size_ne_.x() : size_ne_.y();
  bucket_m_ = side / static_cast<float>(kBucketSide);
  buckets_north_ = static_cast<std::int32_t>(std::ceil(size_ne_.x() / bucket_m_));
  buckets_east_ = static_cast<std::int32_t>(std::ceil(size_ne_.y() / bucket_m_));
  if (buckets_north_ < 1) buckets_north_ = 1;
  if (buckets_east_ < 1) buckets_east_ = 1;
  if (buckets_north_ > kBucketSide) buckets_north_ = kBucketSide;
  if (buckets_east_ > kBucketSide) buckets_east_ = kBucketSide;
  node_count_ = 0;
  sorted_count_ = 0;
  for (std::int32_t& c : bucket_start_) c = 0;
  knn_r2_ = 0.0f;
  goal_node_ = kNone;
  extracted_goal_cost_ = kInfCost;
  map_revision_ = map.revision();
}

std::int32_t RrtStar::bucketOf(const Vec2f& p) const {
  // Truncation, not floor: the two differ only below 0, which the clamp maps to 0 either way.
  std::int32_t bn = static_cast<std::int32_t>((p.x() - origin_ne_.x()) / bucket_m_);
  std::int32_t be = static_cast<std::int32_t>((p.y() - origin_ne_.y()) / bucket_m_);
  bn = bn < 0 ? 0 : (bn >= buckets_north_ ? buckets_north_ - 1 : bn);
  be = be < 0 ? 0 : (be >= buckets_east_ ? buckets_east_ - 1 : be);
  return bn * kBucketSide + be;
}

void RrtStar::linkChild(Index parent, Index child) {
  const std::size_t p = static_cast<std::size_t>(parent);
  const std::size_t c = static_cast<std::size_t>(child);
  parent_[c] = parent;
  prev_sibling_[c] = kNone;
  next_sibling_[c] = first_child_[p];
  if (first_child_[p] != kNone) prev_sibling_[static_cast<std::size_t>(first_child_[p])] = child;
  first_child_[p] = child;
}

void RrtStar::unlinkChild(Index child) {
  const std::size_t c = static_cast<std::size_t>(child);
  const Index parent = parent_[c];
  if (parent == kNone) return;
  const Index prev = prev_sibling_[c];
  const Index next = next_sibling_[c];
  if (prev != kNone) {
    next_sibling_[static_cast<std::size_t>(prev)] = next;
  } else {
    first_child_[static_cast<std::size_t>(parent)] = next;
  }
  if (next != kNone) prev_sibling_[static_cast<std::size_t>(next)] = prev;
  parent_[c] = kNone;
  prev_sibling_[c] = kNone;
  next_sibling_[c] = kNone;
}

RrtStar::Index RrtStar::addNode(const RiskMap& map, const Vec2f& p, Index parent, float inc_cost) {
  if (node_count_ >= kCapacity) return kNone;
  const Index i = static_cast<Index>(node_count_++);
  const std::size_t u = static_cast<std::size_t>(i);
  pos_[u] = p;
  inc_[u] = inc_cost;
  clear_[u] = map.clearanceM(p);
  first_child_[u] = kNone;
  next_sibling_[u] = kNone;
  prev_sibling_[u] = kNone;
  parent_[u] = kNone;
  if (parent != kNone) {
    cost_[u] = cost_[static_cast<std::size_t>(parent)] + inc_cost;
    linkChild(parent, i);
  } else {
    cost_[u] = 0.0f;
  }
  bucket_[u] = static_cast<std::uint16_t>(bucketOf(p));
  if (node_count_ - sorted_count_ >= kIndexTail) sortNodesByBucket();
  return i;
}

void RrtStar::propagateCosts(Index root) {
  // Explicit stack: every node is pushed at most once (it is a tree), so top < kCapacity.
  std::size_t top = 0;
  stack_[top++] = root;
  while (top > 0) {
    const Index u = stack_[--top];
    const float cu = cost_[static_cast<std::size_t>(u)];
    for (Index c = first_child_[static_cast<std::size_t>(u)]; c != kNone;
         c = next_sibling_[static_cast<std::size_t>(c)]) {
      cost_[static_cast<std::size_t>(c)] = cu + inc_[static_cast<std::size_t>(c)];
      if (top < kCapacity) stack_[top++] = c;
    }
  }
}

void RrtStar::sortNodesByBucket() {
  // Counting sort: bucket sizes, their prefix sums (the runs), then every node into its run in
  // node order. O(nodes + buckets).
  for (std::int32_t& c : bucket_start_) c = 0;
  for (std::size_t i = 0; i < node_count_; ++i) ++bucket_start_[bucket_[i] + 1u];
  for (std::size_t b = 0; b < kBuckets; ++b) {
    bucket_start_[b + 1] += bucket_start_[b];
    bucket_fill_[b] = bucket_start_[b];
  }
  for (std::size_t i = 0; i < node_count_; ++i) {
    const std::size_t slot = static_cast<std::size_t>(bucket_fill_[bucket_[i]]++);
    sorted_idx_[slot] = static_cast<Index>(i);
    sorted_pos_[slot] = pos_[i];
  }
  sorted_count_ = node_count_;
}

RrtStar::Index RrtStar::nearest(const Vec2f& q) const {
  Index best = kNone;
  float best_d2 = kInfCost;
  for (std::size_t i = sorted_count_; i < node_count_; ++i) {  // the unsorted tail
    const float d2 = (pos_[i] - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<Index>(i);
    }
  }
  const std::int32_t b = bucketOf(q);
  const std::int32_t bn = b / kBucketSide;
  const std::int32_t be = b % kBucketSide;
  // One run of buckets of a row, [e0, e1] clipped to the grid.
  auto scanRun = [&](std::int32_t row, std::int32_t e0, std::int32_t e1) {
    if (row < 0 || row >= buckets_north_) return;
    e0 = e0 < 0 ? 0 : e0;
    e1 = e1 >= buckets_east_ ? buckets_east_ - 1 : e1;
    if (e0 > e1) return;
    const std::size_t first = static_cast<std::size_t>(row * kBucketSide + e0);
    const std::size_t last = static_cast<std::size_t>(row * kBucketSide + e1);
    const std::int32_t end = bucket_start_[last + 1];
    for (std::int32_t s = bucket_start_[first]; s < end; ++s) {
      const float d2 = (sorted_pos_[static_cast<std::size_t>(s)] - q).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = sorted_idx_[static_cast<std::size_t>(s)];
      }
    }
  };
  for (std::int32_t ring = 0; ring <= kBucketSide; ++ring) {
    if (best != kNone) {
      // Every node in this ring or beyond is at least (ring - 1) buckets away.
      const float gap = static_cast<float>(ring - 1) * bucket_m_;
      if (gap > 0.0f && gap * gap >= best_d2) break;
    }
    if (ring > 0 && bn - ring < 0 && be - ring < 0 && bn + ring >= buckets_north_ &&
        be + ring >= buckets_east_) {
      break;  // the ring lies wholly outside the grid: everything was scanned
    }
    if (ring == 0) {
      scanRun(bn, be, be);
      continue;
    }
    scanRun(bn - ring, be - ring, be + ring);  // the ring's two full rows
    scanRun(bn + ring, be - ring, be + ring);
    for (std::int32_t i = bn - ring + 1; i <= bn + ring - 1; ++i) {  // its two side columns
      scanRun(i, be - ring, be - ring);
      scanRun(i, be + ring, be + ring);
    }
  }
  return best;
}

std::size_t RrtStar::gatherWithin(const Vec2f& q, float r2) {
  const float r = std::sqrt(r2);
  const std::int32_t lo = bucketOf(q - Vec2f(r, r));  // bucketOf clamps into the grid
  const std::int32_t hi = bucketOf(q + Vec2f(r, r));
  const std::int32_t n0 = lo / kBucketSide, e0 = lo % kBucketSide;
  const std::int32_t n1 = hi / kBucketSide, e1 = hi % kBucketSide;
  std::size_t count = 0;
  // Written without a branch per node: the slot is always written, kept when inside. Each node
  // is read once (runs of distinct buckets, then the tail), so count <= node_count_.
  for (std::int32_t row = n0; row <= n1; ++row) {
    const std::int32_t end = bucket_start_[static_cast<std::size_t>(row * kBucketSide + e1) + 1];
    for (std::int32_t s = bucket_start_[static_cast<std::size_t>(row * kBucketSide + e0)]; s < end;
         ++s) {
      const float d2 = (sorted_pos_[static_cast<std::size_t>(s)] - q).squaredNorm();
      cand_idx_[count] = sorted_idx_[static_cast<std::size_t>(s)];
      cand_d2_[count] = d2;
      count += d2 <= r2 ? 1u : 0u;
    }
  }
  for (std::size_t i = sorted_count_; i < node_count_; ++i) {
    const float d2 = (pos_[i] - q).squaredNorm();
    cand_idx_[count] = static_cast<Index>(i);
    cand_d2_[count] = d2;
    count += d2 <= r2 ? 1u : 0u;
  }
  return count;
}

std::size_t RrtStar::nearestK(const Vec2f& q, std::size_t k) {
  if (k >= node_count_) {  // all of them
    for (std::size_t i = 0; i < node_count_; ++i) {
      nb_idx_[i] = static_cast<Index>(i);
      nb_d2_[i] = (pos_[i] - q).squaredNorm();
    }
    return node_count_;
  }
  // Radius: the last k-th distance (with a margin), doubled in area until k nodes lie within.
  // Once it covers the box's diagonal every node is inside, so the loop ends by then: from the
  // floor (a quarter bucket) that takes fewer than 2 log2(4 * kBucketSide * sqrt 2) + 1 < 20
  // doublings; 64 is a bound, never reached.
  const float floor_r2 = 0.0625f * bucket_m_ * bucket_m_;
  float r2 = knn_r2_ > floor_r2 ? knn_r2_ : floor_r2;
  std::size_t count = 0;
  for (int attempt = 0; attempt < 64; ++attempt) {
    count = gatherWithin(q, r2);
    if (count >= k) break;
    r2 *= 2.0f;
  }
  if (count < k) {  // cannot happen (see above); be defined anyway: every node, r2 their farthest
    for (std::size_t i = 0; i < node_count_; ++i) {
      cand_idx_[i] = static_cast<Index>(i);
      cand_d2_[i] = (pos_[i] - q).squaredNorm();
      r2 = cand_d2_[i] > r2 ? cand_d2_[i] : r2;
    }
    count = node_count_;
  }
  // Selection by distance bins: the candidates' squared distances, in [0, r2], fall into
  // kKnnBins bins of equal width (equal area, so about equally full for an even tree). Every
  // node of a bin below the one holding the k-th distance is among the k nearest; from that
  // bin only the missing few are chosen, by quickselect. The passes over the candidates have
  // no branch that depends on a distance (a quickselect over all of them mispredicts about
  // every other comparison).
  // Bin kKnnBins holds the distances equal to r2 (d2 <= r2 for every candidate).
  std::array<std::uint16_t, kKnnBins + 1> bins{};
  const float bin_scale = static_cast<float>(kKnnBins) / r2;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t b = static_cast<std::uint8_t>(cand_d2_[i] * bin_scale);  // monotone in d2
    cand_bin_[i] = b;
    ++bins[b];
  }
  std::int32_t kth_bin = 0;
  std::size_t below = 0;  // candidates in the bins before kth_bin (< k)
  for (std::size_t b = 0; b <= kKnnBins; ++b) {
    if (below + bins[b] >= k) {
      kth_bin = static_cast<std::int32_t>(b);
      break;
    }
    below += bins[b];
  }
  // One pass: bins below kth_bin go straight to the result, kth_bin's nodes to the front of
  // the candidate arrays (written at or before the slot read, so nothing unread is lost).
  std::size_t taken = 0, tied = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::int32_t b = cand_bin_[i];
    const Index idx = cand_idx_[i];
    const float d2 = cand_d2_[i];
    nb_idx_[taken] = idx;  // taken <= below < k: always a slot of the result
    nb_d2_[taken] = d2;
    // Sign bits, not ?: (which GCC turned into a branch): b < kth_bin, b == kth_bin, both < 2^31.
    taken += static_cast<std::uint32_t>(b - kth_bin) >> 31;
    cand_idx_[tied] = idx;
    cand_d2_[tied] = d2;
    tied += static_cast<std::uint32_t>((b ^ kth_bin) - 1) >> 31;
  }
  const std::size_t want = k - below;  // >= 1, <= tied
  // Quickselect (Hoare partition, median of three) of the `want` smallest of kth_bin's nodes:
  // afterwards they are in cand_*[0, want). Each round leaves a strictly smaller range around
  // position want - 1, so there are fewer rounds than nodes; every inner scan stops at the
  // range's ends.
  std::size_t lo = 0, hi = tied - 1;
  const std::size_t target = want - 1;
  for (std::size_t round = 0; round < tied && lo < hi; ++round) {
    const std::size_t mid = lo + (hi - lo) / 2;
    const float a = cand_d2_[lo], b = cand_d2_[mid], c = cand_d2_[hi];
    const float pivot = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));
    std::size_t i = lo, j = hi;
    while (i <= j) {
      while (i <= hi && cand_d2_[i] < pivot) ++i;
      while (j > lo && cand_d2_[j] > pivot) --j;
      if (i > j) break;
      const float td = cand_d2_[i];
      cand_d2_[i] = cand_d2_[j];
      cand_d2_[j] = td;
      const Index ti = cand_idx_[i];
      cand_idx_[i] = cand_idx_[j];
      cand_idx_[j] = ti;
      ++i;
      if (j == 0) break;
      --j;
    }
    // Now [lo, j] <= pivot <= [i, hi], and anything strictly between equals the pivot.
    if (target <= j && j < hi) {
      hi = j;
    } else if (target >= i) {
      lo = i;
    } else {
      break;
    }
  }
  float kth_d2 = 0.0f;
  for (std::size_t i = 0; i < want; ++i) {
    nb_idx_[below + i] = cand_idx_[i];
    nb_d2_[below + i] = cand_d2_[i];
    kth_d2 = cand_d2_[i] > kth_d2 ? cand_d2_[i] : kth_d2;
  }
  knn_r2_ = 1.3f * kth_d2;
  return k;
}

Vec2f RrtStar::sample(const RiskMap& map) {
  (void)map;
  if (goal_node_ == kNone && uniform01() < params_.goal_bias) return goal_;
  if (has_best_ && best_.points_ne.size() >= 2 && uniform01() < params_.path_bias) {
    const std::size_t segs = best_.points_ne.size() - 1;
    std::size_t i = static_cast<std::size_t>(uniform01() * static_cast<float>(segs));
    if (i >= segs) i = segs - 1;
    const Vec2f& a = best_.points_ne[i];
    const Vec2f& b = best_.points_ne[i + 1];
    const Vec2f on_path = a + uniform01() * (b - a);
    Vec2f offset(0.0f, 0.0f);
    for (int tries = 0; tries < 8; ++tries) {  // rejection sampling of the unit disc
      const Vec2f u(2.0f * uniform01() - 1.0f, 2.0f * uniform01() - 1.0f);
      if (u.squaredNorm() <= 1.0f) {
        offset = u * params_.path_bias_radius_m;
        break;
      }
    }
    const Vec2f p = on_path + offset;
    // Keep it inside the box (a hair inside the far edges, which are excluded).
    const Vec2f hi = origin_ne_ + size_ne_ * 0.99999f;
    return Vec2f(clampF(p.x(), origin_ne_.x(), hi.x()), clampF(p.y(), origin_ne_.y(), hi.y()));
  }
  return origin_ne_ + Vec2f(uniform01() * size_ne_.x(), uniform01() * size_ne_.y());
}

void RrtStar::step(const RiskMap& map, RrtSlice& slice) {
  const Vec2f x_rand = sample(map);
  const Index near = nearest(x_rand);
  if (near == kNone) return;
  const Vec2f& p_near = pos_[static_cast<std::size_t>(near)];
  const float d = (x_rand - p_near).norm();
  if (!(d > 1.0e-6f)) return;  // duplicate state: nothing to add
  const Vec2f x_new = d > params_.steer_range_m
                          ? Vec2f(p_near + (x_rand - p_near) * (params_.steer_range_m / d))
                          : x_rand;
  if (!valid(map, p_near, x_new)) return;

  // k-nearest neighbourhood of the new state (the tree before insertion).
  std::size_t k = static_cast<std::size_t>(std::ceil(
      params_.rewire_factor * kKrrtStar2d * std::log(static_cast<float>(node_count_ + 1))));
  if (k > kMaxNeighbours) k = kMaxNeighbours;
  if (k < 1) k = 1;
  const std::size_t m = nearestK(x_new, k);

  // Choose the parent: best-first over keys (lower bound cost + length, then exact cost + edge
  // cost); the first element popped with an exact key and a valid motion is the cheapest valid.
  // heap_[heap_size] is always an entry with an infinite key, so a sift compares a node's two
  // children without asking whether the right one exists.
  const HeapEntry sentinel{kInfCost, 0};
  std::size_t heap_size = 0;
  auto heapPush = [&](std::size_t item, float key) {
    std::size_t c = heap_size++;
    heap_[heap_size] = sentinel;
    while (c > 0) {
      const std::size_t p = (c - 1) / 2;
      if (heap_[p].key <= key) break;
      heap_[c] = heap_[p];
      c = p;
    }
    heap_[c] = HeapEntry{key, static_cast<std::uint16_t>(item)};
  };
  // Places `e` at slot c or below it (c's subtrees are heaps). O(log heap_size).
  auto heapSiftDown = [&](std::size_t c, const HeapEntry e) {
    for (;;) {  // bound: c at least doubles per level, so log2(heap_size) levels
      const std::size_t l = 2 * c + 1;
      if (l >= heap_size) break;
      const std::size_t s = l + (heap_[l + 1].key < heap_[l].key ? 1u : 0u);  // l + 1: sentinel
      if (heap_[s].key >= e.key) break;
      heap_[c] = heap_[s];
      c = s;
    }
    heap_[c] = e;
  };
  auto heapPop = [&]() -> std::size_t {
    const std::size_t top = heap_[0].item;
    const HeapEntry last = heap_[--heap_size];
    heap_[heap_size] = sentinel;
    if (heap_size > 0) heapSiftDown(0, last);
    return top;
  };
  // Keys are lower bounds of cost-to-come + edge cost: exact when the end clearances prove the
  // edge risk-free, else the end-clearance bound (RiskMap::segmentCostLowerBound), four
  // neighbours at a time; refine() tightens it to the partial-integral bound
  // (RiskMap::segmentPartialLowerBound), which becomes exact at the integral's end.
  const float clear_new = map.clearanceM(x_new);
  for (std::size_t i = 0; i < m; ++i) {
    nb_len_[i] = std::sqrt(nb_d2_[i]);
    nb_clear_[i] = clear_[static_cast<std::size_t>(nb_idx_[i])];
    nb_valid_[i] = (nb_idx_[i] == near) ? 1 : 0;
  }
  // Four neighbours per call, up to m rounded up to a multiple of four (kMaxNeighbours is one):
  // the entries past m are stale but finite, and what is computed from them is never read.
  // The end-clearance bounds, and each neighbour's sampling (sample count and 1/n) for
  // beginSegment, computed here instead of on the refinement's path, where the square root and
  // two divisions held up the floor pass that reads them.
  static_assert(kMaxNeighbours % 4 == 0, "the set-up works in fours");
  for (std::size_t f = 0; f < m; f += 4) {
    map.segmentCostLowerBounds4(&nb_clear_[f], clear_new, &nb_len_[f], &nb_bound_[f]);
    map.segmentSamplings4(&nb_len_[f], &nb_sampling_[f]);
  }
  std::uint64_t risk_free = 0;
  // With the camera term (PLAN-24) an edge's cost is its risk integral plus a directed term that
  // is never negative: every bound of the integral stays a bound of the edge cost, and the term
  // is added once the integral is exact (nb_cam_done_).
  const bool camera_aware = map.cameraAware();
  for (std::size_t i = 0; i < m; ++i) {
    const float len = nb_len_[i];
    // Risk-free: the cost is the length, == segmentCost bit for bit (all risk samples are 0).
    const bool exact = map.segmentRiskFree(nb_clear_[i], clear_new, len);
    nb_exact_[i] = exact;
    nb_risk_[i] = len;  // read only once nb_exact_
    nb_inc_[i] = len;
    nb_cam_done_[i] = !camera_aware;
    nb_level_[i] = exact ? 3 : 1;
    nb_bound_[i] = exact ? len : nb_bound_[i];
    risk_free += exact ? 1u : 0u;
    heap_[i] = HeapEntry{cost_[static_cast<std::size_t>(nb_idx_[i])] + nb_bound_[i],
                         static_cast<std::uint16_t>(i)};
  }
  stats_.cost_pruned += risk_free;
  // Floyd's heap construction, O(m): every entry sifted down from the last parent up.
  heap_size = m;
  // Every sift of the construction runs its node's whole height with selects and no branch on
  // a key (a sift's stop mispredicts about every other time): where the entry has found its
  // place the remaining levels rewrite it in place. Slots m .. 2m hold infinite keys, so a
  // node's children are always readable. O(m) level steps in all, as Floyd's.
  for (std::size_t pad = m; pad <= 2 * m; ++pad) heap_[pad] = sentinel;
  for (std::size_t top = m / 2; top-- > 0;) {
    std::size_t levels = 0;  // the node's height: a function of top and m only
    for (std::size_t c = top; 2 * c + 1 < m; c = 2 * c + 1) ++levels;
    const HeapEntry e = heap_[top];
    std::size_t c = top;
    for (std::size_t level = 0; level < levels; ++level) {
      const std::size_t l = 2 * c + 1;
      const std::size_t s = l + (heap_[l + 1].key < heap_[l].key ? 1u : 0u);
      const HeapEntry child = heap_[s];
      // 0 or all ones; the two entries blended as 64-bit words (GCC branches on a struct ?:).
      const std::uint64_t down = 0u - static_cast<std::uint64_t>(child.key < e.key ? 1u : 0u);
      std::uint64_t child_bits, e_bits;
      __builtin_memcpy(&child_bits, &child, sizeof child_bits);
      __builtin_memcpy(&e_bits, &e, sizeof e_bits);
      const std::uint64_t up_bits = (child_bits & down) | (e_bits & ~down);
      __builtin_memcpy(&heap_[c], &up_bits, sizeof up_bits);
      c = (s & static_cast<std::size_t>(down)) | (c & ~static_cast<std::size_t>(down));
    }
    heap_[c] = e;
  }
  // Tightens neighbour i's key while it stays <= `until`: from the end-clearance bound -> coarse risk
  // floors -> risk floors (both on segments longer than kFloorMinLengthCells cells) -> the
  // exact integral, evaluated by chunks with the floors bounding its remaining samples; the key
  // is the best bound known and exact at the end.
  const float floor_min_d2 = (kFloorMinLengthCells * map.geometry().resolution_m) *
                             (kFloorMinLengthCells * map.geometry().resolution_m);
  // Works on the edge-cost bound nb_bound_ (`until` is an edge cost too): the costs-to-come of
  // neighbours can drop during rewiring, so keys are rebuilt from the bound when needed.
  auto refine = [&](std::size_t i, float until) {
    const std::size_t node = static_cast<std::size_t>(nb_idx_[i]);
    if (nb_level_[i] == 1) {
      nb_level_[i] = 2;
      // nb_len_ is sqrt of (pos - x_new)'s squared norm: the length beginSegment would take.
      map.beginSegment(nb_int_[i], pos_[node], x_new, nb_clear_[i], clear_new, nb_sampling_[i]);
    }
    if (nb_level_[i] == 2) {
      // Risk floors over the whole segment (long segments only), resumed with the new `until`
      // if an earlier pass stopped early; once complete they also bound the integral's tail.
      if (nb_d2_[i] > floor_min_d2 && !nb_int_[i].floor_complete()) {
        if (!nb_int_[i].coarse_complete()) {
          // The coarse floors first (a third of the reads); the full floors only where they
          // did not settle it.
          const std::int32_t coarse_before = nb_int_[i].coarse_i;
          const float coarse = map.segmentCoarseFloorBound(nb_int_[i], until);
          stats_.coarse_floor_samples +=
              static_cast<std::uint64_t>(nb_int_[i].coarse_i - coarse_before);
          if (coarse > nb_bound_[i]) nb_bound_[i] = coarse;
          if (nb_bound_[i] > until) return;
        }
        const std::int32_t floored = nb_int_[i].floor_i;
        const float bound = map.segmentFloorBound(nb_int_[i], until);
        stats_.floor_samples += static_cast<std::uint64_t>(nb_int_[i].floor_i - floored);
        if (bound > nb_bound_[i]) nb_bound_[i] = bound;
        if (nb_bound_[i] > until) return;
      }
      nb_level_[i] = 3;
    }
    const float bound_so_far = nb_bound_[i];  // bounds only ever rise
    SegmentIntegral& seg = nb_int_[i];
    for (std::int32_t guard = 0; guard <= RiskMap::kMaxCostSamples && !seg.done(); ++guard) {
      const std::int32_t before = seg.i;
      (void)map.advanceSegment(seg, kIntegralChunk);
      stats_.cost_samples += static_cast<std::uint64_t>(seg.i - before);
      if (seg.done()) break;
      const float partial = map.segmentPartialLowerBound(seg);
      nb_bound_[i] = partial > bound_so_far ? partial : bound_so_far;
      if (nb_bound_[i] > until) return;
    }
    nb_exact_[i] = true;
    nb_risk_[i] = map.segmentValue(seg);
    nb_inc_[i] = nb_risk_[i];
    ++stats_.cost_evaluations;
    nb_bound_[i] = nb_inc_[i];
  };
  if (!params_.bound_pruning) {
    // Reference mode: every neighbour's edge cost exactly, then the same selection.
    heap_size = 0;
    heap_[0] = sentinel;
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t node = static_cast<std::size_t>(nb_idx_[i]);
      if (!nb_exact_[i]) {
        ++stats_.cost_evaluations;
        nb_risk_[i] = map.segmentCost(pos_[node], x_new);
        nb_exact_[i] = true;
        nb_level_[i] = 3;
      }
      nb_inc_[i] = nb_risk_[i] + map.cameraExposureCost(pos_[node], x_new);
      nb_cam_done_[i] = true;
      nb_bound_[i] = nb_inc_[i];
      heapPush(i, cost_[node] + nb_bound_[i]);
    }
  }
  Index parent = kNone;
  float parent_inc = 0.0f;
  // Per neighbour: its refinements (one chunk at least each), the camera term, the pop.
  const std::size_t max_pops = m * static_cast<std::size_t>(RiskMap::kMaxCostSamples / kIntegralChunk + 5);
  // The top is refined in place up to the least key below it, then sifted down from the root:
  // its new key is just above that one, so it sinks a level or two, where a pop and a push
  // would sift the heap's last entry down the whole height first.
  for (std::size_t guard = 0; guard < max_pops && heap_size > 0; ++guard) {
    const std::size_t i = heap_[0].item;
    const std::size_t node = static_cast<std::size_t>(nb_idx_[i]);
    if (!nb_exact_[i]) {
      float next_key = kInfCost;
      if (heap_size > 1) next_key = heap_[1].key;
      if (heap_size > 2 && heap_[2].key < next_key) next_key = heap_[2].key;
      // The edge cost up to which the top stays the least key. Never below its own bound: with
      // a tie, (cost + bound) - cost rounds below the bound, and a refinement asked to stop
      // under the bound it already has makes no progress, so the same top came back until the
      // pop guard ran out and the fallback parent was taken (37 times in the 40 plancheck
      // problems before this floor). From the bound, every call advances at least one chunk.
      float until = next_key < kInfCost ? next_key - cost_[node] : kInfCost;
      until = until > nb_bound_[i] ? until : nb_bound_[i];
      refine(i, until);
      heapSiftDown(0, HeapEntry{cost_[node] + nb_bound_[i], static_cast<std::uint16_t>(i)});
      continue;
    }
    if (!nb_cam_done_[i]) {  // the risk is exact: add the camera term and let the key sink
      nb_cam_done_[i] = true;
      nb_inc_[i] = nb_risk_[i] + map.cameraExposureCost(pos_[node], x_new);
      nb_bound_[i] = nb_inc_[i];
      heapSiftDown(0, HeapEntry{cost_[node] + nb_bound_[i], static_cast<std::uint16_t>(i)});
      continue;
    }
    (void)heapPop();
    if (nb_valid_[i] == 0) nb_valid_[i] = valid(map, pos_[node], x_new) ? 1 : -1;
    if (nb_valid_[i] == 1) {
      parent = nb_idx_[i];
      parent_inc = nb_inc_[i];
      break;
    }
  }
  if (parent == kNone) {  // cannot happen (the nearest is valid); be defined anyway
    ++stats_.parent_fallbacks;
    parent = near;
    parent_inc = cost(map, p_near, x_new);
  }
  const Index added = addNode(map, x_new, parent, parent_inc);
  if (added == kNone) return;
  ++slice.nodes_added;
  const float c_new = cost_[static_cast<std::size_t>(added)];

  // Rewire: a neighbour whose cost-to-come gets strictly lower through the new node. The risk
  // integral is symmetric (as OMPL's objective), so the neighbour -> new integral is reused.
  // Bounds are tightened only while they leave the improvement possible.
  if (camera_aware) {
    // The edge new -> neighbour: the same risk integral, its own camera term (the one of
    // neighbour -> new looks to the other side). The risk bound prunes before the term is needed.
    for (std::size_t i = 0; i < m; ++i) {
      const Index nb = nb_idx_[i];
      if (nb == parent) continue;
      const std::size_t node = static_cast<std::size_t>(nb);
      const float until = cost_[node] - c_new;
      for (int pass = 0; pass < 4 && !nb_exact_[i] && nb_bound_[i] < until; ++pass) {
        const std::uint64_t before = stats_.cost_samples;
        refine(i, until);
        stats_.rewire_cost_samples += stats_.cost_samples - before;
        if (nb_exact_[i]) ++stats_.rewire_cost_evaluations;
      }
      if (!nb_exact_[i] || !(nb_risk_[i] < until)) {
        ++stats_.cost_pruned;
        continue;
      }
      const float inc = nb_risk_[i] + map.cameraExposureCost(x_new, pos_[node]);
      if (c_new + inc >= cost_[node]) continue;
      if (nb_valid_[i] == 0) nb_valid_[i] = valid(map, x_new, pos_[node]) ? 1 : -1;
      if (nb_valid_[i] != 1) continue;
      rewire(nb, added, inc);
    }
  } else {
    // The edge new -> neighbour costs what neighbour -> new does (nb_inc_ once exact).
    // First, with no branch per neighbour, the few still open on their current bound (about one
    // in seven): the others' tests would mispredict often. A rewire only lowers costs, so a
    // neighbour closed here cannot open later in the loop; the open ones are tested again with
    // the costs of the moment, in the same order.
    std::size_t open_count = 0;
    std::uint64_t closed_on_bound = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t node = static_cast<std::size_t>(nb_idx_[i]);
      // 0 / 1 integers combined by & and |: GCC turns && and ?: on them into branches.
      const std::uint32_t other = nb_idx_[i] != parent ? 1u : 0u;
      const std::uint32_t open_bound = nb_bound_[i] < cost_[node] - c_new ? 1u : 0u;  // prune test, negated
      const std::uint32_t open_exact = c_new + nb_inc_[i] < cost_[node] ? 1u : 0u;    // improvement test
      const std::uint32_t exact = nb_exact_[i] ? 1u : 0u;
      const std::uint32_t open = other & ((exact & open_exact) | ((exact ^ 1u) & open_bound));
      rewire_open_[open_count] = static_cast<std::uint16_t>(i);
      open_count += open;
      closed_on_bound += other & (exact ^ 1u) & (open_bound ^ 1u);
    }
    stats_.cost_pruned += closed_on_bound;
    for (std::size_t o = 0; o < open_count; ++o) {
      const std::size_t i = rewire_open_[o];
      const Index nb = nb_idx_[i];
      const std::size_t node = static_cast<std::size_t>(nb);
      bool pruned = false;
      // Prune as soon as c_new + bound >= cost(node).
      const float until = cost_[node] - c_new;
      for (int pass = 0; pass < 4 && !nb_exact_[i]; ++pass) {
        if (nb_bound_[i] >= until) {
          pruned = true;
          break;
        }
        const std::uint64_t before = stats_.cost_samples;
        refine(i, until);
        stats_.rewire_cost_samples += stats_.cost_samples - before;
        if (nb_exact_[i]) ++stats_.rewire_cost_evaluations;
      }
      if (pruned) {
        ++stats_.cost_pruned;
        continue;
      }
      if (c_new + nb_inc_[i] >= cost_[node]) continue;
      if (nb_valid_[i] == 0) nb_valid_[i] = valid(map, x_new, pos_[node]) ? 1 : -1;
      if (nb_valid_[i] != 1) continue;
      rewire(nb, added, nb_inc_[i]);
    }
  }

  if (goal_node_ == kNone && (x_new - goal_).norm() <= params_.goal_tolerance_m) {
    goal_node_ = added;
  }
}

void RrtStar::rewire(Index child, Index new_parent, float inc_cost) {
  const std::size_t c = static_cast<std::size_t>(child);
  unlinkChild(child);
  inc_[c] = inc_cost;
  cost_[c] = cost_[static_cast<std::size_t>(new_parent)] + inc_cost;
  linkChild(new_parent, child);
  propagateCosts(child);
  ++stats_.rewires;
}

bool RrtStar::costBelow(const RiskMap& map, std::size_t a, std::size_t b, float limit,
                        float& cost_out) {
  // The planner's bounds in the planner's order, each a lower bound of segmentCost: the first
  // that reaches `limit` settles it, and most shortcut candidates never need their integral.
  const float length = (pos_[b] - pos_[a]).norm();
  if (!(length < limit)) return false;
  if (!(map.segmentCostLowerBound(clear_[a], clear_[b], length) < limit)) return false;
  SegmentIntegral& seg = shortcut_int_;
  map.beginSegment(seg, pos_[a], pos_[b], clear_[a], clear_[b]);
  const float floor_min_m = kFloorMinLengthCells * map.geometry().resolution_m;
  if (length > floor_min_m) {
    if (!(map.segmentCoarseFloorBound(seg, limit) < limit)) return false;
    if (!(map.segmentFloorBound(seg, limit) < limit)) return false;
  }
  for (std::int32_t guard = 0; guard <= RiskMap::kMaxCostSamples && !seg.done(); ++guard) {
    (void)map.advanceSegment(seg, kIntegralChunk);
    if (!seg.done() && !(map.segmentPartialLowerBound(seg) < limit)) return false;
  }
  ++stats_.cost_evaluations;
  // == segmentCost(pos a, pos b), bit for bit; then the camera term of a -> b (0 without it).
  cost_out = map.segmentValue(seg);
  if (map.cameraAware()) cost_out += map.cameraExposureCost(pos_[a], pos_[b]);
  return cost_out < limit;
}

bool RrtStar::updateBest(const RiskMap& map) {
  if (goal_node_ == kNone) return false;
  const float tree_cost = cost_[static_cast<std::size_t>(goal_node_)];
  if (!(tree_cost < extracted_goal_cost_)) return false;
  extracted_goal_cost_ = tree_cost;
  if (has_best_ && !(tree_cost < best_.cost) && !params_.shortcut) return false;
  // Chain of nodes root -> goal (bounded by the node count: a tree has no cycle).
  std::size_t len = 0;
  for (Index n = goal_node_; n != kNone && len < node_count_; n = parent_[static_cast<std::size_t>(n)]) {
    chain_[len++] = n;
  }
  for (std::size_t i = 0; i < len / 2; ++i) {
    const Index t = chain_[i];
    chain_[i] = chain_[len - 1 - i];
    chain_[len - 1 - i] = t;
  }
  // Shortcut: from waypoint i jump to the farthest j within the window whose direct segment is
  // valid and cheaper than the chain i..j.
  candidate_.clear();
  float total = 0.0f;
  bool fits = candidate_.points_ne.push_back(pos_[static_cast<std::size_t>(chain_[0])]);
  std::size_t i = 0;
  for (std::size_t guard = 0; guard < len && i + 1 < len && fits; ++guard) {
    std::size_t next = i + 1;
    const std::size_t ci = static_cast<std::size_t>(chain_[i]);
    float next_cost = inc_[static_cast<std::size_t>(chain_[i + 1])];
    if (params_.shortcut) {
      const std::size_t j_max = i + kShortcutWindow < len - 1 ? i + kShortcutWindow : len - 1;
      for (std::size_t j = j_max; j >= i + 2; --j) {
        const std::size_t cj = static_cast<std::size_t>(chain_[j]);
        const float chain_cost = cost_[cj] - cost_[ci];
        float direct = 0.0f;
        if (params_.bound_pruning) {
          if (!costBelow(map, ci, cj, chain_cost, direct)) continue;
        } else {  // reference mode (PLAN-18): the exact cost of every candidate
          direct = cost(map, pos_[ci], pos_[cj]);
          if (!(direct < chain_cost)) continue;
        }
        if (!valid(map, pos_[ci], pos_[cj])) continue;
        next = j;
        next_cost = direct;
        break;
      }
    }
    total += next_cost;
    fits = candidate_.points_ne.push_back(pos_[static_cast<std::size_t>(chain_[next])]);
    i = next;
  }
  if (!fits) {
    ++path_overflows_;
    return false;
  }
  candidate_.cost = total;
  if (has_best_ && !(candidate_.cost < best_.cost)) return false;
  best_ = candidate_;
  has_best_ = true;
  return true;
}

bool RrtStar::seedWithPath(const RiskMap& map, const Path& previous) {
  const std::size_t n = previous.points_ne.size();
  if (n < 1) return false;
  if ((previous.points_ne[n - 1] - goal_).norm() > params_.goal_tolerance_m) return false;
  // Tail costs and validity of the previous path on the current map.
  for (std::size_t i = 1; i < n; ++i) {
    if (!valid(map, previous.points_ne[i - 1], previous.points_ne[i])) return false;
  }
  // Join: cheapest valid connection start -> waypoint j, then the path from j on.
  std::size_t best_j = n;
  float best_total = kInfCost;
  float tail = 0.0f;  // cost from waypoint j to the end, built backwards
  for (std::size_t jj = n; jj-- > 0;) {
    if (jj + 1 < n) tail += cost(map, previous.points_ne[jj], previous.points_ne[jj + 1]);
    const Vec2f& pj = previous.points_ne[jj];
    const bool same = (pj - start_).norm() <= 1.0e-6f;
    if (!same && !valid(map, start_, pj)) continue;
    const float total = (same ? 0.0f : cost(map, start_, pj)) + tail;
    if (total < best_total) {
      best_total = total;
      best_j = jj;
    }
  }
  if (best_j >= n) return false;
  candidate_.clear();
  bool fits = candidate_.points_ne.push_back(start_);
  Index prev = 0;  // root
  float total = 0.0f;
  for (std::size_t j = best_j; j < n && fits; ++j) {
    const Vec2f& p = previous.points_ne[j];
    const Vec2f& from = pos_[static_cast<std::size_t>(prev)];
    if ((p - from).norm() <= 1.0e-6f) continue;  // the waypoint is the start itself
    const float inc = cost(map, from, p);
    const Index node = addNode(map, p, prev, inc);
    if (node == kNone) return false;
    total += inc;
    fits = candidate_.points_ne.push_back(p);
    prev = node;
  }
  if (!fits) return false;
  goal_node_ = prev;
  candidate_.cost = total;
  best_ = candidate_;
  has_best_ = true;
  extracted_goal_cost_ = cost_[static_cast<std::size_t>(prev)];
  return true;
}

RrtStatus RrtStar::start(const RiskMap& map, const Vec2f& start_ne, const Vec2f& goal_ne,
                         std::uint32_t seed) {
  started_ = false;
  if (!map.ready()) return RrtStatus::map_not_ready;
  if (!isFinite(start_ne) || !isFinite(goal_ne)) return RrtStatus::bad_input;
  // endpointValid, not stateValid: a start at the very edge of validity is a valid state no
  // motion leaves, and the tree would never grow (PLAN-26).
  if (!map.endpointValid(start_ne)) return RrtStatus::start_invalid;
  if (!map.endpointValid(goal_ne)) return RrtStatus::goal_invalid;
  const bool same_goal = has_best_ && (goal_ne - goal_).norm() <= params_.goal_tolerance_m;
  start_ = start_ne;
  goal_ = goal_ne;
  rng_ = splitmix64(static_cast<std::uint64_t>(seed));
  if (rng_ == 0) rng_ = 1;
  iterations_done_ = 0;
  stats_ = RrtStats{};
  resetTree(map);
  const Index root = addNode(map, start_, kNone, 0.0f);
  (void)root;  // the pool is empty: cannot fail
  bool seeded = false;
  if (same_goal) {
    const Path previous = best_;  // copy on the stack (fixed size), seedWithPath rewrites best_
    seeded = seedWithPath(map, previous);
  }
  if (!seeded) {
    forgetSolution();
    resetTree(map);
    (void)addNode(map, start_, kNone, 0.0f);
    if ((start_ - goal_).norm() <= params_.goal_tolerance_m) {
      goal_node_ = 0;
      best_.clear();
      (void)best_.points_ne.push_back(start_);
      best_.cost = 0.0f;
      has_best_ = true;
      extracted_goal_cost_ = 0.0f;
    }
  }
  started_ = true;
  return RrtStatus::ok;
}

RrtSlice RrtStar::iterate(const RiskMap& map, std::uint32_t iterations) {
  RrtSlice slice;
  if (!started_) {
    slice.status = RrtStatus::not_started;
    return slice;
  }
  if (map.revision() != map_revision_) {
    slice.status = RrtStatus::map_changed;
    return slice;
  }
  for (std::uint32_t it = 0; it < iterations; ++it) {
    if (node_count_ >= kCapacity) {
      slice.status = RrtStatus::pool_full;
      break;
    }
    step(map, slice);
    ++slice.iterations;
  }
  iterations_done_ += slice.iterations;
  slice.improved = updateBest(map);
  if (node_count_ >= kCapacity) slice.status = RrtStatus::pool_full;
  return slice;
}

RrtStatus RrtStar::revalidate(const RiskMap& map, bool& path_kept) {
  path_kept = false;
  if (!started_) return RrtStatus::not_started;
  if (!map.ready()) return RrtStatus::map_not_ready;
  // The fresh tree continues the random sequence: deterministic for a given call sequence.
  const std::uint32_t seed = nextRandom();
  const Vec2f s = start_;
  const Vec2f g = goal_;
  const RrtStatus st = start(map, s, g, seed);
  if (st != RrtStatus::ok) {
    forgetSolution();
    return st;
  }
  path_kept = has_best_;
  return RrtStatus::ok;
}

bool RrtStar::invariantsHold(const RiskMap& map) const {
  if (node_count_ == 0) return true;
  if (parent_[0] != kNone) return false;
  for (std::size_t i = 1; i < node_count_; ++i) {
    const Index p = parent_[i];
    if (p < 0 || static_cast<std::size_t>(p) >= node_count_) return false;
    // Reaches the root without a cycle.
    std::size_t depth = 0;
    Index n = static_cast<Index>(i);
    while (n != 0 && depth <= node_count_) {
      n = parent_[static_cast<std::size_t>(n)];
      if (n == kNone) return false;
      ++depth;
    }
    if (n != 0) return false;
    // Listed among the parent's children.
    bool listed = false;
    std::size_t guard = 0;
    for (Index c = first_child_[static_cast<std::size_t>(p)]; c != kNone && guard <= node_count_;
         c = next_sibling_[static_cast<std::size_t>(c)], ++guard) {
      if (c == static_cast<Index>(i)) listed = true;
      if (parent_[static_cast<std::size_t>(c)] != p) return false;
    }
    if (!listed) return false;
    const float expect = cost_[static_cast<std::size_t>(p)] + inc_[i];
    if (std::fabs(expect - cost_[i]) > 1.0e-4f * (1.0f + std::fabs(expect))) return false;
    const float seg = map.edgeCost(pos_[static_cast<std::size_t>(p)], pos_[i]);
    if (std::fabs(seg - inc_[i]) > 1.0e-3f * (1.0f + seg)) return false;
    if (!map.motionValid(pos_[static_cast<std::size_t>(p)], pos_[i])) return false;
  }
  return true;
}

bool RrtStar::nearestKExact(const Vec2f& q, std::size_t k) {
  if (k < 1 || k > kMaxNeighbours) return false;
  const std::size_t m = nearestK(q, k);
  if (m != (k < node_count_ ? k : node_count_)) return false;
  float farthest_taken = 0.0f;
  // Mark the taken nodes (stack_ as scratch: it is only used inside propagateCosts).
  for (std::size_t i = 0; i < node_count_; ++i) stack_[i] = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const Index n = nb_idx_[i];
    if (n < 0 || static_cast<std::size_t>(n) >= node_count_) return false;
    if (stack_[static_cast<std::size_t>(n)] != 0) return false;  // taken twice
    stack_[static_cast<std::size_t>(n)] = 1;
    if (nb_d2_[i] != (pos_[static_cast<std::size_t>(n)] - q).squaredNorm()) return false;
    farthest_taken = nb_d2_[i] > farthest_taken ? nb_d2_[i] : farthest_taken;
  }
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (stack_[i] == 0 && (pos_[i] - q).squaredNorm() < farthest_taken) return false;
  }
  return true;
}

bool RrtStar::costBelowExact(const RiskMap& map, std::size_t a, std::size_t b, float limit) {
  if (a >= node_count_ || b >= node_count_) return false;
  const float exact = map.edgeCost(pos_[a], pos_[b]);
  float cost = 0.0f;
  const bool below = costBelow(map, a, b, limit, cost);
  if (below != (exact < limit)) return false;
  return !below || cost == exact;
}

}  // namespace uvp
