#include "host/sim/scripted_autonomy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uvp::sim {

namespace {
constexpr double kWaypointSpacing_m = 1.0;
constexpr double kLookahead_m = 1.5;
constexpr double kArrive_m = 0.7;
constexpr double kArcStepRad = 15.0 * M_PI / 180.0;
constexpr float kOccupiedTau = 0.1f;
constexpr double kPivotArrive_m = 0.3;
constexpr double kPivotAlignedRad = 2.0 * M_PI / 180.0;
}  // namespace

ScriptedCircuitAutonomy::ScriptedCircuitAutonomy(const World& world, double standoff_m,
                                                 Corners corners)
    : world_(world),
      standoff_m_(standoff_m),
      // Beyond the camera's range from the corner, by 0.7 m for the navigation drift.
      pivot_distance_m_(world.camera.max_range_m + 0.7),
      corners_(corners) {}
ScriptedCircuitAutonomy::~ScriptedCircuitAutonomy() = default;

bool ScriptedCircuitAutonomy::start(const MissionSetup& setup, std::string& err) {
  setup_ = setup;
  GridGeometry g;
  const GridConfigError e = GridGeometry::make(setup.box_origin_ne, setup.box_size_ne, setup.resolution_m, g);
  if (e != GridConfigError::ok) {
    err = describe(e);
    return false;
  }
  grid_ = std::make_unique<Grid>();
  if (grid_->configure(g) != GridConfigError::ok) {
    err = "grid configuration failed";
    return false;
  }
  buildPath(world_.start_ne);
  target_ = 0;
  started_ = true;
  return true;
}

