// Planar geometry for the simulator: vectors, oriented rectangles (vehicle footprints) and
// their overlap test (separating axes), and uniformly sampled polylines with arc length.
// Units: metres and radians; x east, y north.
#pragma once

#include <cmath>
#include <vector>

namespace sacrwb::sim {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double k) const { return {x * k, y * k}; }
  double dot(Vec2 o) const { return x * o.x + y * o.y; }
  double norm() const { return std::sqrt(x * x + y * y); }
};

inline Vec2 rotate(Vec2 p, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * p.x - s * p.y, s * p.x + c * p.y};
}

// Position and unit heading (cos, sin) of a point on a path.
struct Pose {
  Vec2 p;
  Vec2 dir{1, 0};
  double heading_rad() const { return std::atan2(dir.y, dir.x); }
};

// An oriented rectangle: centre, unit axis along its length, half length and half width.
struct Obb {
  Vec2 c;
  Vec2 u{1, 0};
  double half_length = 0, half_width = 0;
  double radius() const { return std::sqrt(half_length * half_length + half_width * half_width); }
};

// True when the two rectangles overlap (touching counts as no overlap).
bool overlaps(const Obb& a, const Obb& b);

// A path sampled at uniform arc-length spacing, so a pose lookup is O(1).
class Polyline {
 public:
  Polyline() = default;
  // Straight segment from a to b.
  static Polyline line(Vec2 a, Vec2 b);
  // Circular arc: centre, radius, start angle and signed sweep (positive = counterclockwise).
  static Polyline arc(Vec2 centre, double radius, double start_rad, double sweep_rad,
                      double spacing_m);

  double length() const { return length_; }
  Pose pose(double s) const;  // s is clamped to [0, length]
  Vec2 start() const { return points_.front(); }
  Vec2 end() const { return points_.back(); }
  const std::vector<Vec2>& points() const { return points_; }

 private:
  std::vector<Vec2> points_;
  std::vector<Vec2> dirs_;  // heading at each point
  double spacing_ = 1.0;
  double length_ = 0.0;
};

}  // namespace sacrwb::sim
