// SIM-04: ground-truth geometry.
#include <catch2/catch.hpp>

#include "host/sim/rng.hpp"
#include "host/sim/truth.hpp"

using namespace uvp::sim;

namespace {
Polygon square(double n0, double e0, double n1, double e1, bool ccw = true) {
  std::vector<V2> v{{n0, e0}, {n1, e0}, {n1, e1}, {n0, e1}};
  if (!ccw) std::reverse(v.begin(), v.end());
  return Polygon(v);
}
// The harbour's L-shaped quay.
Polygon quay() { return Polygon({{30, -30}, {33, -30}, {33, 13}, {-20, 13}, {-20, 10}, {30, 10}}); }
}  // namespace

TEST_CASE("SIM-04 point in polygon and signed distance", "[sim][truth][SIM-04]") {
  const Polygon q = quay();
  CHECK(q.contains(V2(31, 0)));      // in the north wall
  CHECK(q.contains(V2(0, 11)));      // in the east wall
  CHECK_FALSE(q.contains(V2(0, 0))); // the water inside the corner
  CHECK_FALSE(q.contains(V2(40, 0)));
  CHECK(q.signedDistance(V2(0, 7)) == Approx(3.0));
  CHECK(q.signedDistance(V2(0, 11)) == Approx(-1.0));
  CHECK(q.signedDistance(V2(27, 7)) == Approx(3.0));  // 3 m from both inner faces
  CHECK(q.area() == Approx(3 * 43 + 50 * 3));
}

TEST_CASE("SIM-04 outward normals for either winding", "[sim][truth][SIM-04]") {
  for (bool ccw : {true, false}) {
    const Polygon p = square(0, 0, 4, 6, ccw);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const V2 mid = 0.5 * (p.vertex(i) + p.vertexAfter(i));
      const V2 n = p.outwardNormal(i);
      CHECK(n.norm() == Approx(1.0));
      CHECK_FALSE(p.contains(mid + 0.1 * n));
      CHECK(p.contains(mid - 0.1 * n));
    }
  }
}

TEST_CASE("SIM-04 ray casting returns the nearest hit", "[sim][truth][SIM-04]") {
  const Scene s({square(10, -5, 12, 5), square(20, -5, 22, 5)});
  RayHit h = s.raycast(V2(0, 0), 0.0, 30.0);  // straight north
  REQUIRE(h.hit);
  CHECK(h.range_m == Approx(10.0));
  CHECK(h.structure == 0);
  CHECK(h.normal.x() == Approx(-1.0));
  // Out of range.
  CHECK_FALSE(s.raycast(V2(0, 0), 0.0, 9.5).hit);
  // Looking south: nothing.
  CHECK_FALSE(s.raycast(V2(0, 0), M_PI, 30.0).hit);
  // At 45 degrees through the corner region: hit at 10 / cos(45deg) only if the east offset <= 5.
  h = s.raycast(V2(0, 0), std::atan2(4.0, 10.0), 30.0);
  REQUIRE(h.hit);
  CHECK(h.range_m == Approx(std::hypot(10.0, 4.0)));
}

TEST_CASE("SIM-04 bounding-box culling agrees with brute force", "[sim][truth][SIM-04]") {
  const std::vector<Polygon> polys{square(10, -5, 12, 5), quay(), square(-10, -20, -5, -15)};
  const Scene s(polys);
  Rng rng(7);
  for (int k = 0; k < 2000; ++k) {
    const V2 o(rng.uniform(-25, 30), rng.uniform(-35, 12));
    if (s.inside(o)) continue;
    const double b = rng.uniform(-M_PI, M_PI);
    const RayHit h = s.raycast(o, b, 20.0);
    // Brute force: march along the ray in 1 mm steps is too slow; intersect every edge directly.
    double best = 20.0;
    bool any = false;
    for (const auto& p : polys) {
      for (std::size_t i = 0; i < p.size(); ++i) {
        const V2 a = p.vertex(i), e = p.vertexAfter(i) - a, d = dirOf(b);
        const double den = cross2(d, e);
        if (std::abs(den) < 1e-15) continue;
        const double t = cross2(a - o, e) / den, u = cross2(a - o, d) / den;
        if (t > 1e-9 && t <= best && u >= 0 && u <= 1) {
          best = t;
          any = true;
        }
      }
    }
    REQUIRE(h.hit == any);
    if (any) REQUIRE(h.range_m == Approx(best));
  }
}

