#include "host/plancheck/problems.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/common/snapshot_files.hpp"

namespace uvp::plancheck {

namespace fs = std::filesystem;

namespace {

// Rasterises a rotated rectangle (centre, half sizes, angle) as obstacle cells.
void stampBox(Grid& grid, double cn, double ce, double half_a, double half_b, double angle,
              CellLabel label) {
  const GridGeometry& g = grid.geometry();
  const double ca = std::cos(angle);
  const double sa = std::sin(angle);
  const double reach = std::hypot(half_a, half_b) + g.resolution_m;
  const CellCoord lo = g.cellOf(Vec2f(static_cast<float>(cn - reach), static_cast<float>(ce - reach)));
  const CellCoord hi = g.cellOf(Vec2f(static_cast<float>(cn + reach), static_cast<float>(ce + reach)));
  for (std::int32_t n = std::max(0, lo.north); n <= std::min(g.cells_north - 1, hi.north); ++n) {
    for (std::int32_t e = std::max(0, lo.east); e <= std::min(g.cells_east - 1, hi.east); ++e) {
      const Vec2f c = g.centreOf(CellCoord{n, e});
      const double dn = c.x() - cn;
      const double de = c.y() - ce;
      const double u = ca * dn + sa * de;
      const double v = -sa * dn + ca * de;
      if (std::fabs(u) <= half_a && std::fabs(v) <= half_b) grid.setLabel(CellCoord{n, e}, label);
    }
  }
}

// Cells whose centre is a valid state, flood-filled (4-neighbours, valid motion between centres)
// from `seed`. Returns the component id per cell (-1 = not valid or not reached).
std::vector<int> components(const RiskMap& map, std::vector<std::int32_t>& component_size) {
  const GridGeometry& g = map.geometry();
  const std::int32_t n = g.cellCount();
  std::vector<int> comp(static_cast<std::size_t>(n), -1);
  std::vector<char> valid(static_cast<std::size_t>(n), 0);
  for (std::int32_t i = 0; i < n; ++i) valid[static_cast<std::size_t>(i)] = map.stateValid(g.centreOf(g.coordOf(i)));
  int next_id = 0;
  std::deque<std::int32_t> queue;
  for (std::int32_t s = 0; s < n; ++s) {
    if (!valid[static_cast<std::size_t>(s)] || comp[static_cast<std::size_t>(s)] >= 0) continue;
    comp[static_cast<std::size_t>(s)] = next_id;
    std::int32_t size = 0;
    queue.push_back(s);
    while (!queue.empty()) {
      const std::int32_t u = queue.front();
      queue.pop_front();
      ++size;
      const CellCoord c = g.coordOf(u);
      const CellCoord nbs[4] = {{c.north + 1, c.east}, {c.north - 1, c.east}, {c.north, c.east + 1}, {c.north, c.east - 1}};
      for (const CellCoord& nb : nbs) {
        if (!g.inBounds(nb)) continue;
        const std::int32_t v = g.indexOf(nb);
        if (!valid[static_cast<std::size_t>(v)] || comp[static_cast<std::size_t>(v)] >= 0) continue;
        if (!map.motionValid(g.centreOf(c), g.centreOf(nb))) continue;
        comp[static_cast<std::size_t>(v)] = next_id;
        queue.push_back(v);
      }
    }
    component_size.push_back(size);
    ++next_id;
  }
  return comp;
}

std::string readToken(std::istream& in) {
  std::string tok;
  for (;;) {
    int ch = in.peek();
    if (ch == EOF) break;
    if (ch == '#') {
      std::string skip;
      std::getline(in, skip);
      continue;
    }
    if (std::isspace(ch)) {
      in.get();
      if (!tok.empty()) break;
      continue;
    }
    tok.push_back(static_cast<char>(in.get()));
  }
  return tok;
}

// Binary PGM (P5, maxval <= 255). Row 0 first.
std::vector<std::uint8_t> readPgm(const std::string& path, int& width, int& height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  if (readToken(in) != "P5") throw std::runtime_error(path + ": not a binary PGM (P5)");
  width = std::stoi(readToken(in));
  height = std::stoi(readToken(in));
  const int maxval = std::stoi(readToken(in));
  if (width <= 0 || height <= 0 || maxval <= 0 || maxval > 255) {
    throw std::runtime_error(path + ": unsupported PGM size or maxval");
  }
  std::vector<std::uint8_t> px(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  in.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size()));
  if (in.gcount() != static_cast<std::streamsize>(px.size())) {
    throw std::runtime_error(path + ": truncated pixel data");
  }
  return px;
}

Vec2f readPair(const YAML::Node& node, const std::string& key, const std::string& file) {
  const YAML::Node v = node[key];
  if (!v || !v.IsSequence() || v.size() != 2) {
    throw std::runtime_error(file + ": '" + key + "' must be [north, east]");
  }
  return Vec2f(v[0].as<float>(), v[1].as<float>());
}

}  // namespace

