#include "host/sim/firmware_tuning.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

namespace uvp::sim {

namespace {

// One entry per offered field: a float field (the value is cast) or a count (a whole number).
struct TuningField {
  const char* key;
  float* (*real)(ExplorerTuning&);
  std::uint32_t* (*count)(ExplorerTuning&);
};

#define UVP_REAL(name, member) \
  TuningField{name, [](ExplorerTuning& t) -> float* { return &t.member; }, nullptr}
#define UVP_COUNT(name, member) \
  TuningField{name, nullptr, [](ExplorerTuning& t) -> std::uint32_t* { return &t.member; }}

const TuningField kFields[] = {
    UVP_REAL("los.lookahead_m", los.lookahead_m),
    UVP_REAL("los.min_speed_mps", los.min_speed_mps),
    UVP_REAL("los.turn_in_place_rad", los.turn_in_place_rad),
    UVP_REAL("los.corner_lookahead_m", los.corner_lookahead_m),
    UVP_REAL("los.approach_m", los.approach_m),
    UVP_REAL("los.integral_gain", los.integral_gain),
    UVP_REAL("view.range_standoff_m", view.range_standoff_m),
    UVP_REAL("view.camera_standoff_m", view.camera_standoff_m),
    UVP_REAL("view.viewed_layer_m", view.viewed_layer_m),
    UVP_REAL("view.fragment_reach_m", view.fragment_reach_m),
    UVP_REAL("nbv.angle_weight_m", nbv.angle_weight_m),
    UVP_REAL("risk.influence_m", risk.influence_m),
    UVP_REAL("risk.risk_gain", risk.risk_gain),
    UVP_REAL("risk.camera_weight", risk.camera_weight),
    UVP_REAL("face_run.max_gap_m", face_run.max_gap_m),
    UVP_REAL("face_run.min_face_m", face_run.min_face_m),
    UVP_REAL("face_run.square_corner_max_rad", face_run.square_corner_max_rad),
    UVP_REAL("face_run.max_direction_sd_rad", face_run.max_direction_sd_rad),
    UVP_REAL("camera_approach_leg_m", camera_approach_leg_m),
    UVP_REAL("run_pivot_turn_rad", run_pivot_turn_rad),
    UVP_REAL("range_target_off_bow_rad", range_target_off_bow_rad),
    UVP_REAL("safety_margin_m", safety_margin_m),
    UVP_REAL("aligned_heading_rad", aligned_heading_rad),
    UVP_REAL("inspection_speed_mps", inspection_speed_mps),
    UVP_REAL("inspection_heading_rad", inspection_heading_rad),
    UVP_REAL("long_turn_max_rad", long_turn_max_rad),
    UVP_REAL("long_turn_time_weight", long_turn_time_weight),
    UVP_REAL("fresh_return_range_m", fresh_return_range_m),
    UVP_COUNT("fresh_return_min_count", fresh_return_min_count),
    UVP_COUNT("max_face_flights", max_face_flights),
    UVP_COUNT("inspection_flights", inspection_flights),
};

#undef UVP_REAL
#undef UVP_COUNT

}  // namespace

std::vector<std::string> tuningKeys() {
  std::vector<std::string> out;
  for (const TuningField& f : kFields) out.emplace_back(f.key);
  return out;
}

std::string applyTuning(const std::vector<TuneSetting>& settings, ExplorerTuning& tuning) {
  for (const TuneSetting& s : settings) {
    const TuningField* field = nullptr;
    for (const TuningField& f : kFields) {
      if (s.first == f.key) field = &f;
    }
    if (field == nullptr) {
      std::string known;
      for (const std::string& k : tuningKeys()) known += (known.empty() ? "" : ", ") + k;
      return "--tune: unknown key '" + s.first + "' (known: " + known + ")";
    }
    if (field->real != nullptr) {
      *field->real(tuning) = static_cast<float>(s.second);
      continue;
    }
    const double v = s.second;
    if (!(v >= 0.0) || v != std::floor(v) ||
        v > static_cast<double>(std::numeric_limits<std::uint32_t>::max())) {
      return "--tune: " + s.first + " is a count: expected a whole number >= 0";
    }
    *field->count(tuning) = static_cast<std::uint32_t>(v);
  }
  return "";
}

}  // namespace uvp::sim
