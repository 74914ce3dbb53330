#include "host/sim/world.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "firmware/core/common/grid.hpp"

namespace uvp::sim {

bool parseNoisePreset(const std::string& text, NoisePreset& out) {
  if (text == "none") out = NoisePreset::none;
  else if (text == "default") out = NoisePreset::default_noise;
  else if (text == "harsh") out = NoisePreset::harsh;
  else return false;
  return true;
}

const char* noisePresetName(NoisePreset p) {
  switch (p) {
    case NoisePreset::none: return "none";
    case NoisePreset::default_noise: return "default";
    case NoisePreset::harsh: return "harsh";
  }
  return "?";
}

NoiseModel presetNoise(NoisePreset p) {
  switch (p) {
    case NoisePreset::none: return NoiseModel{0.0, 0.0, 0.0, 0.0};
    case NoisePreset::default_noise: return NoiseModel{};
    case NoisePreset::harsh: return NoiseModel{0.15, 0.10, 0.15, 0.02};
  }
  return NoiseModel{};
}

NoiseModel World::noise(NoisePreset preset) const {
  NoiseModel n = presetNoise(preset);
  if (noise_override.range_sigma_m) n.range_sigma_m = *noise_override.range_sigma_m;
  if (noise_override.outlier_rate) n.outlier_rate = *noise_override.outlier_rate;
  if (noise_override.miss_rate) n.miss_rate = *noise_override.miss_rate;
  if (noise_override.drift_per_m) n.drift_per_m = *noise_override.drift_per_m;
  return n;
}

std::vector<Polygon> World::polygons() const {
  std::vector<Polygon> out;
  out.reserve(structures.size());
  for (const auto& s : structures) out.push_back(s.polygon);
  return out;
}

std::vector<bool> World::scoredStructures() const {
  std::vector<bool> out;
  for (const auto& s : structures) out.push_back(s.polygon.area() >= kMinScoredStructureArea_m2);
  return out;
}

SonarParams World::sonarParams() const {
  SonarParams p;
  p.min_range_m = static_cast<float>(sonar.min_range_m);
  p.max_range_m = static_cast<float>(sonar.max_range_m);
  p.step_rad = degToRad(static_cast<float>(sonar.step_deg));
  p.sector_rad = degToRad(static_cast<float>(sonar.sector_deg));
  p.beam_width_rad = degToRad(static_cast<float>(sonar.beam_width_deg));
  return p;
}

CameraParams World::cameraParams() const {
  CameraParams p;
  p.side = camera_side;
  p.hfov_rad = degToRad(static_cast<float>(camera.hfov_deg));
  p.min_range_m = static_cast<float>(camera.min_range_m);
  p.max_range_m = static_cast<float>(camera.max_range_m);
  p.frame_period_us = static_cast<TimeUs>(std::llround(1.0e6 / camera.frame_hz));
  return p;
}

VehicleParams World::vehicleParams() const {
  VehicleParams p;
  p.radius_m = static_cast<float>(vehicle.radius_m);
  p.max_speed_mps = static_cast<float>(vehicle.max_speed_mps);
  p.max_yaw_rate_rad_s = degToRad(static_cast<float>(vehicle.max_yaw_rate_deg_s));
  return p;
}

namespace {

// Error reporting with the file name, the key path and, when known, the line.
struct Ctx {
  std::string source;

  [[noreturn]] void fail(const std::string& key, const std::string& what,
                         const YAML::Node* at = nullptr) const {
    std::ostringstream m;
    m << source;
    if (at && at->IsDefined() && at->Mark().line >= 0) m << ":" << (at->Mark().line + 1);
    m << ": " << key << ": " << what;
    throw WorldError(m.str());
  }

  void onlyKeys(const YAML::Node& map, const std::string& path,
                const std::set<std::string>& allowed) const {
    if (!map.IsMap()) fail(path.empty() ? "<top level>" : path, "must be a mapping", &map);
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) {
        fail(path.empty() ? k : path + "." + k, "unknown key", &kv.first);
      }
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& key, const std::string& path) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) fail(path, "missing (required)", &map);
    return n;
  }

  double number(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(path, "must be a number", &n);
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(path, "must be a number (got '" + n.Scalar() + "')", &n);
    }
    if (!std::isfinite(v)) fail(path, "must be finite", &n);
    return v;
  }

  V2 pair(const YAML::Node& n, const std::string& path) const {
    if (!n.IsSequence() || n.size() != 2) fail(path, "must be [north, east]", &n);
    return V2(number(n[0], path + "[0]"), number(n[1], path + "[1]"));
  }

  std::string text(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(path, "must be a string", &n);
    return n.Scalar();
  }

  // Optional number with a default, checked by `ok`.
  template <typename Check>
  double optNumber(const YAML::Node& map, const std::string& key, const std::string& path,
                   double dflt, Check ok, const char* rule) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) return dflt;
    const double v = number(n, path + "." + key);
    if (!ok(v)) {
      std::ostringstream m;
      m << rule << " (got " << v << ")";
      fail(path + "." + key, m.str(), &n);
    }
    return v;
  }
};

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

