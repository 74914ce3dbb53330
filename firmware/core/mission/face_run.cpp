#include "firmware/core/mission/face_run.hpp"

#include <algorithm>
#include <cmath>

namespace uvp {

FaceRunParamsError validate(const FaceRunParams& p) {
  const float all[] = {p.standoff_m,      p.lead_m,           p.pivot_distance_m,
                       p.pivot_clearance_m, p.line_clearance_m, p.max_gap_m,
                       p.band_m,          p.max_step_offset_m, p.max_face_m,
                       p.min_line_m,       p.min_face_m,        p.square_corner_max_rad,
                       p.max_direction_sd_rad};
  for (float v : all) {
    if (!std::isfinite(v)) return FaceRunParamsError::not_finite;
  }
  if (!(p.standoff_m > 0.0f)) return FaceRunParamsError::standoff_not_positive;
  if (!(p.lead_m > 0.0f) || !(p.pivot_distance_m > 0.0f) || !(p.max_gap_m > 0.0f) ||
      !(p.band_m > 0.0f) || !(p.max_step_offset_m > 0.0f) || !(p.max_face_m > 0.0f) ||
      !(p.min_line_m > 0.0f) || !(p.min_face_m > 0.0f)) {
    return FaceRunParamsError::lengths_not_positive;
  }
  // Both angles are tolerances about a face's direction: [0, pi/4], past which a corner is no
  // longer told from its faces.
  auto quarterTurn = [](float a_rad) { return a_rad >= 0.0f && a_rad <= 0.25f * kPi; };
  if (!quarterTurn(p.square_corner_max_rad)) return FaceRunParamsError::square_corner_out_of_range;
  if (!quarterTurn(p.max_direction_sd_rad)) return FaceRunParamsError::direction_sd_out_of_range;
  if (!(p.line_clearance_m > 0.0f) || p.line_clearance_m > p.standoff_m ||
      p.pivot_clearance_m < 0.0f) {
    return FaceRunParamsError::clearance_out_of_order;
  }
  return FaceRunParamsError::ok;
}

const char* describe(FaceRunParamsError e) {
  switch (e) {
    case FaceRunParamsError::ok: return "ok";
    case FaceRunParamsError::not_finite: return "face run: every parameter must be finite";
    case FaceRunParamsError::standoff_not_positive: return "face run: stand-off must be > 0";
    case FaceRunParamsError::lengths_not_positive:
      return "face run: lead, pivot distance, gap, band, step offset, max face, min line and min face must be > 0";
    case FaceRunParamsError::square_corner_out_of_range:
      return "face run: the square corner's largest angle must lie in [0, pi/4]";
    case FaceRunParamsError::direction_sd_out_of_range:
      return "face run: the largest standard error of a face's direction must lie in [0, pi/4]";
    case FaceRunParamsError::clearance_out_of_order:
      return "face run: need 0 < line clearance <= stand-off and pivot clearance >= 0";
  }
  return "invalid error code";
}

const char* describe(FaceRunStatus s) {
  switch (s) {
    case FaceRunStatus::ok: return "ok";
    case FaceRunStatus::no_face: return "no straight wall of min_face_m through the viewpoint's target";
    case FaceRunStatus::line_blocked: return "the stand-off line is blocked near the viewpoint";
    case FaceRunStatus::direction_uncertain:
      return "the face's direction is not known to max_direction_sd_rad yet";
    case FaceRunStatus::bad_input: return "non-finite viewpoint or map not ready";
  }
  return "invalid status";
}

namespace {

bool obstacleAt(const Grid& grid, const Vec2f& p_ne) {
  const CellCoord c = grid.geometry().cellOf(p_ne);
  return grid.geometry().inBounds(c) && isObstacle(grid.label(c));
}

// The wall's offset along `n` at `base`: the obstacle point nearest the prediction `s_pred`
// within +-band (the outer side tried first at each distance), then climbed outward while the
// next point is an obstacle too, so that the surface, not the inside of a thick wall, is found.
// Bound: (2 band / step + 1) probes, then at most as many climbing.
bool wallOffsetAt(const Grid& grid, const Vec2f& base, const Vec2f& n, float s_pred,
                  float band_m, float step_m, float& s_out) {
  const int k_max = static_cast<int>(band_m / step_m);
  for (int k = 0; k <= k_max; ++k) {
    for (int side = 0; side < 2; ++side) {
      if (k == 0 && side == 1) continue;
      float s = s_pred + (side == 0 ? 1.0f : -1.0f) * static_cast<float>(k) * step_m;
      if (!obstacleAt(grid, base + s * n)) continue;
      for (int j = 0; j < 2 * k_max && obstacleAt(grid, base + (s + step_m) * n); ++j) s += step_m;
      s_out = s;
      return true;
    }
  }
  return false;
}

// Least-squares line s = a + b t over the wall samples.
struct LineFit {
  // Float is enough: at most 2 max_face / resolution samples of |t| <= max_face, |s| <= 2 band.
  float sum_t = 0.0f, sum_s = 0.0f, sum_tt = 0.0f, sum_ts = 0.0f, sum_ss = 0.0f;
  std::int32_t count = 0;
  float t_min = 0.0f, t_max = 0.0f;
  void add(float t, float s) {
    sum_t += t;
    sum_s += s;
    sum_tt += t * t;
    sum_ts += t * s;
    sum_ss += s * s;
    t_min = count == 0 ? t : std::min(t_min, t);
    t_max = count == 0 ? t : std::max(t_max, t);
    ++count;
  }
  // How well the samples fix the slope: the inverse of its variance, sum (t - mean t)^2 over
  // the residuals' variance about the fitted line. The residual variance is floored at that of
  // the probe's quantisation (step^2 / 12): a clean wall is not known better than its cells.
  float slopeWeight(float probe_step_m) const {
    float slope = 0.0f, offset = 0.0f;
    if (count < 3 || !line(slope, offset)) return 0.0f;
    const float k = static_cast<float>(count);
    const float mean_t = sum_t / k, mean_s = sum_s / k;
    const float sxx = std::max(0.0f, sum_tt - k * mean_t * mean_t);
    const float sxy = sum_ts - k * mean_t * mean_s;
    const float syy = std::max(0.0f, sum_ss - k * mean_s * mean_s);
    const float residual_var = std::max(0.0f, syy - slope * sxy) / (k - 2.0f);
    const float floor_var = probe_step_m * probe_step_m / 12.0f;
    return sxx / std::max(residual_var, floor_var);
  }
  // The offset of the line of slope `slope` through the samples' centroid.
  float offsetFor(float slope) const {
    const float k = static_cast<float>(count);
    return (sum_s - slope * sum_t) / k;
  }
  // Slope b and offset a; false while the samples do not span a line.
  bool line(float& slope, float& offset) const {
    if (count < 2) return false;
    const float k = static_cast<float>(count);
    const float mean_t = sum_t / k, mean_s = sum_s / k;
    const float var_t = sum_tt / k - mean_t * mean_t;
    if (!(var_t > 1e-4f)) return false;
    slope = (sum_ts / k - mean_t * mean_s) / var_t;
    offset = mean_s - slope * mean_t;
    return true;
  }
};

// Wall samples along the straight line origin + t u, both ways, one cell per step, until the
// wall has been missing for more than max_gap_m. A sample must lie within max_step_offset_m of
// the prediction: s = 0 while `track` is false or fewer than four samples are in, else the line
// fitted so far (so a long wall is followed although the first direction was a little off, and a
// corner, where the wall leaves that line, ends the walk). One way only (along +u) when
// both_ways is false.
LineFit walkWall(const Grid& grid, const Vec2f& origin, const Vec2f& u, const Vec2f& n,
                 const FaceRunParams& p, bool track, bool both_ways = true) {
  LineFit fit;
  const float res = grid.geometry().resolution_m;
  const std::int32_t max_steps = static_cast<std::int32_t>(p.max_face_m / res);
  const float probe_m = 0.5f * res;
  for (int dir = 1; dir >= (both_ways ? -1 : 1); dir -= 2) {
    float gap_m = 0.0f;
    for (std::int32_t k = dir > 0 ? 0 : 1; k <= max_steps; ++k) {
      const float t = static_cast<float>(dir * k) * res;
      const Vec2f base = origin + t * u;
      if (!grid.geometry().contains(base)) break;
      float predicted = 0.0f, slope = 0.0f, offset = 0.0f;
      if (track && fit.count >= 4 && fit.line(slope, offset)) predicted = offset + slope * t;
      float s = 0.0f;
      if (wallOffsetAt(grid, base, n, predicted, p.band_m, probe_m, s) &&
          std::fabs(s - predicted) <= p.max_step_offset_m) {
        fit.add(t, s);
        gap_m = 0.0f;
      } else {
        gap_m += res;
        if (gap_m > p.max_gap_m) break;
      }
    }
  }
  return fit;
}

}  // namespace

FaceRunStatus planFaceRun(const Grid& grid, const RiskMap& risk, const Viewpoint& vp,
                          const FaceRunParams& params, FaceRun& run) {
  run = FaceRun{};
  if (!isFinite(vp.position_ne) || !isFinite(vp.normal_ne) || !std::isfinite(vp.heading_rad) ||
      !grid.configured() || !risk.ready() || validate(params) != FaceRunParamsError::ok) {
    return FaceRunStatus::bad_input;
  }
  const GridGeometry& g = grid.geometry();
  const float res = g.resolution_m;
  // The run's frame: u along the face (the viewpoint's heading), n out of the wall toward the
  // vehicle (the viewpoint's normal, made square to u).
  const Vec2f u = headingVector(vp.heading_rad);
  Vec2f n = vp.normal_ne - vp.normal_ne.dot(u) * u;
  if (!(n.norm() > 0.5f)) return FaceRunStatus::no_face;  // normal far from square to the heading
  n.normalize();
  // The face: of the straight lines through the target cell within +-45 deg of the
  // viewpoint's heading, the one along which the wall runs furthest. A viewpoint near a corner
  // has a normal between the two faces' normals; the longer face wins, not the diagonal.
  const Vec2f wall0 = g.centreOf(vp.target);
  constexpr int kDirections = 9;  // each side, 5 deg apart: +-45 deg
  constexpr float kDirectionStepRad = degToRad(5.0f);
  Vec2f u_best = u, n_best = n;
  std::int32_t best_count = -1;
  for (int k = 0; k <= 2 * kDirections; ++k) {
    const int turn = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);  // 0, +1, -1, +2, -2, ...
    const float c = std::cos(static_cast<float>(turn) * kDirectionStepRad);
    const float sn = std::sin(static_cast<float>(turn) * kDirectionStepRad);
    const Vec2f uk = c * u + sn * n, nk = c * n - sn * u;  // u and n turned together
    const LineFit f = walkWall(grid, wall0, uk, nk, params, false);
    if (f.count > best_count) {
      best_count = f.count;
      u_best = uk;
      n_best = nk;
    }
  }
  const LineFit fit = walkWall(grid, wall0, u_best, n_best, params, true);
  float slope = 0.0f, offset = 0.0f;
  if (fit.count < 3 || !fit.line(slope, offset)) return FaceRunStatus::no_face;
  const Vec2f u0 = u_best, n0 = n_best;
  // Square corners: the faces that meet this one at its ends, fitted too, give its direction
  // as well (turned by 90 deg). Over a few cells a face's own fit is not known to 5 deg (a
  // partly mapped 10 m face fitted 4.7 deg off, a 2 m face 11.5 deg); the long, clean faces
  // beside it fix it. Each fit weighs as the inverse variance of its slope (its length and
  // spread, and how ragged its samples lie); a neighbour more than square_corner_max_rad off
  // square is no square corner and is not used. Off by default (MIS-29).
  const float probe_m = 0.5f * res;  // walkWall's step across the wall
  float weight = fit.slopeWeight(probe_m);  // 1 / variance of the slope
  if (params.square_corner_max_rad > 0.0f) {
    float weighted = slope * weight;
    for (int end = 0; end < 2; ++end) {
      const float t_end = end == 0 ? fit.t_min : fit.t_max;
      const Vec2f corner = wall0 + t_end * u0 + (offset + slope * t_end) * n0;
      // Along the neighbour into the structure (-n0), from a cell in from the corner (the corner
      // cell is both faces'); its outward normal points away from this face's end (-u0 at the
      // start, +u0 at the end).
      const Vec2f n_side = end == 0 ? Vec2f(-u0) : u0;
      const LineFit side = walkWall(grid, corner - res * n0, -n0, n_side, params, true, false);
      float side_slope = 0.0f, side_offset = 0.0f;
      if (side.count < 3 || !side.line(side_slope, side_offset)) continue;
      // The neighbour turned by side_slope (toward n_side) turns this face by -side_slope at the
      // start and +side_slope at the end (both toward n0 when positive).
      const float implied = end == 0 ? -side_slope : side_slope;
      if (!(std::fabs(implied - slope) <= std::tan(params.square_corner_max_rad))) continue;
      const float side_weight = side.slopeWeight(probe_m);
      weighted += implied * side_weight;
      weight += side_weight;
    }
    if (weight > 0.0f) {
      slope = weighted / weight;
      offset = fit.offsetFor(slope);
    }
  }
  // MIS-30: sd(slope) = 1 / sqrt(weight) <= tan(max sd), as weight * tan^2 >= 1 (no square
  // root, and a weight of zero, no line known, is uncertain).
  if (params.max_direction_sd_rad > 0.0f) {
    const float tan_sd = std::tan(params.max_direction_sd_rad);
    if (!(weight * tan_sd * tan_sd >= 1.0f)) return FaceRunStatus::direction_uncertain;
  }
  // The fitted wall: along u' from corner c0 to c1; n' outward.
  const Vec2f u_fit = (u0 + slope * n0).normalized();
  const Vec2f n_fit = (n0 - slope * u0).normalized();
  const Vec2f c0 = wall0 + fit.t_min * u0 + (offset + slope * fit.t_min) * n0;
  const Vec2f c1 = wall0 + fit.t_max * u0 + (offset + slope * fit.t_max) * n0;
  const float length_m = (c1 - c0).dot(u_fit);
  if (!(length_m >= params.min_face_m)) return FaceRunStatus::no_face;
  const Vec2f line0 = c0 + params.standoff_m * n_fit;  // tau = 0: abreast of the face's start
  auto linePoint = [&](float tau) { return Vec2f(line0 + tau * u_fit); };
  auto lineOk = [&](float tau) {
    const Vec2f p = linePoint(tau);
    return risk.stateValid(p) && risk.clearanceM(p) >= params.line_clearance_m;
  };

