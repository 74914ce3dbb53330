// uvp-bench section "cycle": full control/planning cycles of the flight program at the compiled
// maximum grid and tree capacity, and the program's memory figures.
//
// What runs: the real executive (FlightApp: bus polling, E2E decode, beam routing, supervisor,
// core step with planner_iterations_per_tick RRT* iterations, setpoints, servo, heartbeat) over
// the in-process bus, fed by a peer that plays navigation (a slow loop inside the box) and a
// sonar head sweeping the commanded sector over a scene of round structures. The box is the
// largest the grid holds (config::kMaxGridCells at 0.5 m); the ticks run long enough for the
// RRT* pool to reach config::kMaxTreeNodes. The core is the flight firmware's uvp::Explorer.
//
// Keys:
//   cycle.p50_us, cycle.p99_us, cycle.max_us   time of one tick (pollBus + tick), exploring only
//   cycle.period_us                            the control period those must fit in
//   cycle.ticks, cycle.core, cycle.beams_per_tick, cycle.moving_fraction (ticks with surge > 0)
//   cycle.configure_tick_us        the one tick that handles the configure command (O(cells))
//   memory.static_bytes            the flight program's static objects (core, FlightApp, bus)
//   memory.heap_allocs_after_init  heap allocations by the cycle thread after set-up (must be 0)
//   memory.stack_peak_bytes        high-water mark of the cycle thread's painted stack
//   cycle.full_nodes_*             the same with kMaxTreeNodes RRT* iterations in every tick
//                                  (the planner's worst case per tick at full node capacity)
#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/config/uvp_config.hpp"
#include "firmware/exec/bench_peer.hpp"
#include "firmware/exec/flight_app.hpp"
#include "firmware/support/heap_monitor.hpp"
#include "hal/clock.hpp"
#include "hal/inprocess/inprocess_bus.hpp"
#include "hal/socketcan/socketcan_bus.hpp"
#include "host/bench/bench_registry.hpp"

#include "firmware/core/mission/explorer.hpp"