World parse(const YAML::Node& root, const std::string& source) {
  const Ctx c{source};
  World w;
  w.source = source;
  c.onlyKeys(root, "", {"version", "name", "area", "depth", "start", "camera", "structures",
                        "sonar", "camera_model", "vehicle", "noise"});

  const YAML::Node ver = c.required(root, "version", "version");
  const double version = c.number(ver, "version");
  if (version != 1.0) c.fail("version", "unsupported version " + fmt(version) + " (this loader reads 1)", &ver);
  w.version = 1;
  w.name = c.text(c.required(root, "name", "name"), "name");

  // Area.
  const YAML::Node area = c.required(root, "area", "area");
  c.onlyKeys(area, "area", {"origin", "size", "resolution"});
  w.area_origin_ne = c.pair(c.required(area, "origin", "area.origin"), "area.origin");
  w.area_size_ne = c.pair(c.required(area, "size", "area.size"), "area.size");
  const YAML::Node res = c.required(area, "resolution", "area.resolution");
  w.resolution_m = c.number(res, "area.resolution");
  if (!(w.resolution_m > 0.0)) c.fail("area.resolution", "must be > 0 (got " + fmt(w.resolution_m) + ")", &res);
  if (!(w.area_size_ne.x() > 0.0) || !(w.area_size_ne.y() > 0.0)) {
    c.fail("area.size", "both extents must be > 0", &area);
  }
  {
    GridGeometry g;
    const GridConfigError e = GridGeometry::make(
        Vec2f(static_cast<float>(w.area_origin_ne.x()), static_cast<float>(w.area_origin_ne.y())),
        Vec2f(static_cast<float>(w.area_size_ne.x()), static_cast<float>(w.area_size_ne.y())),
        static_cast<float>(w.resolution_m), g);
    if (e != GridConfigError::ok) {
      c.fail("area", std::string("does not fit the firmware grid: ") + describe(e) + " (" +
                         fmt(std::ceil(w.area_size_ne.x() / w.resolution_m)) + " x " +
                         fmt(std::ceil(w.area_size_ne.y() / w.resolution_m)) + " cells, capacity " +
                         std::to_string(config::kMaxGridCells) + ")",
             &area);
    }
  }

  const YAML::Node depth = c.required(root, "depth", "depth");
  w.depth_m = c.number(depth, "depth");
  if (!(w.depth_m > 0.0)) c.fail("depth", "must be > 0 m (positive down)", &depth);

  const YAML::Node cam = c.required(root, "camera", "camera");
  const std::string side = c.text(cam, "camera");
  if (side == "left") w.camera_side = CameraSide::left;
  else if (side == "right") w.camera_side = CameraSide::right;
  else c.fail("camera", "must be left or right (got '" + side + "')", &cam);

  // Optional sections.
  auto pos = [](double v) { return v > 0.0; };
  auto nonneg = [](double v) { return v >= 0.0; };
  auto prob = [](double v) { return v >= 0.0 && v <= 1.0; };
  if (const YAML::Node s = root["sonar"]; s.IsDefined() && !s.IsNull()) {
    c.onlyKeys(s, "sonar", {"min_range", "max_range", "step_deg", "sector_deg", "beam_width_deg"});
    SonarModel d;
    w.sonar.min_range_m = c.optNumber(s, "min_range", "sonar", d.min_range_m, nonneg, "must be >= 0");
    w.sonar.max_range_m = c.optNumber(s, "max_range", "sonar", d.max_range_m, pos, "must be > 0");
    w.sonar.step_deg = c.optNumber(s, "step_deg", "sonar", d.step_deg,
                                   [](double v) { return v > 0.0 && v <= 90.0; }, "must be in (0, 90]");
    w.sonar.sector_deg = c.optNumber(s, "sector_deg", "sonar", d.sector_deg,
                                     [](double v) { return v > 0.0 && v <= 360.0; }, "must be in (0, 360]");
    w.sonar.beam_width_deg = c.optNumber(s, "beam_width_deg", "sonar", d.beam_width_deg,
                                         [](double v) { return v >= 0.0 && v < 90.0; }, "must be in [0, 90)");
    if (!(w.sonar.max_range_m > w.sonar.min_range_m)) {
      c.fail("sonar.max_range", "must be greater than sonar.min_range", &s);
    }
  }
  if (const YAML::Node s = root["camera_model"]; s.IsDefined() && !s.IsNull()) {
    c.onlyKeys(s, "camera_model", {"hfov_deg", "min_range", "max_range", "frame_hz"});
    CameraModel d;
    w.camera.hfov_deg = c.optNumber(s, "hfov_deg", "camera_model", d.hfov_deg,
                                    [](double v) { return v > 0.0 && v < 180.0; }, "must be in (0, 180)");
    w.camera.min_range_m = c.optNumber(s, "min_range", "camera_model", d.min_range_m, nonneg, "must be >= 0");
    w.camera.max_range_m = c.optNumber(s, "max_range", "camera_model", d.max_range_m, pos, "must be > 0");
    w.camera.frame_hz = c.optNumber(s, "frame_hz", "camera_model", d.frame_hz,
                                    [](double v) { return v > 0.0 && v <= 100.0; }, "must be in (0, 100]");
    if (!(w.camera.max_range_m > w.camera.min_range_m)) {
      c.fail("camera_model.max_range", "must be greater than camera_model.min_range", &s);
    }
  }
  if (const YAML::Node s = root["vehicle"]; s.IsDefined() && !s.IsNull()) {
    c.onlyKeys(s, "vehicle", {"radius", "max_speed", "max_yaw_rate_deg"});
    VehicleModel d;
    w.vehicle.radius_m = c.optNumber(s, "radius", "vehicle", d.radius_m, pos, "must be > 0");
    w.vehicle.max_speed_mps = c.optNumber(s, "max_speed", "vehicle", d.max_speed_mps, pos, "must be > 0");
    w.vehicle.max_yaw_rate_deg_s =
        c.optNumber(s, "max_yaw_rate_deg", "vehicle", d.max_yaw_rate_deg_s, pos, "must be > 0");
  }
  if (const YAML::Node s = root["noise"]; s.IsDefined() && !s.IsNull()) {
    c.onlyKeys(s, "noise", {"range_sigma", "outlier_rate", "miss_rate", "drift_per_m"});
    auto get = [&](const char* key, auto check, const char* rule) -> std::optional<double> {
      if (!s[key].IsDefined() || s[key].IsNull()) return std::nullopt;
      return c.optNumber(s, key, "noise", 0.0, check, rule);
    };
    w.noise_override.range_sigma_m = get("range_sigma", nonneg, "must be >= 0");
    w.noise_override.outlier_rate = get("outlier_rate", prob, "must be in [0, 1]");
    w.noise_override.miss_rate = get("miss_rate", prob, "must be in [0, 1]");
    w.noise_override.drift_per_m = get("drift_per_m", nonneg, "must be >= 0");
  }

  // Structures.
  const YAML::Node ss = c.required(root, "structures", "structures");
  if (!ss.IsSequence()) c.fail("structures", "must be a list", &ss);
  for (std::size_t i = 0; i < ss.size(); ++i) {
    const std::string path = "structures[" + std::to_string(i) + "]";
    const YAML::Node s = ss[i];
    c.onlyKeys(s, path, {"name", "polygon"});
    Structure st;
    st.name = c.text(c.required(s, "name", path + ".name"), path + ".name");
    const YAML::Node poly = c.required(s, "polygon", path + ".polygon");
    if (!poly.IsSequence()) c.fail(path + ".polygon", "must be a list of [north, east]", &poly);
    std::vector<V2> v;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      v.push_back(c.pair(poly[k], path + ".polygon[" + std::to_string(k) + "]"));
    }
    std::string why;
    if (!isSimplePolygon(v, why)) c.fail(path + ".polygon", "not a simple polygon: " + why, &poly);
    st.polygon = Polygon(std::move(v));
    for (std::size_t j = 0; j < w.structures.size(); ++j) {
      if (polygonsOverlap(st.polygon, w.structures[j].polygon)) {
        c.fail(path + ".polygon", "overlaps structures[" + std::to_string(j) + "] ('" +
                                      w.structures[j].name + "')", &poly);
      }
    }
    w.structures.push_back(std::move(st));
  }

  // Start: inside the area, clear of every structure by more than the vehicle radius.
  const YAML::Node start = c.required(root, "start", "start");
  c.onlyKeys(start, "start", {"north", "east", "yaw"});
  w.start_ne = V2(c.number(c.required(start, "north", "start.north"), "start.north"),
                  c.number(c.required(start, "east", "start.east"), "start.east"));
  w.start_yaw_rad = c.number(c.required(start, "yaw", "start.yaw"), "start.yaw") * M_PI / 180.0;
  const Box2 box = w.areaBox();
  if (!(w.start_ne.x() > box.lo.x() && w.start_ne.x() < box.hi.x() && w.start_ne.y() > box.lo.y() &&
        w.start_ne.y() < box.hi.y())) {
    c.fail("start", "[" + fmt(w.start_ne.x()) + ", " + fmt(w.start_ne.y()) + "] lies outside the area", &start);
  }
  for (std::size_t j = 0; j < w.structures.size(); ++j) {
    const double d = w.structures[j].polygon.signedDistance(w.start_ne);
    if (!(d > w.vehicle.radius_m)) {
      c.fail("start", "must lie more than vehicle.radius (" + fmt(w.vehicle.radius_m) +
                          " m) outside structures[" + std::to_string(j) + "] ('" +
                          w.structures[j].name + "'); signed distance is " + fmt(d) + " m",
             &start);
    }
  }
  return w;
}

}  // namespace

World loadWorldText(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) throw WorldError(source + ": empty world file");
  try {
    return parse(root, source);
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

World loadWorldFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw WorldError(path + ": cannot open world file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return loadWorldText(ss.str(), path);
}

}  // namespace uvp::sim