  // From the viewpoint's place on the line outward to each end, cut at the first point too close.
  const float tau_lo = -params.lead_m, tau_hi = length_m + params.lead_m;
  const float tau_vp = std::min(tau_hi, std::max(tau_lo, (vp.position_ne - line0).dot(u_fit)));
  if (!lineOk(tau_vp)) return FaceRunStatus::line_blocked;
  const std::int32_t max_line_steps = static_cast<std::int32_t>((tau_hi - tau_lo) / res) + 2;
  float tau_start = tau_vp, tau_end = tau_vp;
  for (std::int32_t k = 1; k <= max_line_steps && tau_start > tau_lo; ++k) {
    const float tau = std::max(tau_lo, tau_vp - static_cast<float>(k) * res);
    if (!lineOk(tau)) break;
    tau_start = tau;
  }
  for (std::int32_t k = 1; k <= max_line_steps && tau_end < tau_hi; ++k) {
    const float tau = std::min(tau_hi, tau_vp + static_cast<float>(k) * res);
    if (!lineOk(tau)) break;
    tau_end = tau;
  }
  if (tau_end - tau_start < params.min_line_m) return FaceRunStatus::line_blocked;
  run.line_start_ne = linePoint(tau_start);
  run.line_end_ne = linePoint(tau_end);
  if (!risk.motionValid(run.line_start_ne, run.line_end_ne)) return FaceRunStatus::line_blocked;

