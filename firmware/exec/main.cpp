// uvp-fw: the vehicle program.
//
//   uvp-fw --can IFACE [--config FILE] [--ticks N] [--time-scale K]
//   uvp-fw --self-check [--config FILE]
//
// --time-scale K is a TEST AID (simulator in the loop over vcan): the whole program then runs on
// mission time = CLOCK_MONOTONIC * K (hal/time_scaled.hpp), clock and receive timestamps alike,
// so the control period is 100 ms of mission time = 100/K ms of wall time. Never on the vehicle.
//
// Order: parse the command line and the config (a bad value stops here, exit 2, with a message
// naming the option or key and line), set up every object (all static), lock memory, optional
// SCHED_FIFO priority, prefault the stack, mark the end of initialisation for the heap monitor,
// then the periodic loop on absolute deadlines until SIGINT/SIGTERM (or N ticks).
// Exit codes: 0 clean stop / self-check passed, 1 set-up failure / self-check failed, 2 bad input.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "firmware/exec/flight_app.hpp"
#include "firmware/exec/fw_config.hpp"
#include "firmware/exec/self_check.hpp"
#include "firmware/support/heap_monitor.hpp"
#include "hal/clock.hpp"
#include "hal/rt.hpp"
#include "hal/socketcan/socketcan_bus.hpp"
#include "hal/time_scaled.hpp"

#include "firmware/core/mission/explorer.hpp"

namespace {

using namespace uvp;
using namespace uvp::exec;

volatile sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

// Static storage: nothing of the flight program lives on the heap.
Explorer g_core;  // the mission core (firmware/core/mission)
hal::SocketCanBus g_socket_bus;
hal::MonotonicClock g_mono_clock;
char g_config_text[kMaxConfigBytes + 1];
char g_report[2048];

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: uvp-fw --can IFACE [--config FILE] [--ticks N] [--time-scale K]\n"
               "       uvp-fw --self-check [--config FILE]\n"
               "  --can IFACE    CAN interface (SocketCAN, e.g. can0 or vcan0)\n"
               "  --config FILE  key = value settings (see firmware/exec/RUNNING.md)\n"
               "  --ticks N      stop after N control ticks (tests)\n"
               "  --time-scale K TEST AID: run K times faster than real time (1..1000)\n"
               "  --self-check   run the built-in check on an in-process bus, exit 0/1\n");
}

