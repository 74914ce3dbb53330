// Mission metrics (FORMAT.md "metrics.json") and their accumulation from ground truth.
// Host code; not thread-safe.
#pragma once

#include <nlohmann/json.hpp>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace uvp::sim {

enum class EndReason { complete, timeout, fault, collision };
const char* endReasonName(EndReason r);

struct CycleStats {
  double p50 = 0.0, p99 = 0.0, max = 0.0;  // [us]
};
// Nearest-rank percentiles of the samples (all zero when empty).
CycleStats cycleStats(std::vector<std::uint32_t> samples_us);

struct Metrics {
  std::string world;
  std::uint64_t seed = 0;
  double coverage = 0.0;
  double views_within_5deg = 0.0;  // 0 when no frame was on structure
  int frames_on_structure = 0;
  double path_length_m = 0.0;
  double mission_time_s = 0.0;
  int collisions = 0;
  double min_clearance_m = std::numeric_limits<double>::infinity();
  EndReason end_reason = EndReason::timeout;
  int structures_total = 0;
  int structures_completed = 0;
  CycleStats cycle_us;
  std::int64_t heap_allocs_after_init = 0;
};

// The FORMAT.md object, every key (an infinite clearance, i.e. no structures, is written as null).
nlohmann::json toJson(const Metrics& m);
// Writes toJson(m) to path (pretty, newline-terminated). Throws std::runtime_error on I/O error.
void writeMetricsJson(const Metrics& m, const std::string& path);

// Counts distinct contacts: a contact starts when the clearance drops below zero and ends
// when it rises above kContactReleaseM (hysteresis, so grinding along a wall is one contact).
class ContactCounter {
 public:
  static constexpr double kContactReleaseM = 0.05;
  // Returns true when this update starts a new contact.
  bool update(double clearance_m);
  int contacts() const { return contacts_; }
  bool inContact() const { return in_contact_; }

 private:
  int contacts_ = 0;
  bool in_contact_ = false;
};

}  // namespace uvp::sim