namespace {

using namespace uvp;
using namespace uvp::exec;

Explorer g_core;
constexpr const char* kCoreName = "explorer";

// Round structures (centre north/east, radius) the simulated head sees.
const BenchPeer::Circle kScene[] = {{Vec2f(10.0f, 0.0f), 6.0f},   {Vec2f(40.0f, -30.0f), 4.0f},
                                    {Vec2f(-35.0f, 25.0f), 5.0f}, {Vec2f(-60.0f, -60.0f), 8.0f},
                                    {Vec2f(70.0f, 65.0f), 3.0f}};

struct CycleResult {
  std::vector<double> tick_us;
  std::uint64_t allocs = 0;
  std::uint32_t moving_ticks = 0;  // ticks whose surge setpoint was > 0
  double configure_tick_us = 0.0;  // the tick that handled the configure command
  bool ok = true;
};

struct CycleJob {
  int ticks = 0;
  std::int32_t planner_iterations = 0;
  double budget_s = 0.0;
  CycleResult* result = nullptr;
};

constexpr int kBeamsPerTick = 3;  // ~30 pings/s at 10 Hz

// Empties both endpoints' queues between runs.
struct CanDrain {
  hal::InProcessEndpoint& a;
  hal::InProcessEndpoint& b;
  void run() {
    hal::CanFrame f;
    for (int i = 0; i < 4096 && a.receive(f) == hal::CanStatus::ok; ++i) {
    }
    for (int i = 0; i < 4096 && b.receive(f) == hal::CanStatus::ok; ++i) {
    }
  }
};

void* cycleThread(void* arg) {
  CycleJob& job = *static_cast<CycleJob*>(arg);
  CycleResult& res = *job.result;
  // One world for every run (the objects are static, as on the vehicle); each run re-inits.
  static hal::ManualClock clock(1000000);
  static hal::InProcessHub hub(clock);
  static hal::InProcessEndpoint* fw_ep = hub.attach();
  static hal::InProcessEndpoint* peer_ep = hub.attach();
  if (fw_ep == nullptr || peer_ep == nullptr) {
    res.ok = false;
    return nullptr;
  }
  static FlightApp app(g_core, *fw_ep);
  static BenchPeer peer(*peer_ep, 1);
  peer.reset();
  CanDrain drain{*fw_ep, *peer_ep};
  drain.run();
  FwConfig cfg;
  cfg.planner_iterations_per_tick = job.planner_iterations;
  if (app.init(cfg, clock.nowUs()) != AppError::ok) {
    res.ok = false;
    return nullptr;
  }
  const TimeUs period = static_cast<TimeUs>(cfg.control_period_ms) * 1000;
  for (const BenchPeer::Circle& c : kScene) (void)peer.scene.push_back(c);
  peer.scene_max_range_m = cfg.sonar_max_range_m;
  // The world step: the vehicle follows the setpoints, the head sweeps the commanded sector and
  // pings the scene (BenchPeer::stepWorld).
  auto world = [&]() {
    clock.advance(period);
    peer.stepWorld(clock.nowUs(), period, kBeamsPerTick, 0.0f);
  };
  // Start in the middle of the box, heading north, at the mission depth.
  peer.vehicle.north_m = -20.0f;
  peer.vehicle.east_m = 0.0f;
  peer.vehicle.depth_m = 5.0f;
  for (int i = 0; i < 12; ++i) {
    world();
    app.pollBus(clock.nowUs());
    app.tick(clock.nowUs());
    peer.poll(1024);
  }
  const float side_m = std::sqrt(static_cast<float>(config::kMaxGridCells)) * 0.5f;
  (void)peer.sendConfigure(Vec2f(-0.5f * side_m, -0.5f * side_m), Vec2f(side_m, side_m), 0.5f,
                           5.0f, CameraSide::right);
  world();
  const auto c0 = std::chrono::steady_clock::now();
  app.pollBus(clock.nowUs());  // the configure command is handled here: O(cells)
  app.tick(clock.nowUs());
  res.configure_tick_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - c0).count();
  peer.poll(1024);
  (void)peer.sendControl(proto::MissionCommand::start);
  world();
  app.pollBus(clock.nowUs());
  app.tick(clock.nowUs());
  peer.poll(1024);
  if (app.state() != MissionState::exploring) {
    res.ok = false;
    return nullptr;
  }
  res.tick_us.reserve(static_cast<std::size_t>(job.ticks));
  const auto wall0 = std::chrono::steady_clock::now();
  const std::uint64_t a0 = heap::threadAllocations();
  std::uint64_t bench_allocs = 0;  // the vector's own (reserved, so none expected)
  for (int i = 0; i < job.ticks; ++i) {
    world();
    const auto t0 = std::chrono::steady_clock::now();
    app.pollBus(clock.nowUs());
    app.tick(clock.nowUs());
    const auto t1 = std::chrono::steady_clock::now();
    peer.poll(1024);
    if (app.lastSetpoints().surge_mps > 0.0f) ++res.moving_ticks;
    const std::uint64_t before_push = heap::threadAllocations();
    res.tick_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    bench_allocs += heap::threadAllocations() - before_push;
    if (std::chrono::duration<double>(t1 - wall0).count() > job.budget_s) break;
  }
  res.allocs = heap::threadAllocations() - a0 - bench_allocs;
  return nullptr;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())) - 1));
  return v[k];
}

// Runs `job` on a thread with its own painted stack; returns the stack high-water mark.
std::size_t runOnPaintedStack(CycleJob& job, std::string& error) {
  constexpr std::size_t kStackBytes = 1u << 20;
  void* mem = nullptr;
  if (posix_memalign(&mem, 4096, kStackBytes) != 0) {
    error = "no memory for the stack";
    return 0;
  }
  unsigned char* stack = static_cast<unsigned char*>(mem);
  std::memset(stack, 0xA5, kStackBytes);
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstack(&attr, stack, kStackBytes);
  pthread_t th;
  if (pthread_create(&th, &attr, cycleThread, &job) != 0) {
    error = "pthread_create failed";
    pthread_attr_destroy(&attr);
    std::free(mem);
    return 0;
  }
  pthread_join(th, nullptr);
  pthread_attr_destroy(&attr);
  std::size_t untouched = 0;  // the stack grows down from the top: count paint from the bottom
  while (untouched < kStackBytes && stack[untouched] == 0xA5) ++untouched;
  std::free(mem);
  return kStackBytes - untouched;
}