void ScriptedCircuitAutonomy::buildPath(const V2& from) {
  const Scene scene(world_.polygons());
  const std::vector<bool> scored = world_.scoredStructures();
  const Box2 box = world_.areaBox();
  const double margin = world_.vehicle.radius_m + 0.5;
  const double min_clear = world_.vehicle.radius_m + 1.0;
  const bool camera_right = world_.camera_side == CameraSide::right;

  // A straight transit is acceptable when every point of it keeps 0.3 m more than the radius.
  auto clearTransit = [&](const V2& a, const V2& b) {
    const double len = (b - a).norm();
    const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.25)));
    for (int i = 0; i <= steps; ++i) {
      if (scene.signedDistance(a + (b - a) * (static_cast<double>(i) / steps)) < world_.vehicle.radius_m + 0.3) {
        return false;
      }
    }
    return true;
  };
  std::vector<int> todo;
  for (std::size_t k = 0; k < world_.structures.size(); ++k) {
    if (scored[k]) todo.push_back(static_cast<int>(k));
  }
  V2 pos = from;
  while (!todo.empty()) {
    // One stand-off circuit per structure: offset points along each edge and arcs round corners.
    std::vector<std::pair<V2, bool>> ring;  // point, valid
    std::vector<double> heading;
    double best_d = std::numeric_limits<double>::infinity();
    std::size_t best_t = 0, best_i = 0;
    std::vector<std::vector<std::pair<V2, bool>>> rings;
    std::vector<std::vector<double>> headings;
    std::vector<std::vector<bool>> pivots;
    for (std::size_t ti = 0; ti < todo.size(); ++ti) {
      const Polygon& p = world_.structures[static_cast<std::size_t>(todo[ti])].polygon;
      const bool forward = (p.signedArea() > 0) == camera_right;  // structure on the camera side
      std::vector<std::pair<V2, bool>> r;
      std::vector<double> h;
      std::vector<bool> piv;
      const std::size_t n = p.size();
      for (std::size_t j = 0; j < n; ++j) {
        const std::size_t i = forward ? j : (n - 1 - j);  // edge index in walking order
        const V2 a = forward ? p.vertex(i) : p.vertexAfter(i);
        const V2 b = forward ? p.vertexAfter(i) : p.vertex(i);
        const V2 nrm = p.outwardNormal(i);
        const V2 ab = b - a;
        const std::size_t inext = forward ? (i + 1) % n : (i + n - 1) % n;
        const V2 n2 = p.outwardNormal(inext);
        const double turn = std::atan2(cross2(nrm, n2), nrm.dot(n2));
        const V2 dnext = forward ? V2(p.vertexAfter(inext) - p.vertex(inext)) : V2(p.vertex(inext) - p.vertexAfter(inext));
        // Convex corner: the next edge bends back toward the structure.
        const bool convex = nrm.dot(dnext) < -1e-9;
        if (corners_ != Corners::arc) {
          // The face's stand-off line, from where the previous leg left off to the corner's
          // pivot: past a convex corner by the stand-off (where the next face's line starts),
          // at a reflex corner where the two stand-off lines meet.
          const double len = ab.norm();
          const V2 u = ab / len;
          const std::size_t iprev = forward ? (i + n - 1) % n : (i + 1) % n;
          const V2 nprev = p.outwardNormal(iprev);
          // Offset along u where this face's stand-off line meets a neighbour's (reflex corner).
          auto meet = [&](const V2& corner, const V2& other_normal) {
            // (a + s nrm + t u - corner) . other_normal = s
            const double denom = u.dot(other_normal);
            if (std::abs(denom) < 1e-9) return 0.0;
            return (standoff_m_ - (a + standoff_m_ * nrm - corner).dot(other_normal)) / denom;
          };
          const bool prev_convex = nprev.dot(u) < -1e-9;  // the corner at a, as `convex` at b
          // wide_pivot: the line starts at the face's end (the leg from the previous pivot
          // arrives there) and runs on past the far end by the LOS lookahead, so that the
          // outward turn toward the pivot begins beyond the face.
          // A wide pivot lies on the exterior bisector of the corner, pivot_distance_m_ from
          // it: the nearest point of either face is then the corner itself, beyond the camera's
          // range. It is used where it is a valid place for the vehicle; else the plain pivot.
          auto widePivot = [&](const V2& corner, const V2& n_in, const V2& n_out, V2& at) {
            const V2 m = n_in + n_out;
            if (m.norm() < 1e-9) return false;
            at = corner + pivot_distance_m_ * (m / m.norm());
            return box.contains(at, -margin) && scene.signedDistance(at) >= min_clear;
          };
          V2 pivot_here, pivot_prev;
          const bool wide_end = corners_ == Corners::wide_pivot && convex && widePivot(b, nrm, n2, pivot_here);
          const bool wide_start =
              corners_ == Corners::wide_pivot && prev_convex && widePivot(a, nprev, nrm, pivot_prev);
          const double t0 = prev_convex ? (wide_start ? 0.0 : -standoff_m_) : meet(a, nprev);
          const double t1 = convex ? len + (wide_end ? kLookahead_m : standoff_m_) : meet(b, n2);
          const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / kWaypointSpacing_m)));
          for (int s = 0; s <= steps; ++s) {
            const double t = t0 + (t1 - t0) * static_cast<double>(s) / steps;
            r.push_back({a + t * u + standoff_m_ * nrm, true});
            h.push_back(std::atan2(u.y(), u.x()));
            piv.push_back(s == steps && !wide_end);
          }
          if (wide_end) {
            r.push_back({pivot_here, true});
            h.push_back(std::atan2(u.y(), u.x()));
            piv.push_back(true);
          }
          continue;
        }
        const int steps = std::max(1, static_cast<int>(std::ceil(ab.norm() / kWaypointSpacing_m)));
        for (int s = 0; s <= steps; ++s) {
          r.push_back({a + (static_cast<double>(s) / steps) * ab + standoff_m_ * nrm, true});
          h.push_back(std::atan2(ab.y(), ab.x()));
          piv.push_back(false);
        }
        // Arc round the corner at b toward the next edge's normal (convex corners only).
        if (convex) {
          const int arcs = static_cast<int>(std::ceil(std::abs(turn) / kArcStepRad));
          const double a0 = std::atan2(nrm.y(), nrm.x());
          for (int s = 1; s < arcs; ++s) {
            const double ang = a0 + turn * s / arcs;
            r.push_back({b + standoff_m_ * dirOf(ang), true});
            h.push_back(ang + (turn > 0 ? 0.5 * M_PI : -0.5 * M_PI));
            piv.push_back(false);
          }
        }
      }
      for (auto& q : r) {
        q.second = box.contains(q.first, -margin) && scene.signedDistance(q.first) >= min_clear;
      }
      for (std::size_t i = 0; i < r.size(); ++i) {
        if (!r[i].second || !clearTransit(pos, r[i].first)) continue;
        const double d = (r[i].first - pos).norm();
        if (d < best_d) {
          best_d = d;
          best_t = ti;
          best_i = i;
        }
      }
      rings.push_back(std::move(r));
      headings.push_back(std::move(h));
      pivots.push_back(std::move(piv));
    }
    if (!std::isfinite(best_d)) break;  // nothing reachable is left
    ring = rings[best_t];
    heading = headings[best_t];
    todo.erase(todo.begin() + static_cast<std::ptrdiff_t>(best_t));

    // Find the longest run of invalid points (cyclically); cut the circuit there.
    const std::size_t n = ring.size();
    std::size_t gap_len = 0, gap_end = 0, run = 0;
    for (std::size_t i = 0; i < 2 * n; ++i) {
      if (!ring[i % n].second) {
        ++run;
        if (run > gap_len && run <= n) {
          gap_len = run;
          gap_end = (i + 1) % n;  // first valid index after the gap
        }
      } else {
        run = 0;
      }
    }
    std::vector<std::size_t> order;
    if (gap_len == 0) {
      // Closed circuit: enter at the nearest point reachable in a straight line, go round, close.
      std::size_t s0 = best_i;
      std::size_t extra = 2;
      if (corners_ == Corners::wide_pivot) {
        // Enter at the pivot nearest the vehicle and close the circuit there: the camera then
        // meets the first face from its extension line, as every other face.
        double best_pivot_d = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n; ++i) {
          if (!ring[i].second || !pivots[best_t][i] || !clearTransit(pos, ring[i].first)) continue;
          const double d = (ring[i].first - pos).norm();
          if (d < best_pivot_d) {
            best_pivot_d = d;
            s0 = i;
          }
        }
        extra = 0;
      }
      for (std::size_t i = 0; i <= n + extra; ++i) order.push_back((s0 + i) % n);
    } else {
      for (std::size_t i = 0; i < n - gap_len; ++i) order.push_back((gap_end + i) % n);
    }
    for (std::size_t i = 0; i < n; ++i) {
      ViewpointMark vm{Vec2f(static_cast<float>(ring[i].first.x()), static_cast<float>(ring[i].first.y())),
                       static_cast<float>(heading[i])};
      if (!ring[i].second) discarded_.push_back(vm);
      else if (i % 4 == 0) selected_.push_back(vm);
    }
    for (std::size_t idx : order) {
      if (!ring[idx].second) continue;
      path_.push_back(ring[idx].first);
      pivot_.push_back(pivots[best_t][idx]);
    }
    if (!path_.empty()) pos = path_.back();
  }
}

