#include "host/sim/truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uvp::sim {

Polygon::Polygon(std::vector<V2> vertices) : v_(std::move(vertices)) {
  if (v_.empty()) return;
  bbox_.lo = bbox_.hi = v_[0];
  double a2 = 0.0;
  for (std::size_t i = 0; i < v_.size(); ++i) {
    bbox_.lo = bbox_.lo.cwiseMin(v_[i]);
    bbox_.hi = bbox_.hi.cwiseMax(v_[i]);
    a2 += cross2(v_[i], vertexAfter(i));
  }
  signed_area_ = 0.5 * a2;
}

V2 Polygon::outwardNormal(std::size_t i) const {
  const V2 d = (vertexAfter(i) - v_[i]).normalized();
  // Positive signed area: the interior lies to the +90 degree side (x->y) of each edge,
  // so outward is the -90 degree rotation (d.y, -d.x).
  const V2 right(d.y(), -d.x());
  return signed_area_ > 0 ? right : V2(-right);
}

bool Polygon::contains(const V2& p) const {
  if (!bbox_.contains(p)) return false;
  bool in = false;
  for (std::size_t i = 0, j = v_.size() - 1; i < v_.size(); j = i++) {
    const V2& a = v_[i];
    const V2& b = v_[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) in = !in;
    }
  }
  return in;
}

double Polygon::distanceToOutline(const V2& p, V2* closest, std::size_t* edge) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v_.size(); ++i) {
    const V2& a = v_[i];
    const V2 ab = vertexAfter(i) - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    const V2 q = a + t * ab;
    const double d = (p - q).norm();
    if (d < best) {
      best = d;
      if (closest) *closest = q;
      if (edge) *edge = i;
    }
  }
  return best;
}

double Polygon::signedDistance(const V2& p) const {
  const double d = distanceToOutline(p);
  return contains(p) ? -d : d;
}

namespace {
// Ray-box slab test: can the ray reach the box within max_t?
bool rayReachesBox(const Box2& b, const V2& o, const V2& d, double max_t) {
  double t0 = 0.0, t1 = max_t;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < b.lo[k] || o[k] > b.hi[k]) return false;
    } else {
      double ta = (b.lo[k] - o[k]) / d[k];
      double tb = (b.hi[k] - o[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
  }
  return true;
}

int orient(const V2& a, const V2& b, const V2& c) {
  const double v = cross2(b - a, c - a);
  const double eps = 1e-12 * std::max(1.0, (b - a).squaredNorm() + (c - a).squaredNorm());
  return v > eps ? 1 : (v < -eps ? -1 : 0);
}
bool onSegment(const V2& a, const V2& b, const V2& p) {
  return std::min(a.x(), b.x()) - 1e-12 <= p.x() && p.x() <= std::max(a.x(), b.x()) + 1e-12 &&
         std::min(a.y(), b.y()) - 1e-12 <= p.y() && p.y() <= std::max(a.y(), b.y()) + 1e-12;
}
}  // namespace

bool segmentsIntersect(const V2& a, const V2& b, const V2& c, const V2& d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && onSegment(a, b, c)) return true;
  if (o2 == 0 && onSegment(a, b, d)) return true;
  if (o3 == 0 && onSegment(c, d, a)) return true;
  if (o4 == 0 && onSegment(c, d, b)) return true;
  return false;
}

bool Polygon::raycast(const V2& o, const V2& d, double max_t, double& t_out,
                      std::size_t& edge_out) const {
  if (!rayReachesBox(bbox_, o, d, max_t)) return false;
  bool found = false;
  double best = max_t;
  for (std::size_t i = 0; i < v_.size(); ++i) {
    const V2& a = v_[i];
    const V2 e = vertexAfter(i) - a;
    const double den = cross2(d, e);
    if (std::abs(den) < 1e-15) continue;  // parallel: a grazing ray returns no echo
    const V2 ao = a - o;
    const double t = cross2(ao, e) / den;
    const double s = cross2(ao, d) / den;
    if (t > 1e-9 && t <= best && s >= 0.0 && s <= 1.0) {
      best = t;
      edge_out = i;
      found = true;
    }
  }
  if (found) t_out = best;
  return found;
}

bool Polygon::segmentCrosses(const V2& a, const V2& b) const {
  Box2 sb{a.cwiseMin(b), a.cwiseMax(b)};
  if (sb.hi.x() < bbox_.lo.x() || sb.lo.x() > bbox_.hi.x() || sb.hi.y() < bbox_.lo.y() ||
      sb.lo.y() > bbox_.hi.y()) {
    return false;
  }
  for (std::size_t i = 0; i < v_.size(); ++i) {
    if (segmentsIntersect(a, b, v_[i], vertexAfter(i))) return true;
  }
  return false;
}