Problem generateProblem(ProblemRng& rng, int index) {
  for (int attempt = 0; attempt < 50; ++attempt) {
    Problem p;
    p.name = "random-" + std::to_string(index);
    p.grid = std::make_unique<Grid>();
    const float res = 0.5f;
    const double size_n = std::round(rng.uniform(30.0, 200.0));
    const double size_e = std::round(rng.uniform(30.0, 200.0));
    GridGeometry geo;
    const Vec2f origin(static_cast<float>(-size_n / 2), static_cast<float>(-size_e / 2));
    if (GridGeometry::make(origin, Vec2f(static_cast<float>(size_n), static_cast<float>(size_e)), res, geo) !=
            GridConfigError::ok ||
        p.grid->configure(geo) != GridConfigError::ok) {
      throw std::runtime_error("random box does not fit the grid capacity");
    }
    Grid& grid = *p.grid;
    // Known free water around the structures is labelled empty, the rest stays unseen.
    for (std::int32_t i = 0; i < geo.cellCount(); ++i) {
      if (rng.uniform(0, 1) < 0.5) grid.setLabel(geo.coordOf(i), CellLabel::empty);
    }
    const double area = size_n * size_e;
    const int structures = std::max(3, static_cast<int>(area / 350.0));
    for (int s = 0; s < structures; ++s) {
      const double cn = rng.uniform(origin.x(), origin.x() + size_n);
      const double ce = rng.uniform(origin.y(), origin.y() + size_e);
      const CellLabel label = rng.uniform(0, 1) < 0.3 ? CellLabel::viewed : CellLabel::occupied;
      const int kind = rng.integer(0, 2);
      if (kind == 0) {  // breakwater block
        stampBox(grid, cn, ce, rng.uniform(2.0, 7.0), rng.uniform(2.0, 7.0),
                 rng.uniform(0, 1) < 0.5 ? 0.0 : rng.uniform(0.0, 3.14159), label);
      } else if (kind == 1) {  // wall
        stampBox(grid, cn, ce, rng.uniform(5.0, 20.0), rng.uniform(0.5, 1.5),
                 rng.uniform(0, 1) < 0.6 ? 1.5708 * rng.integer(0, 1) : rng.uniform(0.0, 3.14159), label);
      } else {  // L-shaped quay corner
        const double len_a = rng.uniform(6.0, 18.0);
        const double len_b = rng.uniform(6.0, 18.0);
        const double th = rng.uniform(0.75, 1.5);
        stampBox(grid, cn + len_a / 2, ce, len_a / 2, th, 0.0, label);
        stampBox(grid, cn, ce + len_b / 2, th, len_b / 2, 0.0, label);
      }
    }
    p.risk.vehicle_radius_m = 0.8f;
    p.risk.risk_gain = 10.0f;
    p.risk.influence_m = 3.0f;
    auto risk = std::make_unique<RiskMap>();
    if (risk->setParams(p.risk) != RiskMapError::ok || risk->refresh(grid) != RiskMapError::ok) {
      throw std::runtime_error("risk map refresh failed");
    }
    std::vector<std::int32_t> sizes;
    const std::vector<int> comp = components(*risk, sizes);
    const double diag = std::hypot(size_n, size_e);
    for (int tries = 0; tries < 400; ++tries) {
      const std::int32_t a = rng.integer(0, geo.cellCount() - 1);
      const std::int32_t b = rng.integer(0, geo.cellCount() - 1);
      const int ca = comp[static_cast<std::size_t>(a)];
      if (ca < 0 || ca != comp[static_cast<std::size_t>(b)]) continue;
      const Vec2f pa = geo.centreOf(geo.coordOf(a));
      const Vec2f pb = geo.centreOf(geo.coordOf(b));
      if ((pa - pb).norm() < 0.5 * diag) continue;
      p.start_ne = pa;
      p.goal_ne = pb;
      return p;
    }
  }
  throw std::runtime_error("could not generate a solvable random problem");
}