  // The turn before and after the line, out of camera range: on the exterior bisector of the
  // face's end corner (assumed square), pivot_distance_m from it, only where the line was not
  // cut (a cut line ends near another obstacle). Where that point is not clear of every obstacle
  // (a neighbouring structure across a gap), the line's own extension is tried, out to the same
  // distance: the first point of it that is. Otherwise the vehicle turns at the line's end.
  auto pivotOk = [&](const Vec2f& pivot, const Vec2f& line_end) {
    return g.contains(pivot) && risk.stateValid(pivot) &&
           risk.clearanceM(pivot) >= params.pivot_clearance_m && risk.motionValid(pivot, line_end);
  };
  auto choosePivot = [&](bool line_cut, const Vec2f& corner, const Vec2f& line_end,
                         const Vec2f& outward_along, Vec2f& pivot) {
    if (line_cut) return false;
    pivot = corner + params.pivot_distance_m * (n_fit + outward_along).normalized();
    if (pivotOk(pivot, line_end)) return true;
    const std::int32_t steps = static_cast<std::int32_t>(params.pivot_distance_m / res);
    for (std::int32_t k = 1; k <= steps; ++k) {
      pivot = line_end + (static_cast<float>(k) * res) * outward_along;
      if (!g.contains(pivot) || !risk.stateValid(pivot)) return false;
      if (risk.clearanceM(pivot) >= params.pivot_clearance_m) return risk.motionValid(pivot, line_end);
    }
    return false;
  };
  run.entry_ne = run.line_start_ne;
  run.exit_ne = run.line_end_ne;
  run.cut_start = tau_start > tau_lo;
  Vec2f pivot;
  if (choosePivot(tau_start > tau_lo, c0, run.line_start_ne, -u_fit, pivot)) {
    run.entry_ne = pivot;
    run.wide_entry = true;
  }
  if (choosePivot(tau_end < tau_hi, c1, run.line_end_ne, u_fit, pivot)) {
    run.exit_ne = pivot;
    run.wide_exit = true;
  }
  run.face_start_ne = linePoint(0.0f);
  run.face_end_ne = linePoint(length_m);
  run.heading_rad = headingOf(u_fit);
  run.face_length_m = length_m;
  run.wall_samples = fit.count;
  return FaceRunStatus::ok;
}