std::vector<Vec2f> ScriptedCircuitAutonomy::plannedPath() const {
  std::vector<Vec2f> out;
  for (std::size_t i = target_; i < path_.size(); ++i) {
    out.emplace_back(static_cast<float>(path_[i].x()), static_cast<float>(path_[i].y()));
  }
  return out;
}

void ScriptedCircuitAutonomy::relabel(const CellCoord& c) {
  Cell& k = grid_->cell(c);
  CellLabel l = k.label;
  const unsigned tot = static_cast<unsigned>(k.empty_count) + k.occupied_count;
  if (tot > 0) {
    const float tau = static_cast<float>(k.occupied_count) / static_cast<float>(tot);
    l = tau > kOccupiedTau ? ((k.flags & kCellCameraSeen) ? CellLabel::viewed : CellLabel::occupied)
                           : CellLabel::empty;
  }
  grid_->setLabel(c, l);
}

void ScriptedCircuitAutonomy::mapPing(const NavState& nav, const PingReport& p) {
  const GridGeometry& g = grid_->geometry();
  const float b = nav.yaw_rad + p.head_bearing_rad;
  const Vec2f o(nav.north_m, nav.east_m);
  const Vec2f d = headingVector(b);
  const float end = p.detected ? p.range_m : setup_.sonar.max_range_m;
  const float stepm = 0.5f * g.resolution_m;
  CellCoord last{-1, -1};
  const CellCoord hit = g.cellOf(o + d * end);
  for (float r = setup_.sonar.min_range_m; r < end; r += stepm) {
    const CellCoord c = g.cellOf(o + d * r);
    if (c == last || c == hit || !g.inBounds(c)) continue;
    last = c;
    Cell& k = grid_->cell(c);
    if (k.empty_count < 0xFFFF) ++k.empty_count;
    relabel(c);
  }
  if (p.detected && g.inBounds(hit)) {
    Cell& k = grid_->cell(hit);
    if (k.occupied_count < 0xFFFF) ++k.occupied_count;
    relabel(hit);
  }
}

