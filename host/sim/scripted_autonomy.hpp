// ScriptedCircuitAutonomy: a TEST DRIVER, not the firmware.
//
// It cheats: it is built from the World and plans from the ground-truth polygons. It flies a
// stand-off circuit around each scored structure (camera side toward the wall), one structure
// after another (nearest first), following its waypoints with the reported (drifting) pose.
// It keeps a crude sonar map (empty/occupied by ray marching, viewed from a nominal camera
// footprint) only so that the runner, the metrics and the figures can be exercised end to end
// before the firmware is connected. Never present its results as the firmware's.
//
// Corners: `arc` rounds each convex corner on a stand-off arc (the camera stays on the wall,
// obliquely); `pivot` flies each face's stand-off line straight on past the corner by the
// stand-off, stops, turns in place to the next face and goes on (the camera axis leaves the
// wall instead of sweeping it); `wide_pivot` turns instead on the corner's exterior bisector,
// beyond camera range from it, so that no frame of the turn sees either face, and enters and
// closes each circuit at such a pivot. They measure what ground-truth flying can reach on the
// views_within_5deg metric on a world (host/sim/doc/views-ceiling.md).
#pragma once

#include <memory>
#include <vector>

#include "host/sim/autonomy.hpp"
#include "host/sim/world.hpp"

namespace uvp::sim {

class ScriptedCircuitAutonomy final : public Autonomy {
 public:
  // standoff_m: distance from the wall the circuit keeps (the camera sees 0.5..5 m).
  enum class Corners { arc, pivot, wide_pivot };
  explicit ScriptedCircuitAutonomy(const World& world, double standoff_m = 2.5,
                                   Corners corners = Corners::arc);
  ~ScriptedCircuitAutonomy() override;

  bool start(const MissionSetup& setup, std::string& err) override;
  void step(TimeUs now, const SensorBatch& in, ActuatorCommands& out) override;

  const Grid* labelGrid() const override { return grid_.get(); }
  std::vector<ViewpointMark> selectedViewpoints() const override { return selected_; }
  std::vector<ViewpointMark> discardedViewpoints() const override { return discarded_; }
  std::vector<Vec2f> plannedPath() const override;
  bool riskLayer(FloatLayer& out) const override;
  std::string name() const override {
    switch (corners_) {
      case Corners::pivot: return "scripted test driver (ground-truth circuit, pivot corners)";
      case Corners::wide_pivot:
        return "scripted test driver (ground-truth circuit, pivots out of camera range)";
      case Corners::arc: break;
    }
    return "scripted test driver (ground-truth circuit)";
  }

  std::size_t waypointCount() const { return path_.size(); }

 private:
  void buildPath(const V2& from);
  void mapPing(const NavState& nav, const PingReport& p);
  void markCamera(const NavState& nav);
  void relabel(const CellCoord& c);

  const World& world_;
  double standoff_m_;
  double pivot_distance_m_;  // wide_pivot: from the corner, on its exterior bisector
  MissionSetup setup_{};
  std::unique_ptr<Grid> grid_;
  Corners corners_;
  std::vector<V2> path_;
  std::vector<bool> pivot_;  // path_[i] is a corner: arrive, stop, turn to the next leg
  std::size_t target_ = 0;
  std::vector<ViewpointMark> selected_, discarded_;
  TimeUs last_camera_us_ = -1;
  bool started_ = false;
};

}  // namespace uvp::sim