bool isSimplePolygon(const std::vector<V2>& v, std::string& why) {
  const std::size_t n = v.size();
  if (n < 3) {
    why = "needs at least 3 vertices";
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i].x()) || !std::isfinite(v[i].y())) {
      why = "vertex " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if ((v[(i + 1) % n] - v[i]).norm() < 1e-9) {
      why = "vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) + " coincide";
      return false;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const V2& a = v[i];
    const V2& b = v[(i + 1) % n];
    for (std::size_t j = i + 1; j < n; ++j) {
      const V2& c = v[j];
      const V2& d = v[(j + 1) % n];
      const bool next = (j == i + 1), prev = (i == 0 && j == n - 1);
      if (next || prev) {
        // Neighbours share one vertex; they must not fold back onto each other.
        const V2& shared = next ? b : a;
        const V2& pa = next ? a : b;
        const V2& pd = next ? d : c;
        if (orient(pa, shared, pd) == 0 && (pa - shared).dot(pd - shared) > 0) {
          why = "edges " + std::to_string(i) + " and " + std::to_string(j) + " fold back";
          return false;
        }
        if (n == 3) continue;
        continue;
      }
      if (segmentsIntersect(a, b, c, d)) {
        why = "edges " + std::to_string(i) + " and " + std::to_string(j) + " intersect";
        return false;
      }
    }
  }
  Polygon p(v);
  if (p.area() < 1e-9) {
    why = "has zero area";
    return false;
  }
  return true;
}

bool polygonsOverlap(const Polygon& a, const Polygon& b) {
  const Box2& x = a.bbox();
  const Box2& y = b.bbox();
  if (x.hi.x() < y.lo.x() || y.hi.x() < x.lo.x() || x.hi.y() < y.lo.y() || y.hi.y() < x.lo.y()) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (b.segmentCrosses(a.vertex(i), a.vertexAfter(i))) return true;
  }
  return a.contains(b.vertex(0)) || b.contains(a.vertex(0));
}

RayHit Scene::raycast(const V2& origin, double bearing_rad, double max_range_m) const {
  RayHit hit;
  const V2 d = dirOf(bearing_rad);
  double best = max_range_m;
  for (std::size_t k = 0; k < polys_.size(); ++k) {
    double t = 0;
    std::size_t e = 0;
    if (polys_[k].raycast(origin, d, best, t, e)) {
      best = t;
      hit.hit = true;
      hit.range_m = t;
      hit.point = origin + t * d;
      hit.normal = polys_[k].outwardNormal(e);
      hit.structure = static_cast<int>(k);
    }
  }
  return hit;
}

RayHit Scene::raycastFan(const V2& origin, double bearing_rad, double beam_width_rad, int rays,
                         double max_range_m) const {
  if (rays <= 1 || beam_width_rad <= 0.0) return raycast(origin, bearing_rad, max_range_m);
  RayHit best;
  for (int i = 0; i < rays; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(rays - 1) - 0.5;
    const RayHit h = raycast(origin, bearing_rad + f * beam_width_rad,
                             best.hit ? best.range_m : max_range_m);
    if (h.hit && (!best.hit || h.range_m < best.range_m)) best = h;
  }
  return best;
}

bool Scene::lineOfSight(const V2& a, const V2& b) const {
  for (const auto& p : polys_) {
    if (p.segmentCrosses(a, b)) return false;
  }
  return true;
}

double Scene::signedDistance(const V2& p, int* structure, V2* closest) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < polys_.size(); ++k) {
    const Box2& b = polys_[k].bbox();
    // Lower bound of the distance to this polygon: distance to its box.
    const V2 q = p.cwiseMax(b.lo).cwiseMin(b.hi);
    if ((p - q).norm() > best) continue;
    V2 c;
    const double d = polys_[k].distanceToOutline(p, &c);
    const double s = polys_[k].contains(p) ? -d : d;
    if (s < best) {
      best = s;
      if (structure) *structure = static_cast<int>(k);
      if (closest) *closest = c;
    }
  }
  return best;
}

bool Scene::inside(const V2& p) const {
  for (const auto& poly : polys_) {
    if (poly.contains(p)) return true;
  }
  return false;
}

std::vector<OutlineSample> sampleOutline(const std::vector<Polygon>& polygons,
                                         const std::vector<bool>& scored, const Box2& area,
                                         double spacing_m) {
  std::vector<OutlineSample> out;
  for (std::size_t k = 0; k < polygons.size(); ++k) {
    if (k < scored.size() && !scored[k]) continue;
    const Polygon& p = polygons[k];
    for (std::size_t i = 0; i < p.size(); ++i) {
      const V2 a = p.vertex(i);
      const V2 ab = p.vertexAfter(i) - a;
      const double len = ab.norm();
      const int n = std::max(1, static_cast<int>(std::ceil(len / spacing_m - 1e-9)));
      const V2 nrm = p.outwardNormal(i);
      for (int s = 0; s < n; ++s) {
        const V2 q = a + ((s + 0.5) / n) * ab;
        if (!area.contains(q)) continue;
        out.push_back(OutlineSample{q, nrm, static_cast<int>(k)});
      }
    }
  }
  return out;
}

}  // namespace uvp::sim
