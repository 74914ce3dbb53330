// World files (../shared/worlds/FORMAT.md, version 1): the scene, the sensors and the vehicle of
// one simulated inspection, loaded and validated.
//
// Every rule of FORMAT.md is checked; a violation throws WorldError whose message names the
// file and the key ("worlds/x.yaml: area.resolution: must be > 0 (got -1)"). Unknown keys are
// errors. Host code: allocates and throws; not thread-safe per object (loading is re-entrant).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/core/common/sensors.hpp"
#include "host/sim/truth.hpp"

namespace uvp::sim {

class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NoiseModel {
  double range_sigma_m = 0.05;  // sonar range noise, standard deviation
  double outlier_rate = 0.02;   // probability that a ping returns a uniform random range
  double miss_rate = 0.05;      // probability that an echo is not detected
  double drift_per_m = 0.005;   // nav random walk: std dev per axis grows by this per sqrt(metre)
};

enum class NoisePreset { none, default_noise, harsh };
// Parses "none" | "default" | "harsh"; false for anything else.
bool parseNoisePreset(const std::string& text, NoisePreset& out);
const char* noisePresetName(NoisePreset p);
NoiseModel presetNoise(NoisePreset p);

// The world's own `noise` section: each key it gives overrides the preset.
struct NoiseOverride {
  std::optional<double> range_sigma_m, outlier_rate, miss_rate, drift_per_m;
};

struct SonarModel {
  double min_range_m = 0.5;
  double max_range_m = 20.0;
  double step_deg = 1.8;
  double sector_deg = 120.0;
  double beam_width_deg = 2.0;
};

struct CameraModel {
  double hfov_deg = 60.0;
  double min_range_m = 0.5;
  double max_range_m = 5.0;
  double frame_hz = 1.0;
};

struct VehicleModel {
  double radius_m = 0.8;
  double max_speed_mps = 0.4;
  double max_yaw_rate_deg_s = 20.0;
};

struct Structure {
  std::string name;
  Polygon polygon;
};

struct World {
  std::string source;  // file name (or "<built-in>") for messages
  int version = 1;
  std::string name;
  V2 area_origin_ne{0, 0};  // south-west corner
  V2 area_size_ne{0, 0};    // north extent, east extent
  double resolution_m = 0.5;
  double depth_m = 1.5;
  V2 start_ne{0, 0};
  double start_yaw_rad = 0.0;
  CameraSide camera_side = CameraSide::right;
  std::vector<Structure> structures;
  SonarModel sonar;
  CameraModel camera;
  VehicleModel vehicle;
  NoiseOverride noise_override;

  Box2 areaBox() const { return Box2{area_origin_ne, area_origin_ne + area_size_ne}; }
  // The preset with the world's overrides applied, key by key.
  NoiseModel noise(NoisePreset preset) const;
  std::vector<Polygon> polygons() const;
  // Structures that count for coverage (area >= 1 m^2).
  std::vector<bool> scoredStructures() const;
  // The run-time parameters the vehicle's own software is told (firmware types).
  SonarParams sonarParams() const;
  CameraParams cameraParams() const;
  VehicleParams vehicleParams() const;
};

// Loads and validates a world file. Throws WorldError.
World loadWorldFile(const std::string& path);
// Loads from YAML text; `source` names it in messages. Throws WorldError.
World loadWorldText(const std::string& yaml_text, const std::string& source);

// The built-in default world (the single-block world), compiled into the binary.
const char* builtinWorldYaml();
World builtinWorld();

inline constexpr double kMinScoredStructureArea_m2 = 1.0;
inline constexpr double kOutlineSpacing_m = 0.25;

}  // namespace uvp::sim
