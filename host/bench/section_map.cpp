// uvp-bench section "map": beam insertion into the firmware grid vs OctoMap, same beams.
//
// Scene: a 100 m x 100 m box at 0.5 m cells with a few round structures; the vehicle runs a
// loop around them, the sonar head sweeps 120 deg in 1.8 deg steps at 20 m maximum range (the
// paper's profiling sonar). Detections are exact intersections with the structures. Every beam
// goes into (a) OccupancyMapper::integrateBeams, the executive's batch entry point (filter,
// projection, traversal, counters, labels, occlusion; the same result as integrateBeam beam by
// beam) and (b) octomap::OcTree::insertRay at the same resolution, on one plane,
// with the same projected end points (OctoMap gets them precomputed: the comparison favours it).
//
// Keys:
//   map.beams_per_s            our insertion rate
//   map.ns_per_cell            our time per traversed cell (all cells: free, hit, occluded)
//   map.trace_ns_per_cell      the bare traversal (no map update) over the same segments, by the
//                              closed-form walk the mapper uses
//   map.stepwise_trace_ns_per_cell  the same by the stepwise Amanatides-Woo walk (the textbook
//                              traversal); map.ns_per_cell_over_stepwise_trace,
//                              map.projected_ns_per_cell_over_stepwise_trace
//   map.projected_ns_per_cell  our time per traversed cell from the projected beams (no filter,
//                              no projection, as the bare traversal); over the bare traversal's:
//                              map.ns_per_cell_over_trace, map.projected_ns_per_cell_over_trace
//   map.octomap_beams_per_s    OctoMap insertRay rate
//   map.speedup_vs_octomap     ratio of the two rates
//   map.heap_allocs            heap allocations made during our insertion (must be 0)
//   map.projected_beams_per_s  our insertion of the projected beams (what OctoMap is given:
//                              no filter, no projection), map.projected_speedup_vs_octomap
//   map.free_cells_per_beam, map.shadow_cells_per_beam, map.beams_stopped_at_surface_fraction
//   map.cells_per_beam, map.beams, map.octomap_beams, map.beams_accepted_fraction
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <random>
#include <vector>

#include <octomap/OcTree.h>

#include "firmware/core/map/occupancy_mapper.hpp"
#include "firmware/core/map/ray_trace.hpp"
#include "firmware/support/heap_monitor.hpp"
#include "host/bench/bench_registry.hpp"
#include "host/common/thread_cpu_time.hpp"

// OctoMap as the distribution ships it: its tree is a class template, and without these
// declarations this file compiled its own copy of insertRay and the node updates, whose speed
// moved with the code layout of everything else here (0.19 or 0.27 M beams/s between builds that
// differed only in unrelated lines, with the same instruction counts under callgrind). Declared
// extern, the calls go to liboctomap's instantiation, the same machine code in every build.
extern template class octomap::OcTreeBaseImpl<octomap::OcTreeNode, octomap::AbstractOccupancyOcTree>;
extern template class octomap::OccupancyOcTreeBase<octomap::OcTreeNode>;