bool sameFaceLine(const Vec2f& a_start, const Vec2f& a_end, const Vec2f& b_start,
                  const Vec2f& b_end) {
  if (!isFinite(a_start) || !isFinite(a_end) || !isFinite(b_start) || !isFinite(b_end)) {
    return false;
  }
  const Vec2f a = a_end - a_start;
  const Vec2f b = b_end - b_start;
  const float a_len = a.norm();
  const float b_len = b.norm();
  constexpr float kMinLineM = 1.0e-3f;
  if (!(a_len >= kMinLineM) || !(b_len >= kMinLineM)) return false;
  const Vec2f a_dir = a / a_len;
  if (!(a_dir.dot(b / b_len) >= std::cos(kSameFaceAngleRad))) return false;
  const Vec2f mid = 0.5f * (b_start + b_end) - a_start;
  const float across_m = std::fabs(a_dir.x() * mid.y() - a_dir.y() * mid.x());
  if (!(across_m <= kSameFaceOffsetM)) return false;
  // b's extent along a, clipped to a's: the part of b flown beside a.
  const float t0 = (b_start - a_start).dot(a_dir);
  const float t1 = (b_end - a_start).dot(a_dir);
  const float beside_m = std::min(std::max(t0, t1), a_len) - std::max(std::min(t0, t1), 0.0f);
  return beside_m >= kSameFaceOverlap * std::fabs(t1 - t0);
}