void ScriptedCircuitAutonomy::markCamera(const NavState& nav) {
  const GridGeometry& g = grid_->geometry();
  const float axis = nav.yaw_rad + cameraAxisBearingRad(setup_.camera.side);
  const Vec2f o(nav.north_m, nav.east_m);
  const Vec2f ax = headingVector(axis);
  const float rmax = setup_.camera.max_range_m;
  const CellCoord lo = g.cellOf(o - Vec2f(rmax, rmax));
  const CellCoord hi = g.cellOf(o + Vec2f(rmax, rmax));
  const float cos_half = std::cos(0.5f * setup_.camera.hfov_rad);
  for (std::int32_t n = std::max(0, lo.north); n <= std::min(g.cells_north - 1, hi.north); ++n) {
    for (std::int32_t e = std::max(0, lo.east); e <= std::min(g.cells_east - 1, hi.east); ++e) {
      const CellCoord c{n, e};
      const Vec2f v = g.centreOf(c) - o;
      const float r = v.norm();
      if (r > rmax || r < setup_.camera.min_range_m || ax.dot(v) < cos_half * r) continue;
      Cell& k = grid_->cell(c);
      if (!isObstacle(k.label)) continue;
      k.flags |= kCellCameraSeen;
      relabel(c);
    }
  }
}

void ScriptedCircuitAutonomy::step(TimeUs now, const SensorBatch& in, ActuatorCommands& out) {
  out = ActuatorCommands{};
  out.depth_m = setup_.depth_m;
  out.heading_rad = in.nav.yaw_rad;
  if (!started_) {
    out.fault = true;
    return;
  }
  // Map each ping with the navigation sample nearest to its time.
  std::size_t k = 0;
  for (const PingReport& p : in.pings) {
    while (k + 1 < in.nav_samples.size() && in.nav_samples[k + 1].time_us <= p.time_us) ++k;
    mapPing(in.nav_samples.empty() ? in.nav : in.nav_samples[k], p);
  }
  if (last_camera_us_ < 0 || now - last_camera_us_ >= setup_.camera.frame_period_us) {
    markCamera(in.nav);
    last_camera_us_ = now;
  }
  const V2 pos(in.nav.north_m, in.nav.east_m);
  // Never look past a pivot: it must be reached and turned at.
  while (target_ + 1 < path_.size() && !pivot_[target_] && (path_[target_] - pos).norm() < kLookahead_m) {
    ++target_;
  }
  if (path_.empty() || (target_ + 1 >= path_.size() && (path_[target_] - pos).norm() < kArrive_m)) {
    out.mission_complete = true;
    out.surge_mps = 0.0f;
    return;
  }
  if (pivot_[target_] && target_ + 1 < path_.size() && (path_[target_] - pos).norm() < kPivotArrive_m) {
    // At the corner: stop and turn in place to the next leg, then go on.
    const V2 leg = path_[target_ + 1] - path_[target_];
    const double want = std::atan2(leg.y(), leg.x());
    const double err = std::remainder(want - static_cast<double>(in.nav.yaw_rad), 2.0 * M_PI);
    out.heading_rad = static_cast<float>(want);
    out.surge_mps = 0.0f;
    if (std::abs(err) < kPivotAlignedRad) ++target_;
    return;
  }
  const V2 d = path_[target_] - pos;
  const double want = std::atan2(d.y(), d.x());
  double err = want - in.nav.yaw_rad;
  err = std::atan2(std::sin(err), std::cos(err));
  out.heading_rad = static_cast<float>(want);
  // Wait at the surface until near mission depth; slow down while turning.
  const bool at_depth = std::abs(in.nav.depth_m - setup_.depth_m) < 0.3f;
  const double speed = at_depth ? setup_.vehicle.max_speed_mps * std::max(0.0, std::cos(err)) : 0.0;
  out.surge_mps = static_cast<float>(std::abs(err) > 1.2 ? 0.0 : speed);
}

bool ScriptedCircuitAutonomy::riskLayer(FloatLayer& out) const {
  if (!grid_) return false;
  const GridGeometry& g = grid_->geometry();
  out.geometry = g;
  out.values.assign(static_cast<std::size_t>(g.cellCount()), 0.0f);
  const float influence_m = 3.0f;
  const int reach = static_cast<int>(std::ceil(influence_m / g.resolution_m));
  for (std::int32_t i = 0; i < g.cellCount(); ++i) {
    if (!isObstacle(grid_->cell(i).label)) continue;
    const CellCoord c = g.coordOf(i);
    for (int dn = -reach; dn <= reach; ++dn) {
      for (int de = -reach; de <= reach; ++de) {
        const CellCoord q{c.north + dn, c.east + de};
        if (!g.inBounds(q)) continue;
        const float dist = g.resolution_m * std::sqrt(static_cast<float>(dn * dn + de * de));
        const float risk = std::max(0.0f, 1.0f - dist / influence_m);
        float& v = out.values[static_cast<std::size_t>(g.indexOf(q))];
        v = std::max(v, risk);
      }
    }
  }
  return true;
}

}  // namespace uvp::sim
