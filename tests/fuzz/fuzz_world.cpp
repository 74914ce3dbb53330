// fuzz_world: the simulator's world loader (host/sim/world.hpp loadWorldText) over arbitrary text.
//
// WorldError is the loader's defined answer to a bad file; any other exception type, a crash or a
// sanitizer report is a bug. A world that loads must satisfy the rules of
// /work/shared/worlds/FORMAT.md that the rest of the simulator relies on (checked below): finite,
// positive area and resolution, a positive depth, the start inside the area, sensor and vehicle
// numbers finite and ordered, every structure a polygon of >= 3 finite vertices; and the derived
// views (polygons, scored structures, firmware parameter structs) must be computable.
// fuzz-libs: uvp_sim
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "host/sim/world.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace uvp;
using namespace uvp::sim;

namespace {

bool finite(double v) { return std::isfinite(v); }

void checkWorld(const World& w) {
  UVP_FUZZ_CHECK(finite(w.area_origin_ne.x()) && finite(w.area_origin_ne.y()));
  UVP_FUZZ_CHECK(finite(w.area_size_ne.x()) && w.area_size_ne.x() > 0.0);
  UVP_FUZZ_CHECK(finite(w.area_size_ne.y()) && w.area_size_ne.y() > 0.0);
  UVP_FUZZ_CHECK(finite(w.resolution_m) && w.resolution_m > 0.0);
  UVP_FUZZ_CHECK(finite(w.depth_m) && w.depth_m > 0.0);
  UVP_FUZZ_CHECK(finite(w.start_ne.x()) && finite(w.start_ne.y()) && finite(w.start_yaw_rad));
  UVP_FUZZ_CHECK(w.areaBox().contains(w.start_ne));
  UVP_FUZZ_CHECK(w.sonar.min_range_m >= 0.0 && w.sonar.max_range_m > w.sonar.min_range_m);
  UVP_FUZZ_CHECK(finite(w.sonar.max_range_m) && finite(w.sonar.step_deg) && w.sonar.step_deg > 0);
  UVP_FUZZ_CHECK(finite(w.camera.hfov_deg) && w.camera.hfov_deg > 0.0);
  UVP_FUZZ_CHECK(w.camera.max_range_m > w.camera.min_range_m && finite(w.camera.max_range_m));
  UVP_FUZZ_CHECK(finite(w.vehicle.radius_m) && w.vehicle.radius_m >= 0.0);
  UVP_FUZZ_CHECK(finite(w.vehicle.max_speed_mps) && w.vehicle.max_speed_mps > 0.0);
  for (const Structure& s : w.structures) {
    UVP_FUZZ_CHECK(s.polygon.vertices().size() >= 3);
    for (const V2& v : s.polygon.vertices()) UVP_FUZZ_CHECK(finite(v.x()) && finite(v.y()));
  }
  const std::vector<Polygon> polys = w.polygons();
  UVP_FUZZ_CHECK(polys.size() == w.structures.size());
  UVP_FUZZ_CHECK(w.scoredStructures().size() == w.structures.size());
  const SonarParams sp = w.sonarParams();
  UVP_FUZZ_CHECK(std::isfinite(sp.max_range_m) && sp.max_range_m > sp.min_range_m);
  const CameraParams cp = w.cameraParams();
  UVP_FUZZ_CHECK(std::isfinite(cp.hfov_rad) && cp.hfov_rad > 0.0f);
  const VehicleParams vp = w.vehicleParams();
  UVP_FUZZ_CHECK(std::isfinite(vp.radius_m));
  for (NoisePreset p : {NoisePreset::none, NoisePreset::default_noise, NoisePreset::harsh}) {
    const NoiseModel n = w.noise(p);
    UVP_FUZZ_CHECK(finite(n.range_sigma_m) && n.range_sigma_m >= 0.0);
    UVP_FUZZ_CHECK(n.outlier_rate >= 0.0 && n.outlier_rate <= 1.0);
    UVP_FUZZ_CHECK(n.miss_rate >= 0.0 && n.miss_rate <= 1.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const World w = loadWorldText(text, "fuzz.yaml");
    checkWorld(w);
  } catch (const WorldError& e) {
    UVP_FUZZ_CHECK(e.what() != nullptr && e.what()[0] != '\0');
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_world: unexpected exception (not WorldError): %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz_world: unexpected non-std exception\n");
    std::abort();
  }
  return 0;
}