const char* describe(LineCut c) {
  switch (c) {
    case LineCut::no_structure: return "no structure near the cut (box edge or outliers)";
    case LineCut::own_structure: return "cut by the run's own structure";
    case LineCut::neighbour: return "cut by another structure";
  }
  return "unknown";
}

LineCut classifyLineCut(const Grid& grid, const ObjectMap& objects, const Vec2f& refused_ne,
                        std::uint16_t own, float reach_m) {
  if (!grid.configured() || !isFinite(refused_ne) || !std::isfinite(reach_m) || !(reach_m > 0.0f)) {
    return LineCut::no_structure;
  }
  const GridGeometry& geo = grid.geometry();
  const CellCoord lo = geo.cellOf(refused_ne - Vec2f(reach_m, reach_m));
  const CellCoord hi = geo.cellOf(refused_ne + Vec2f(reach_m, reach_m));
  const std::int32_t n0 = std::max<std::int32_t>(0, lo.north);
  const std::int32_t e0 = std::max<std::int32_t>(0, lo.east);
  const std::int32_t n1 = std::min<std::int32_t>(geo.cells_north - 1, hi.north);
  const std::int32_t e1 = std::min<std::int32_t>(geo.cells_east - 1, hi.east);
  const auto& structures = objects.structures();
  float best_sq = INFINITY;
  std::uint16_t nearest = kNoStructure;
  // Bounded by the window, clamped to the box on both axes.
  for (std::int32_t n = n0; n <= n1; ++n) {
    for (std::int32_t e = e0; e <= e1; ++e) {
      const CellCoord c{n, e};
      if (!isObstacle(grid.cell(c).label)) continue;
      const std::uint16_t id = objects.structureOf(c);
      if (id == kNoStructure || id >= structures.size() || structures[id].ignored) continue;
      const float d_sq = (geo.centreOf(c) - refused_ne).squaredNorm();
      if (d_sq < best_sq) {
        best_sq = d_sq;
        nearest = id;
      }
    }
  }
  if (nearest == kNoStructure) return LineCut::no_structure;
  return (own != kNoStructure && own == nearest) ? LineCut::own_structure : LineCut::neighbour;
}

}  // namespace uvp
