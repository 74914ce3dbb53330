// Map snapshot export in ROS map_server format plus a label layer (format: firmware/core/map/sdd.md "Snapshot format",
// the contract shared with uvp-sim and uvp-plancheck):
//   <stem>.pgm         P5, maxval 255, width = cells_east, height = cells_north, row 0 = the
//                      northernmost row; 0 = occupied/viewed, 254 = empty, 205 = unknown
//                      (unseen, occluded, occplane)
//   <stem>.yaml        image, resolution, origin [east, north, 0.0] of the SW corner, negate 0,
//                      occupied_thresh 0.65, free_thresh 0.196, labels, frame
//   <stem>.labels.pgm  same geometry and row order, pixel = CellLabel value (0..5)
//   <stem>.query.yaml  map, start [north, east], goal [north, east], vehicle_radius_m,
//                      risk_gain, risk_influence_m
// Each writer streams one file into a ByteSink, row by row from a fixed stack buffer
// (kMaxGridSideCells bytes): no allocation. The caller opens/closes files (host tools wrap a
// FILE* in a ByteSink; the firmware may stream to a log). Not thread-safe with map updates: call
// it between core steps. Cost O(cells).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/core/common/grid.hpp"

namespace uvp {

// Destination of a byte stream. write() returns false when the bytes could not be taken
// (the writer stops and reports SnapshotError::sink_failed).
class ByteSink {
 public:
  virtual bool write(const std::uint8_t* data, std::size_t size) = 0;

 protected:
  ~ByteSink() = default;
};

// A sink into a caller-owned buffer; refuses (returns false) once the buffer would overflow.
// Defined inline (no key function), so its vtable and type info are emitted in each user's
// translation unit: firmware is built -fno-rtti, tests with RTTI (UBSan's vptr check).
class MemoryByteSink final : public ByteSink {
 public:
  MemoryByteSink(std::uint8_t* buffer, std::size_t capacity) : buf_(buffer), cap_(capacity) {}
  bool write(const std::uint8_t* data, std::size_t size) override {
    if (size > cap_ - size_) return false;
    if (size > 0) std::memcpy(buf_ + size_, data, size);
    size_ += size;
    return true;
  }
  std::size_t size() const { return size_; }
  const std::uint8_t* data() const { return buf_; }
  void clear() { size_ = 0; }

 private:
  std::uint8_t* buf_;
  std::size_t cap_;
  std::size_t size_ = 0;
};

enum class SnapshotError : std::uint8_t {
  ok = 0,
  grid_not_configured,
  sink_failed,    // the sink refused bytes; the file is incomplete
  stem_invalid,   // null, empty, longer than kMaxSnapshotStem, or holds '/', quotes or control chars
  query_invalid,  // non-finite query values
};
const char* describe(SnapshotError e);

inline constexpr std::size_t kMaxSnapshotStem = 128;

// Pixel values of the occupancy image.
inline constexpr std::uint8_t kPgmOccupied = 0;
inline constexpr std::uint8_t kPgmEmpty = 254;
inline constexpr std::uint8_t kPgmUnknown = 205;
std::uint8_t occupancyPixel(CellLabel label);

// <stem>.pgm
SnapshotError writeOccupancyPgm(const Grid& grid, ByteSink& sink);
// <stem>.labels.pgm
SnapshotError writeLabelPgm(const Grid& grid, ByteSink& sink);
// <stem>.yaml; `stem` is the file name without extension and without directory.
SnapshotError writeMapYaml(const Grid& grid, const char* stem, ByteSink& sink);

struct PlanningQuery {
  Vec2f start_ne{0.0f, 0.0f};
  Vec2f goal_ne{0.0f, 0.0f};
  float vehicle_radius_m = 0.8f;
  float risk_gain = 1.0f;
  float risk_influence_m = 2.0f;
  // The planner's camera term (PLAN-24); weight 0 is the paper's cost.
  float camera_weight = 0.0f;
  float camera_axis_deg = 90.0f;  // from the heading, + = right (starboard)
  float camera_range_m = 5.0f;
};
// <stem>.query.yaml
SnapshotError writeQueryYaml(const char* stem, const PlanningQuery& query, ByteSink& sink);

}  // namespace uvp