TEST_CASE("SIM-04 a beam fan sees what its centre ray misses", "[sim][truth][SIM-04]") {
  const Scene s({square(10, 0.2, 12, 5)});  // starts 0.2 m east of the centre ray
  CHECK_FALSE(s.raycast(V2(0, 0), 0.0, 30.0).hit);
  const RayHit h = s.raycastFan(V2(0, 0), 0.0, 4.0 * M_PI / 180.0, 5, 30.0);
  REQUIRE(h.hit);
  CHECK(h.range_m == Approx(10.0).epsilon(0.01));
  // Zero width = the centre ray.
  CHECK_FALSE(s.raycastFan(V2(0, 0), 0.0, 0.0, 5, 30.0).hit);
}

TEST_CASE("SIM-04 line of sight and distance to the scene", "[sim][truth][SIM-04]") {
  const Scene s({square(10, -5, 12, 5)});
  CHECK_FALSE(s.lineOfSight(V2(0, 0), V2(20, 0)));
  CHECK(s.lineOfSight(V2(0, 0), V2(9, 0)));
  CHECK(s.lineOfSight(V2(0, 6), V2(20, 6)));
  CHECK(s.signedDistance(V2(0, 0)) == Approx(10.0));
  CHECK(s.signedDistance(V2(11, 0)) == Approx(-1.0));
  CHECK(std::isinf(Scene().signedDistance(V2(0, 0))));
  CHECK(s.clearance(V2(0, 0), 0.8) == Approx(9.2));
  CHECK(s.clearance(V2(9.5, 0), 0.8) == Approx(-0.3));  // the circle overlaps the wall
}

TEST_CASE("SIM-04 outline samples: spacing, area clipping, normals", "[sim][truth][SIM-04]") {
  const std::vector<Polygon> polys{square(0, 0, 4, 6)};
  const Box2 area{V2(-10, -10), V2(10, 10)};
  auto s = sampleOutline(polys, {true}, area, 0.25);
  CHECK(s.size() == static_cast<std::size_t>(20 / 0.25));
  for (const auto& o : s) {
    CHECK_FALSE(polys[0].contains(o.point + 0.05 * o.normal));
    CHECK(polys[0].distanceToOutline(o.point) == Approx(0.0).margin(1e-9));
  }
  // Clipped: only the half with east < 3 lies inside this area.
  const Box2 half{V2(-10, -10), V2(10, 3)};
  s = sampleOutline(polys, {true}, half, 0.25);
  CHECK(s.size() == static_cast<std::size_t>((4 + 3 + 3) / 0.25));
  for (const auto& o : s) CHECK(o.point.y() <= 3.0);
  // Unscored structures are skipped.
  CHECK(sampleOutline(polys, {false}, area, 0.25).empty());
}

TEST_CASE("SIM-04 simplicity and overlap tests", "[sim][truth][SIM-04]") {
  std::string why;
  CHECK(isSimplePolygon({{0, 0}, {4, 0}, {4, 4}, {0, 4}}, why));
  CHECK(isSimplePolygon(quay().vertices(), why));
  CHECK_FALSE(isSimplePolygon({{0, 0}, {4, 4}, {4, 0}, {0, 4}}, why));
  CHECK_FALSE(isSimplePolygon({{0, 0}, {4, 0}, {8, 0}}, why));  // collinear: zero area
  CHECK_FALSE(isSimplePolygon({{0, 0}, {4, 0}, {2, 0}, {2, 3}}, why));  // folds back
  CHECK(polygonsOverlap(square(0, 0, 4, 4), square(2, 2, 6, 6)));
  CHECK(polygonsOverlap(square(0, 0, 8, 8), square(2, 2, 4, 4)));
  CHECK(polygonsOverlap(square(0, 0, 4, 4), square(4, 0, 8, 4)));  // touching counts
  CHECK_FALSE(polygonsOverlap(square(0, 0, 4, 4), square(5, 0, 8, 4)));
}