std::vector<std::string> listQueries(const std::string& dir) {
  std::vector<std::string> out;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": not a directory");
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = ".query.yaml";
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      out.push_back(entry.path().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

Problem loadProblem(const std::string& query_path) {
  Problem p;
  const fs::path qpath(query_path);
  const fs::path dir = qpath.parent_path();
  std::string stem = qpath.filename().string();
  stem = stem.substr(0, stem.size() - std::string(".query.yaml").size());
  p.name = stem;
  YAML::Node q;
  try {
    q = YAML::LoadFile(query_path);
  } catch (const std::exception& e) {
    throw std::runtime_error(query_path + ": " + e.what());
  }
  if (!q["map"]) throw std::runtime_error(query_path + ": missing 'map'");
  p.start_ne = readPair(q, "start", query_path);
  p.goal_ne = readPair(q, "goal", query_path);
  if (!q["vehicle_radius_m"] || !q["risk_gain"] || !q["risk_influence_m"]) {
    throw std::runtime_error(query_path + ": needs vehicle_radius_m, risk_gain, risk_influence_m");
  }
  p.risk.vehicle_radius_m = q["vehicle_radius_m"].as<float>();
  p.risk.risk_gain = q["risk_gain"].as<float>();
  p.risk.influence_m = q["risk_influence_m"].as<float>();
  // The planner's camera term (PLAN-24); a query without it is the paper's cost.
  if (q["camera_weight"]) p.risk.camera_weight = q["camera_weight"].as<float>();
  if (q["camera_axis_deg"]) p.risk.camera_axis_rad = q["camera_axis_deg"].as<float>() * (kPi / 180.0f);
  if (q["camera_range_m"]) p.risk.camera_range_m = q["camera_range_m"].as<float>();

  const std::string map_path = (dir / q["map"].as<std::string>()).string();
  YAML::Node m;
  try {
    m = YAML::LoadFile(map_path);
  } catch (const std::exception& e) {
    throw std::runtime_error(map_path + ": " + e.what());
  }
  if (!m["image"] || !m["resolution"] || !m["origin"] || !m["origin"].IsSequence() || m["origin"].size() < 2) {
    throw std::runtime_error(map_path + ": needs image, resolution, origin [east, north, 0]");
  }
  const float res = m["resolution"].as<float>();
  // map_server origin: x = east, y = north of the south-west corner.
  const Vec2f origin(m["origin"][1].as<float>(), m["origin"][0].as<float>());
  const bool has_labels = static_cast<bool>(m["labels"]);
  const std::string img_path = (dir / (has_labels ? m["labels"] : m["image"]).as<std::string>()).string();
  int w = 0;
  int h = 0;
  const std::vector<std::uint8_t> px = readPgm(img_path, w, h);
  GridGeometry geo;
  const GridConfigError ge = GridGeometry::make(origin, Vec2f(static_cast<float>(h) * res, static_cast<float>(w) * res), res, geo);
  if (ge != GridConfigError::ok) throw std::runtime_error(map_path + ": " + describe(ge));
  if (geo.cells_north != h || geo.cells_east != w) throw std::runtime_error(map_path + ": geometry mismatch");
  p.grid = std::make_unique<Grid>();
  if (p.grid->configure(geo) != GridConfigError::ok) throw std::runtime_error(map_path + ": grid refused");
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const std::uint8_t v = px[static_cast<std::size_t>(row) * static_cast<std::size_t>(w) + static_cast<std::size_t>(col)];
      CellLabel label = CellLabel::unseen;
      if (has_labels) {
        if (v >= kCellLabelCount) throw std::runtime_error(img_path + ": label value out of range");
        label = static_cast<CellLabel>(v);
      } else {
        label = v == 0 ? CellLabel::occupied : (v >= 250 ? CellLabel::empty : CellLabel::unseen);
      }
      p.grid->setLabel(CellCoord{h - 1 - row, col}, label);  // row 0 = northernmost
    }
  }
  return p;
}

void writeProblem(const Problem& p, const std::string& dir, const std::string& stem) {
  fs::create_directories(dir);
  host::writeSnapshotFiles(*p.grid, dir, stem, host::planningQuery(p.start_ne, p.goal_ne, p.risk));
}

}  // namespace uvp::plancheck