void runCycle(const uvp::bench::Options& opt, nlohmann::json& out) {
  // 1) The configured schedule: planner_iterations_per_tick (default) for long enough that the
  //    RRT* pool could fill (nodes / iterations per tick), at least 600 ticks (60 s).
  const int iters = FwConfig{}.planner_iterations_per_tick;
  const int fill_ticks = iters > 0 ? static_cast<int>(config::kMaxTreeNodes) / iters : 0;
  CycleJob job;
  job.ticks = std::max(600, 2 * fill_ticks);
  job.planner_iterations = iters;
  job.budget_s = std::max(10.0, 25.0 * opt.seconds_per_measurement);
  CycleResult res;
  job.result = &res;
  std::string error;
  const std::size_t stack_peak = runOnPaintedStack(job, error);
  if (!error.empty()) out["cycle.error"] = error;
  if (!res.ok) out["cycle.error"] = "mission did not start";

  out["cycle.core"] = kCoreName;
  out["cycle.ticks"] = res.tick_us.size();
  out["cycle.planner_iterations_per_tick"] = iters;
  out["cycle.beams_per_tick"] = kBeamsPerTick;
  out["cycle.p50_us"] = percentile(res.tick_us, 0.50);
  out["cycle.p99_us"] = percentile(res.tick_us, 0.99);
  out["cycle.max_us"] = res.tick_us.empty() ? 0.0 : *std::max_element(res.tick_us.begin(), res.tick_us.end());
  out["cycle.period_us"] = FwConfig{}.control_period_ms * 1000;
  out["cycle.configure_tick_us"] = res.configure_tick_us;
  out["cycle.moving_fraction"] =
      res.tick_us.empty() ? 0.0
                          : static_cast<double>(res.moving_ticks) / static_cast<double>(res.tick_us.size());
#if defined(UVP_BENCH_HAVE_EXPLORER)
  const ExplorerCounters& ec = g_core.counters();
  out["cycle.explorer_view_cycles"] = ec.view_cycles;
  out["cycle.explorer_beams_added"] = ec.beams_added;
  out["cycle.explorer_targets_chosen"] = ec.targets_chosen;
  out["cycle.explorer_paths_flown"] = ec.paths_flown;
  out["cycle.explorer_phase"] = static_cast<int>(g_core.phase());
#endif
  out["memory.static_bytes"] = sizeof(g_core) + sizeof(FlightApp) + sizeof(hal::SocketCanBus);
  out["memory.heap_allocs_after_init"] = res.allocs;
  // Includes the thread's TLS and descriptor, which glibc puts at the top of a supplied stack.
  out["memory.stack_peak_bytes"] = stack_peak;

  // 2) Worst case: the whole node pool's worth of RRT* iterations in every tick, i.e. the
  //    planner's work per tick at full node capacity (how far planner_iterations_per_tick may go).
  CycleJob worst;
  worst.ticks = 300;
  worst.planner_iterations = static_cast<std::int32_t>(config::kMaxTreeNodes);
  worst.budget_s = job.budget_s;
  CycleResult wres;
  worst.result = &wres;
  std::string werror;
  const std::size_t wstack = runOnPaintedStack(worst, werror);
  out["cycle.full_nodes_iterations_per_tick"] = worst.planner_iterations;
  out["cycle.full_nodes_p99_us"] = percentile(wres.tick_us, 0.99);
  out["cycle.full_nodes_max_us"] =
      wres.tick_us.empty() ? 0.0 : *std::max_element(wres.tick_us.begin(), wres.tick_us.end());
  out["cycle.full_nodes_heap_allocs"] = wres.allocs;
  out["memory.stack_peak_bytes"] = std::max(stack_peak, wstack);
}

}  // namespace

UVP_BENCH_SECTION(cycle, "full control/planning cycles at maximum capacity; memory", runCycle);