namespace {

using uvp::host::threadCpuSeconds;

struct Circle {
  uvp::Vec2f centre_ne;
  float radius_m;
};

// Range along a unit direction from p to the nearest circle, or -1.
float castRange(const uvp::Vec2f& p, const uvp::Vec2f& dir, const std::vector<Circle>& scene,
                float max_range) {
  float best = -1.0f;
  for (const Circle& c : scene) {
    const uvp::Vec2f oc = p - c.centre_ne;
    const float b = oc.dot(dir);
    const float disc = b * b - (oc.squaredNorm() - c.radius_m * c.radius_m);
    if (disc < 0.0f) continue;
    const float t = -b - std::sqrt(disc);
    if (t > 0.0f && t <= max_range && (best < 0.0f || t < best)) best = t;
  }
  return best;
}

std::vector<uvp::Beam> makeBeams(std::uint32_t seed, const uvp::SonarParams& sonar, float depth,
                                 std::size_t count) {
  const std::vector<Circle> scene = {{uvp::Vec2f(0.0f, 0.0f), 6.0f},
                                     {uvp::Vec2f(18.0f, -12.0f), 3.0f},
                                     {uvp::Vec2f(-15.0f, 20.0f), 4.0f},
                                     {uvp::Vec2f(25.0f, 25.0f), 2.0f}};
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  std::vector<uvp::Beam> beams;
  beams.reserve(count);
  const int steps = static_cast<int>(std::lround(sonar.sector_rad / sonar.step_rad));
  int k = 0, dir = 1;
  for (std::size_t i = 0; i < count; ++i) {
    // Loop of radius 14 m around the main structure, 0.4 m/s at ~27 beams/s.
    const float s = 0.015f * static_cast<float>(i) / 14.0f;
    uvp::Beam b;
    b.ping_time_us = static_cast<std::int64_t>(i) * 37000;
    b.pose.north_m = 14.0f * std::cos(s);
    b.pose.east_m = 14.0f * std::sin(s);
    b.pose.depth_m = depth;
    b.pose.yaw_rad = uvp::wrapPi(s + 0.5f * uvp::kPi);
    b.head_bearing_rad = -0.5f * sonar.sector_rad + static_cast<float>(k) * sonar.step_rad;
    k += dir;
    if (k == steps || k == 0) dir = -dir;
    const uvp::Vec2f d = uvp::headingVector(b.pose.yaw_rad + b.head_bearing_rad);
    const float r = castRange(uvp::Vec2f(b.pose.north_m, b.pose.east_m), d, scene, sonar.max_range_m);
    b.detected = r > 0.0f;
    b.range_m = b.detected ? r + noise(rng) : 0.0f;
    b.intensity = b.detected ? 180 : 0;
    beams.push_back(b);
  }
  return beams;
}

uvp::Grid g_grid;  // static storage, as on the vehicle
uvp::OccupancyMapper g_mapper;

void runMap(const uvp::bench::Options& opt, nlohmann::json& out) {
  uvp::MapperParams params;
  params.mission_depth_m = 1.5f;
  uvp::GridGeometry geo;
  if (uvp::GridGeometry::make(uvp::Vec2f(-50.0f, -50.0f), uvp::Vec2f(100.0f, 100.0f), 0.5f, geo) !=
          uvp::GridConfigError::ok ||
      g_grid.configure(geo) != uvp::GridConfigError::ok ||
      g_mapper.configure(params, g_grid) != uvp::MapperConfigError::ok) {
    throw std::runtime_error("map bench: configuration failed");
  }
  const std::vector<uvp::Beam> beams = makeBeams(opt.seed, params.sonar, params.mission_depth_m, 20000);

  // The same beams, projected (the filter is deterministic), for the bare traversal and OctoMap.
  struct Seg {
    uvp::Vec2f origin, hit, reach;
    bool detected;
  };
  std::vector<Seg> segs;
  std::vector<uvp::ProjectedBeam> projected;  // the same, as integrateProjected takes them
  segs.reserve(beams.size());
  projected.reserve(beams.size());
  uvp::BeamFilter filter;
  (void)filter.configure(params.sonar, params.filter, params.mission_depth_m);
  for (const uvp::Beam& b : beams) {
    uvp::ProjectedBeam pb;
    if (filter.apply(b, pb) == uvp::BeamVerdict::accepted) {
      segs.push_back(Seg{pb.origin_ne, pb.hit_ne, pb.reach_ne, pb.detected});
      projected.push_back(pb);
    }
  }
  octomap::OcTree tree(0.5);
  const float z = 0.25f;  // one plane, inside the first voxel layer
  const double max_range = params.sonar.max_range_m;

  // Rounds: the three measurements alternate, each round gets 1/kRounds of the budget, and the
  // best round of each counts (the machine is shared; preemption only ever slows a round).
  // Time is the thread's CPU time.
  constexpr int kRounds = 5;
  const double round_s = opt.seconds_per_measurement / kRounds;
  double our_best = 0.0, trace_best = 0.0, octo_best = 0.0;       // beams (cells) per second
  double projected_best = 0.0;  // our insertion of the projected beams OctoMap gets
  double projected_ns_per_cell = 0.0;  // the same per traversed cell (no filter: as the trace)
  double our_ns_per_cell = 0.0, trace_ns_per_cell = 0.0, filter_ns = 0.0, plan_ns = 0.0;
  double stepwise_best = 0.0, stepwise_ns_per_cell = 0.0;  // (b'): cells per second, ns per cell
  std::uint64_t our_beams = 0, octo_beams = 0, allocs = 0, cells_total = 0;
  std::size_t octo_next = 0;
  volatile std::int32_t last_visited = 0;  // a store per cell keeps the bare walk from being elided
  // One round of the bare traversal of the segments (plan + walk, a trivial visitor): by the
  // closed form the mapper walks whenever the plan proves it valid, or (closed_form false) by the
  // stepwise Amanatides-Woo walk, the textbook traversal the issue prices at two compares and an
  // add per cell. Keeps the best round's rate (cells per second) and its ns per cell.
  auto timeBareWalk = [&](bool closed_form, double& best_cells_per_s, double& ns_per_cell) {
    std::uint64_t cells = 0;
    auto visit = [&](std::int32_t idx) {
      last_visited = idx;
      return true;
    };
    const double t0 = threadCpuSeconds();
    double dt = 0.0;
    do {
      for (const Seg& sg : segs) {
        const uvp::TracePlan plan = uvp::planSegment(geo, sg.origin, sg.reach, closed_form);
        cells += static_cast<std::uint64_t>(uvp::walkSegmentSplit(plan, -1, visit, visit, visit).cells);
      }
      dt = threadCpuSeconds() - t0;
    } while (dt < round_s);
    if (static_cast<double>(cells) / dt > best_cells_per_s) {
      best_cells_per_s = static_cast<double>(cells) / dt;
      ns_per_cell = 1e9 * dt / static_cast<double>(cells);
    }
  };
  for (int round = 0; round < kRounds; ++round) {
    {  // (a) our grid: filter, projection, traversal, counters, labels, occlusion
      std::uint64_t n = 0;
      const std::uint64_t cells0 = g_mapper.counters().cells_traversed;
      const std::uint64_t allocs0 = uvp::heap::totalAllocations();
      const double t0 = threadCpuSeconds();
      double dt = 0.0;
      do {
        (void)g_mapper.integrateBeams(beams.data(), beams.size());
        n += beams.size();
        dt = threadCpuSeconds() - t0;
      } while (dt < round_s);
      allocs += uvp::heap::totalAllocations() - allocs0;
      const std::uint64_t cells = g_mapper.counters().cells_traversed - cells0;
      our_beams += n;
      cells_total += cells;
      if (static_cast<double>(n) / dt > our_best) {
        our_best = static_cast<double>(n) / dt;
        our_ns_per_cell = 1e9 * dt / static_cast<double>(cells);
      }
    }
    {  // (a') our grid from the projected beams: the same input as OctoMap's (like for like)
      std::uint64_t n = 0;
      const std::uint64_t cells0 = g_mapper.counters().cells_traversed;
      const std::uint64_t allocs0 = uvp::heap::totalAllocations();
      const double t0 = threadCpuSeconds();
      double dt = 0.0;
      do {
        for (const uvp::ProjectedBeam& pb : projected) (void)g_mapper.integrateProjected(pb);
        n += projected.size();
        dt = threadCpuSeconds() - t0;
      } while (dt < round_s);
      allocs += uvp::heap::totalAllocations() - allocs0;
      if (static_cast<double>(n) / dt > projected_best) {
        projected_best = static_cast<double>(n) / dt;
        const std::uint64_t cells = g_mapper.counters().cells_traversed - cells0;
        projected_ns_per_cell = 1e9 * dt / static_cast<double>(cells);
      }
    }
    // (b) the bare traversal by the closed-form walk the mapper uses, (b') by the stepwise one
    timeBareWalk(true, trace_best, trace_ns_per_cell);
    timeBareWalk(false, stepwise_best, stepwise_ns_per_cell);
    {  // (d) the parts: beam filter + projection alone, traversal set-up alone
      uvp::BeamFilter f2;
      (void)f2.configure(params.sonar, params.filter, params.mission_depth_m);
      uvp::ProjectedBeam pb;
      float acc = 0.0f;
      double t0 = threadCpuSeconds();
      for (const uvp::Beam& b : beams) {
        (void)f2.apply(b, pb);
        acc += pb.reach_ne.x();
      }
      const double f_ns = 1e9 * (threadCpuSeconds() - t0) / static_cast<double>(beams.size());
      std::int64_t acc2 = 0;
      t0 = threadCpuSeconds();
      for (const Seg& sg : segs) acc2 += uvp::planSegment(geo, sg.origin, sg.reach).diff;
      const double p_ns = 1e9 * (threadCpuSeconds() - t0) / static_cast<double>(segs.size());
      if (round == 0 || f_ns < filter_ns) filter_ns = f_ns;
      if (round == 0 || p_ns < plan_ns) plan_ns = p_ns;
      if (acc == 1.5f && acc2 == 7) last_visited = 0;  // keep the loops
    }
    {  // (c) OctoMap insertRay, same resolution, same end points
      std::uint64_t n = 0;
      const double t0 = threadCpuSeconds();
      double dt = 0.0;
      do {
        for (int i = 0; i < 256; ++i) {
          const Seg& sg = segs[octo_next];
          octo_next = (octo_next + 1) % segs.size();
          const octomap::point3d o(sg.origin.x(), sg.origin.y(), z);
          if (sg.detected) {
            tree.insertRay(o, octomap::point3d(sg.hit.x(), sg.hit.y(), z), max_range);
          } else {
            // Beyond maxrange: OctoMap frees the cells up to maxrange and marks no hit.
            const uvp::Vec2f far = sg.origin + 1.001f * (sg.reach - sg.origin);
            tree.insertRay(o, octomap::point3d(far.x(), far.y(), z), max_range);
          }
        }
        n += 256;
        dt = threadCpuSeconds() - t0;
      } while (dt < round_s);
      octo_beams += n;
      octo_best = std::max(octo_best, static_cast<double>(n) / dt);
    }
  }

  out["map.beams_per_s"] = our_best;
  out["map.ns_per_cell"] = our_ns_per_cell;
  out["map.trace_ns_per_cell"] = trace_ns_per_cell;
  out["map.octomap_beams_per_s"] = octo_best;
  out["map.speedup_vs_octomap"] = our_best / octo_best;
  out["map.heap_allocs"] = allocs;
  // Like for like: our insertion of the projected beams (no filter, no projection), which is
  // what OctoMap is given. The headline figures above include our filter and projection.
  out["map.projected_beams_per_s"] = projected_best;
  out["map.projected_speedup_vs_octomap"] = projected_best / octo_best;
  // Per traversed cell without the per-beam filter and projection, which the bare traversal
  // (trace_ns_per_cell: plan + walk) does not do either; and both per-cell figures over it.
  out["map.projected_ns_per_cell"] = projected_ns_per_cell;
  out["map.ns_per_cell_over_trace"] = our_ns_per_cell / trace_ns_per_cell;
  out["map.projected_ns_per_cell_over_trace"] = projected_ns_per_cell / trace_ns_per_cell;
  // The textbook stepwise walk over the same segments, and our per-cell figures over it.
  out["map.stepwise_trace_ns_per_cell"] = stepwise_ns_per_cell;
  out["map.ns_per_cell_over_stepwise_trace"] = our_ns_per_cell / stepwise_ns_per_cell;
  out["map.projected_ns_per_cell_over_stepwise_trace"] = projected_ns_per_cell / stepwise_ns_per_cell;
  out["map.cells_per_beam"] = static_cast<double>(cells_total) / static_cast<double>(our_beams);
  out["map.beams"] = our_beams;
  out["map.octomap_beams"] = octo_beams;
  out["map.beams_accepted_fraction"] =
      static_cast<double>(segs.size()) / static_cast<double>(beams.size());
  out["map.octomap_nodes"] = tree.size();
  {
    const uvp::MapperCounters& mc = g_mapper.counters();
    const double per = 1.0 / static_cast<double>(mc.beams_integrated);
    out["map.free_cells_per_beam"] = static_cast<double>(mc.empty_updates) * per;
    out["map.shadow_cells_per_beam"] =
        static_cast<double>(mc.cells_traversed - mc.empty_updates - mc.occupied_updates) * per;
    out["map.beams_stopped_at_surface_fraction"] =
        static_cast<double>(mc.beams_stopped_at_surface) * per;
  }
  out["map.filter_ns_per_beam"] = filter_ns;
  out["map.plan_ns_per_beam"] = plan_ns;
  out["map.timing"] = "thread CPU time, best of 5 interleaved rounds";
}

}  // namespace

UVP_BENCH_SECTION(map, "sonar beam insertion: firmware grid vs OctoMap insertRay", runMap);
