// Ground-truth geometry of a world: polygons, ray casting, distances, outline samples.
//
// Only the simulator sees this. Frame: NED plane, points are Eigen::Vector2d (north_m, east_m),
// bearings clockwise from north, so the direction of bearing b is (cos b, sin b).
// All functions are pure; costs are O(edges) per query, with a bounding-box test per polygon
// so that a ray or a point far from a structure costs one box test.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace uvp::sim {

using V2 = Eigen::Vector2d;  // (north_m, east_m)

inline V2 dirOf(double bearing_rad) { return V2(std::cos(bearing_rad), std::sin(bearing_rad)); }
inline double cross2(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

struct Box2 {
  V2 lo{0, 0};
  V2 hi{0, 0};
  bool contains(const V2& p, double margin = 0.0) const {
    return p.x() >= lo.x() - margin && p.y() >= lo.y() - margin && p.x() <= hi.x() + margin &&
           p.y() <= hi.y() + margin;
  }
};

// A simple polygon (either winding). Built once; queries are const.
class Polygon {
 public:
  Polygon() = default;
  explicit Polygon(std::vector<V2> vertices);

  const std::vector<V2>& vertices() const { return v_; }
  std::size_t size() const { return v_.size(); }
  const V2& vertex(std::size_t i) const { return v_[i]; }
  const V2& vertexAfter(std::size_t i) const { return v_[(i + 1) % v_.size()]; }
  const Box2& bbox() const { return bbox_; }
  double signedArea() const { return signed_area_; }  // > 0 when the vertices turn toward east from north (x->y)
  double area() const { return std::abs(signed_area_); }
  // Unit outward normal of edge i (from vertex i to vertex i+1).
  V2 outwardNormal(std::size_t i) const;

  // Even-odd point test; points on the boundary may go either way.
  bool contains(const V2& p) const;
  // Distance from p to the outline. O(edges).
  double distanceToOutline(const V2& p, V2* closest = nullptr, std::size_t* edge = nullptr) const;
  // Distance to the outline, negative inside.
  double signedDistance(const V2& p) const;

  // Nearest crossing of the ray origin + t*dir (|dir| = 1), 0 < t <= max_t. False if none.
  bool raycast(const V2& origin, const V2& dir, double max_t, double& t, std::size_t& edge) const;
  // Does the open segment a-b cross or touch any edge?
  bool segmentCrosses(const V2& a, const V2& b) const;

 private:
  std::vector<V2> v_;
  Box2 bbox_;
  double signed_area_ = 0.0;
};

// Segment intersection test (touching counts).
bool segmentsIntersect(const V2& a, const V2& b, const V2& c, const V2& d);

// Simplicity check: at least 3 vertices, finite, no zero-length edge, no two edges crossing or
// touching except neighbours at their shared vertex, non-zero area. On failure `why` says what.
bool isSimplePolygon(const std::vector<V2>& vertices, std::string& why);
// Do two simple polygons overlap (edges cross or touch, or one contains the other)?
bool polygonsOverlap(const Polygon& a, const Polygon& b);

struct RayHit {
  bool hit = false;
  double range_m = 0.0;
  V2 point{0, 0};
  V2 normal{0, 0};     // outward normal of the edge hit
  int structure = -1;  // index into the polygon list
};

// A set of structures, with the queries the sensors and metrics need.
class Scene {
 public:
  Scene() = default;
  explicit Scene(std::vector<Polygon> polygons) : polys_(std::move(polygons)) {}

  const std::vector<Polygon>& polygons() const { return polys_; }

  // Nearest hit of one ray within max_range (polygons whose box the ray cannot reach are skipped).
  RayHit raycast(const V2& origin, double bearing_rad, double max_range_m) const;
  // Nearest hit of a fan of `rays` rays spread evenly over beam_width around bearing (one ray
  // when rays <= 1 or width is 0): a beam returns its nearest echo.
  RayHit raycastFan(const V2& origin, double bearing_rad, double beam_width_rad, int rays,
                    double max_range_m) const;
  // True when the segment a-b crosses no structure outline.
  bool lineOfSight(const V2& a, const V2& b) const;
  // Smallest signed distance from p to any structure (negative inside one); +inf without structures.
  double signedDistance(const V2& p, int* structure = nullptr, V2* closest = nullptr) const;
  // Ground-truth clearance of a vehicle circle: distance from its edge to the nearest structure,
  // negative when it overlaps one; +inf without structures.
  double clearance(const V2& centre, double radius_m) const { return signedDistance(centre) - radius_m; }
  // Is p inside any structure?
  bool inside(const V2& p) const;

 private:
  std::vector<Polygon> polys_;
};

// A point of the scored outline.
struct OutlineSample {
  V2 point{0, 0};
  V2 normal{0, 0};  // unit, outward
  int structure = -1;
};

// Samples the outline of every polygon in `scored` every `spacing_m` (at the centres of equal
// sub-segments of each edge, so no sample sits on a corner), keeping those inside `area`.
std::vector<OutlineSample> sampleOutline(const std::vector<Polygon>& polygons,
                                         const std::vector<bool>& scored, const Box2& area,
                                         double spacing_m);

}  // namespace uvp::sim