// Reads the whole file into g_config_text. Returns false with a message on failure.
bool readConfigFile(const char* path, std::size_t& len) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    std::fprintf(stderr, "uvp-fw: --config %s: %s\n", path, std::strerror(errno));
    return false;
  }
  len = 0;
  bool ok = true;
  for (int guard = 0; guard < 100000; ++guard) {  // bounded: each read moves or ends
    const ssize_t n = ::read(fd, g_config_text + len, sizeof g_config_text - len);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      std::fprintf(stderr, "uvp-fw: --config %s: %s\n", path, std::strerror(errno));
      ok = false;
      break;
    }
    if (n == 0) break;
    len += static_cast<std::size_t>(n);
    if (len >= sizeof g_config_text) break;  // one byte more than allowed: parser refuses it
  }
  (void)::close(fd);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  CommandLine cl;
  CmdLineDiagnostic cd;
  if (parseCommandLine(argc, argv, cl, cd) != CmdLineError::ok) {
    if (cd.arg_index > 0) {
      std::fprintf(stderr, "uvp-fw: %s: %s\n", argv[cd.arg_index], describe(cd.error));
    } else {
      std::fprintf(stderr, "uvp-fw: %s\n", describe(cd.error));
    }
    usage(stderr);
    return 2;
  }
  if (cl.help) {
    usage(stdout);
    return 0;
  }
  FwConfig cfg;
  if (cl.has_config) {
    std::size_t len = 0;
    if (!readConfigFile(cl.config_path, len)) return 2;
    ConfigDiagnostic diag;
    if (parseConfig(g_config_text, len, cfg, diag) != ConfigError::ok) {
      char msg[160];
      std::fprintf(stderr, "uvp-fw: %s: %s\n", cl.config_path,
                   formatDiagnostic(diag, msg, sizeof msg));
      return 2;
    }
  }

  if (cl.self_check) {
    const bool ok = runSelfCheck(g_core, cfg, g_report, sizeof g_report);
    std::fputs(g_report, stdout);
    std::printf("uvp-fw self-check: %s\n", ok ? "PASS" : "FAIL");
    return ok ? 0 : 1;
  }

  // --- Set-up ---------------------------------------------------------------------------
  // Mission time is CLOCK_MONOTONIC * K (K = 1 on the vehicle: exact pass-through).
  static hal::TimeScaledClock mission_clock(g_mono_clock, cl.time_scale);
  static hal::TimeScaledBus mission_bus(g_socket_bus, cl.time_scale);
  hal::CanFilter filters[config::kCanMaxFilters];
  const std::size_t nf = Wire::rxFilters(filters, config::kCanMaxFilters);
  const hal::CanStatus open_st = g_socket_bus.open(cl.can_iface, filters, nf);
  if (open_st == hal::CanStatus::invalid_argument || open_st == hal::CanStatus::not_supported ||
      open_st == hal::CanStatus::io_error) {
    std::fprintf(stderr, "uvp-fw: --can %s: %s (errno %d)\n", cl.can_iface,
                 hal::describe(open_st), g_socket_bus.lastErrno());
    return 1;
  }
  if (open_st == hal::CanStatus::bus_down) {
    // Not fatal: the supervisor holds the vehicle and the backend keeps reopening.
    std::fprintf(stderr, "uvp-fw: --can %s: interface down, will keep trying\n", cl.can_iface);
  }
  static FlightApp app(g_core, mission_bus);
  if (app.init(cfg, mission_clock.nowUs()) != AppError::ok) {
    std::fprintf(stderr, "uvp-fw: init failed\n");
    return 1;
  }
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = onSignal;
  (void)sigemptyset(&sa.sa_mask);
  if (sigaction(SIGINT, &sa, nullptr) != 0 || sigaction(SIGTERM, &sa, nullptr) != 0) {
    std::fprintf(stderr, "uvp-fw: sigaction: %s\n", std::strerror(errno));
    return 1;
  }
  if (cfg.lock_memory) {
    const hal::RtResult lr = hal::lockMemory();
    if (lr.status != hal::RtStatus::ok) {
      std::fprintf(stderr, "uvp-fw: mlockall: %s (errno %d), running unlocked\n",
                   hal::describe(lr.status), lr.sys_errno);
    }
  }
  if (cfg.rt_priority > 0) {
    const hal::RtResult pr = hal::setFifoPriority(cfg.rt_priority);
    if (pr.status != hal::RtStatus::ok) {
      std::fprintf(stderr, "uvp-fw: SCHED_FIFO %d: %s (errno %d), running unprioritised\n",
                   cfg.rt_priority, hal::describe(pr.status), pr.sys_errno);
    }
  }
  hal::prefaultStack(256 * 1024);
  std::fprintf(stderr, "uvp-fw: running on %s, period %d ms, commander %d, time scale %d\n",
               cl.can_iface, cfg.control_period_ms, cfg.commander_id, cl.time_scale);
  std::fflush(stderr);  // stdio buffers are allocated here, before the mark
  heap::markInitialised();

  // --- Loop -----------------------------------------------------------------------------
  const std::int64_t period_us = static_cast<std::int64_t>(cfg.control_period_ms) * 1000;
  std::int64_t deadline = mission_clock.nowUs();
  std::int64_t ticks = 0;
  while (g_stop == 0 && (cl.max_ticks == 0 || ticks < cl.max_ticks)) {
    const std::int64_t now = mission_clock.nowUs();
    app.pollBus(now);
    app.tick(now);
    ++ticks;
    deadline += period_us;
    const hal::ClockStatus cs = mission_clock.sleepUntil(deadline);
    if (cs == hal::ClockStatus::deadline_passed) {
      app.noteOverrun();
      // Skip the missed slots instead of bursting to catch up (the loop keeps its phase).
      const std::int64_t late = mission_clock.nowUs() - deadline;
      deadline += (late / period_us + 1) * period_us;
      (void)mission_clock.sleepUntil(deadline);
    }
  }

  const AppCounters& c = app.counters();
  std::fprintf(stderr,
               "uvp-fw: stopped after %lld ticks: state %s faults 0x%x overruns %u rx %u "
               "rejected %u cmds %u/%u refused, tx %u failed %u, heap after init %llu\n",
               static_cast<long long>(ticks), describe(app.state()),
               static_cast<unsigned>(app.faultBits()), c.overruns, c.rx_frames,
               c.rx_unknown_id + c.rx_bad_length + c.rx_bad_crc + c.rx_stale + c.rx_bad_value,
               c.cmd_refused, c.cmd_received, c.tx_frames, c.tx_failed,
               static_cast<unsigned long long>(heap::allocationsSinceInit()));
  g_socket_bus.close();
  return 0;
}
