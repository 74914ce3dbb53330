#include "host/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace uvp::sim {

const char* endReasonName(EndReason r) {
  switch (r) {
    case EndReason::complete: return "complete";
    case EndReason::timeout: return "timeout";
    case EndReason::fault: return "fault";
    case EndReason::collision: return "collision";
  }
  return "?";
}

CycleStats cycleStats(std::vector<std::uint32_t> s) {
  CycleStats c;
  if (s.empty()) return c;
  std::sort(s.begin(), s.end());
  auto rank = [&](double q) {
    const auto n = static_cast<double>(s.size());
    const auto idx = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n))) - 1;
    return static_cast<double>(s[std::min(idx, s.size() - 1)]);
  };
  c.p50 = rank(0.50);
  c.p99 = rank(0.99);
  c.max = static_cast<double>(s.back());
  return c;
}

nlohmann::json toJson(const Metrics& m) {
  nlohmann::json j;
  j["world"] = m.world;
  j["seed"] = m.seed;
  j["coverage"] = m.coverage;
  j["views_within_5deg"] = m.views_within_5deg;
  j["frames_on_structure"] = m.frames_on_structure;
  j["path_length_m"] = m.path_length_m;
  j["mission_time_s"] = m.mission_time_s;
  j["collisions"] = m.collisions;
  if (std::isfinite(m.min_clearance_m)) j["min_clearance_m"] = m.min_clearance_m;
  else j["min_clearance_m"] = nullptr;
  j["end_reason"] = endReasonName(m.end_reason);
  j["structures_total"] = m.structures_total;
  j["structures_completed"] = m.structures_completed;
  j["cycle_us"] = {{"p50", m.cycle_us.p50}, {"p99", m.cycle_us.p99}, {"max", m.cycle_us.max}};
  j["heap_allocs_after_init"] = m.heap_allocs_after_init;
  return j;
}

void writeMetricsJson(const Metrics& m, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << toJson(m).dump(2) << "\n";
  if (!f) throw std::runtime_error(path + ": write failed");
}

bool ContactCounter::update(double clearance_m) {
  if (!in_contact_ && clearance_m < 0.0) {
    in_contact_ = true;
    ++contacts_;
    return true;
  }
  if (in_contact_ && clearance_m > kContactReleaseM) in_contact_ = false;
  return false;
}

}  // namespace uvp::sim
