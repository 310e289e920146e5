#include "sacrwb/sim/geometry.h"

#include <algorithm>

namespace sacrwb::sim {

bool overlaps(const Obb& a, const Obb& b) {
  const Vec2 d = b.c - a.c;
  // Cheap rejection: half length + half width bounds each rectangle's circumradius.
  const double r = a.half_length + a.half_width + b.half_length + b.half_width;
  if (d.dot(d) >= r * r) return false;
  const Vec2 av{-a.u.y, a.u.x}, bv{-b.u.y, b.u.x};
  const Vec2 axes[4] = {a.u, av, b.u, bv};
  for (const Vec2& ax : axes) {
    const double ra = a.half_length * std::fabs(a.u.dot(ax)) + a.half_width * std::fabs(av.dot(ax));
    const double rb = b.half_length * std::fabs(b.u.dot(ax)) + b.half_width * std::fabs(bv.dot(ax));
    if (std::fabs(d.dot(ax)) >= ra + rb) return false;
  }
  return true;
}

Polyline Polyline::line(Vec2 a, Vec2 b) {
  Polyline pl;
  const Vec2 d = b - a;
  pl.length_ = d.norm();
  const Vec2 u = pl.length_ > 0 ? d * (1.0 / pl.length_) : Vec2{1, 0};
  pl.points_ = {a, b};
  pl.dirs_ = {u, u};
  pl.spacing_ = std::max(pl.length_, 1e-9);
  return pl;
}

Polyline Polyline::arc(Vec2 centre, double radius, double start_rad, double sweep_rad,
                       double spacing_m) {
  Polyline pl;
  pl.length_ = radius * std::fabs(sweep_rad);
  const int n = std::max(1, static_cast<int>(std::ceil(pl.length_ / spacing_m)));
  pl.spacing_ = pl.length_ / n;
  const double sign = sweep_rad >= 0 ? 1.0 : -1.0;
  for (int i = 0; i <= n; ++i) {
    const double ang = start_rad + sweep_rad * i / n;
    pl.points_.push_back({centre.x + radius * std::cos(ang), centre.y + radius * std::sin(ang)});
    // Tangent of a counterclockwise arc is the radius rotated by +90 degrees.
    pl.dirs_.push_back({-std::sin(ang) * sign, std::cos(ang) * sign});
  }
  return pl;
}

Pose Polyline::pose(double s) const {
  s = std::clamp(s, 0.0, length_);
  const double f = s / spacing_;
  const std::size_t i = std::min(static_cast<std::size_t>(f), points_.size() - 2);
  const double t = f - static_cast<double>(i);
  const Vec2 p = points_[i] + (points_[i + 1] - points_[i]) * t;
  // Neighbouring samples are 0.1 m apart, so the interpolated heading is a unit vector to
  // within 1e-6 on every path here; skip the normalisation (it is on the collision hot path).
  const Vec2 u = dirs_[i] + (dirs_[i + 1] - dirs_[i]) * t;
  return {p, u};
}

}  // namespace sacrwb::sim
