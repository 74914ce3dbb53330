// Map snapshot and planning query as files, written by the firmware's own writers
// (firmware/core/map/map_snapshot.hpp, format in firmware/core/map/sdd.md "Snapshot format"), so
// that uvp-sim, uvp-replay and uvp-plancheck write exactly what the vehicle would. Host code:
// may allocate and throw.
#pragma once

#include <fstream>
#include <stdexcept>
#include <string>

#include "firmware/core/common/geometry.hpp"
#include "firmware/core/common/grid.hpp"
#include "firmware/core/map/map_snapshot.hpp"
#include "firmware/core/plan/risk_map.hpp"

namespace uvp::host {

// The planning query of a start, a goal and the planner's cost (radius, gain, influence, camera
// term).
inline PlanningQuery planningQuery(const Vec2f& start_ne, const Vec2f& goal_ne, const RiskParams& cost) {
  PlanningQuery q;
  q.start_ne = start_ne;
  q.goal_ne = goal_ne;
  q.vehicle_radius_m = cost.vehicle_radius_m;
  q.risk_gain = cost.risk_gain;
  q.risk_influence_m = cost.influence_m;
  q.camera_weight = cost.camera_weight;
  q.camera_axis_deg = cost.camera_axis_rad * (180.0f / kPi);
  q.camera_range_m = cost.camera_range_m;
  return q;
}

// <dir>/<stem>.pgm, <stem>.labels.pgm, <stem>.yaml and <stem>.query.yaml (dir must exist).
// Throws std::runtime_error naming the file and the writer's error.
inline void writeSnapshotFiles(const Grid& grid, const std::string& dir, const std::string& stem,
                               const PlanningQuery& query) {
  class FileSink final : public ByteSink {
   public:
    explicit FileSink(const std::string& path) : out_(path, std::ios::binary) {}
    bool write(const std::uint8_t* data, std::size_t size) override {
      out_.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
      return static_cast<bool>(out_);
    }

   private:
    std::ofstream out_;
  };
  auto one = [&](const std::string& suffix, auto&& write) {
    const std::string path = dir + "/" + stem + suffix;
    FileSink sink(path);
    const SnapshotError e = write(sink);
    if (e != SnapshotError::ok) throw std::runtime_error(path + ": " + describe(e));
  };
  one(".pgm", [&](ByteSink& s) { return writeOccupancyPgm(grid, s); });
  one(".labels.pgm", [&](ByteSink& s) { return writeLabelPgm(grid, s); });
  one(".yaml", [&](ByteSink& s) { return writeMapYaml(grid, stem.c_str(), s); });
  one(".query.yaml", [&](ByteSink& s) { return writeQueryYaml(stem.c_str(), query, s); });
}

}  // namespace uvp::host
