#include "sacrwb/sim/layout.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>

#include "sacrwb/core/units.h"

namespace sacrwb::sim {
namespace {

using units::kPi;

constexpr double kPathSpacing_m = 0.1;  // polyline sampling of paths through the box
constexpr double kZoneStep_m = 0.1;     // sampling of front positions when finding zones

Approach next_clockwise(Approach a, int k) {
  return static_cast<Approach>((static_cast<int>(a) + k) % kNumApproaches);
}

// Heading of travel of vehicles coming from an approach: from the west they head east (0).
double travel_heading(Approach a) { return -kPi / 2 - (kPi / 2) * static_cast<int>(a); }

}  // namespace

Movement movement_of(MovementId m) {
  if (m >= kNumControlledMovements) return {static_cast<Approach>(m - 8), Turn::kRight};
  return {static_cast<Approach>(m / 2), m % 2 ? Turn::kLeft : Turn::kStraight};
}

char approach_letter(Approach a) { return "NESW"[static_cast<int>(a)]; }

std::string movement_name(MovementId m) {
  const Movement mv = movement_of(m);
  static const char* kTurn[] = {"GS", "GL", "GR"};
  return std::string(1, approach_letter(mv.approach)) + "-" + kTurn[static_cast<int>(mv.turn)];
}

MovementId parse_movement(const std::string& name) {
  std::string n;
  for (char c : name) n += c == '_' ? '-' : static_cast<char>(std::toupper(c));
  for (int m = 0; m < kNumMovements; ++m)
    if (movement_name(m) == n) return m;
  return -1;
}

RoadLengths RoadLengths::uniform(const LayoutConfig& cfg) {
  RoadLengths r;
  r.approach_m.fill(cfg.approach_length_m);
  r.exit_m.fill(cfg.exit_length_m);
  return r;
}

Layout::Layout(const LayoutConfig& cfg) : cfg_(cfg), roads_(RoadLengths::uniform(cfg)) {
  shared_ = cfg.layout == LaneLayout::kShared;
  lanes_per_road_ = shared_ ? 2 : 3;
  half_ = lanes_per_road_ * cfg.lane_width_m + cfg.stop_line_setback_m;
  build_routes();
  build_zones();
}

Layout Layout::with_roads(const RoadLengths& roads) const {
  // Conflict zones are in box coordinates and the box does not change: only routes and links.
  Layout out = *this;
  out.roads_ = roads;
  out.links_.clear();
  out.controlled_links_.clear();
  out.build_routes();
  return out;
}

void Layout::build_routes() {
  const int nl = lanes_per_road_;
  // Link ids: approach lanes, then one box path per movement, then exit lanes.
  for (int a = 0; a < kNumApproaches; ++a)
    for (int l = 0; l < nl; ++l)
      links_.push_back({LinkKind::kApproach, static_cast<Approach>(a), l, roads_.approach_m[a]});
  const int box0 = static_cast<int>(links_.size());
  for (int m = 0; m < kNumMovements; ++m)
    links_.push_back({LinkKind::kBox, movement_of(m).approach, 0, 0.0});
  const int exit0 = exit0_ = static_cast<int>(links_.size());
  for (int a = 0; a < kNumApproaches; ++a)
    for (int l = 0; l < nl; ++l)
      links_.push_back({LinkKind::kExit, static_cast<Approach>(a), l, roads_.exit_m[a]});

  const double w = cfg_.lane_width_m;
  auto offset = [w](int lane) { return (lane + 0.5) * w; };
  for (int m = 0; m < kNumMovements; ++m) {
    const Movement mv = movement_of(m);
    int in_lane, out_lane, exit_road_k;
    switch (mv.turn) {
      case Turn::kLeft:
        in_lane = 0;
        out_lane = 0;
        exit_road_k = 1;
        break;
      case Turn::kStraight:
        in_lane = shared_ ? 0 : 1;
        out_lane = in_lane;
        exit_road_k = 2;
        break;
      default:
        in_lane = nl - 1;
        out_lane = nl - 1;
        exit_road_k = 3;
        break;
    }
    // Canonical frame: the vehicle comes from the west heading east (+x), right lanes at y < 0.
    const double oi = offset(in_lane), oo = offset(out_lane), h = half_;
    Polyline canon;
    Vec2 exit_dir;
    if (mv.turn == Turn::kStraight) {
      canon = Polyline::line({-h, -oi}, {h, -oo});
      exit_dir = {1, 0};
    } else if (mv.turn == Turn::kLeft) {
      canon = Polyline::arc({-h, h}, h + oi, -kPi / 2, kPi / 2, kPathSpacing_m);
      exit_dir = {0, 1};
    } else {
      canon = Polyline::arc({-h, -oi - (h - oi)}, h - oi, kPi / 2, -kPi / 2, kPathSpacing_m);
      exit_dir = {0, -1};
    }
    // Rotate the canonical path into the approach's frame.
    const double rot = travel_heading(mv.approach);
    std::vector<Vec2> pts;
    for (const Vec2& p : canon.points()) pts.push_back(rotate(p, rot));
    Route& r = routes_[m];
    if (mv.turn == Turn::kStraight) {
      r.path = Polyline::line(pts.front(), pts.back());
    } else {
      const Vec2 c = rotate(mv.turn == Turn::kLeft ? Vec2{-h, h} : Vec2{-h, -h}, rot);
      const double radius = mv.turn == Turn::kLeft ? h + oi : h - oi;
      const double start = std::atan2(pts.front().y - c.y, pts.front().x - c.x);
      r.path = Polyline::arc(c, radius, start, mv.turn == Turn::kLeft ? kPi / 2 : -kPi / 2,
                             kPathSpacing_m);
    }
    const int ai = static_cast<int>(mv.approach);
    const Approach exit_road = next_clockwise(mv.approach, exit_road_k);
    r.approach_link = ai * nl + in_lane;
    r.box_link = box0 + m;
    r.exit_link = exit0 + static_cast<int>(exit_road) * nl + out_lane;
    r.box_entry_m = roads_.approach_m[ai];
    r.box_length_m = r.path.length();
    r.exit_start_m = r.box_entry_m + r.box_length_m;
    r.end_m = r.exit_start_m + roads_.exit_m[static_cast<int>(exit_road)];
    r.approach_dir = rotate({1, 0}, rot);
    r.stop_line_point = r.path.start();
    r.exit_dir = rotate(exit_dir, rot);
    links_[r.box_link].length_m = r.box_length_m;
    if (mv.turn != Turn::kRight && std::find(controlled_links_.begin(), controlled_links_.end(),
                                             r.approach_link) == controlled_links_.end())
      controlled_links_.push_back(r.approach_link);
  }
  std::sort(controlled_links_.begin(), controlled_links_.end());
}

Pose Layout::pose(MovementId m, double pos) const {
  const Route& r = routes_[m];
  if (pos <= r.box_entry_m)
    return {r.stop_line_point + r.approach_dir * (pos - r.box_entry_m), r.approach_dir};
  if (pos >= r.exit_start_m)
    return {r.path.end() + r.exit_dir * (pos - r.exit_start_m), r.exit_dir};
  return r.path.pose(pos - r.box_entry_m);
}

Obb Layout::footprint(MovementId m, double pos, double length_m, double width_m) const {
  const Pose p = pose(m, pos - 0.5 * length_m);
  return {p.p, p.dir, 0.5 * length_m, 0.5 * width_m};
}

bool Layout::siblings(MovementId a, MovementId b) const {
  return a != b && routes_[a].approach_link == routes_[b].approach_link;
}

const ConflictZone* Layout::zone(MovementId m, MovementId other) const {
  for (const auto& z : zones_[m])
    if (z.other == other) return &z;
  return nullptr;
}

void Layout::build_zones() {
  const double len = cfg_.vehicle_length_m;
  // Front positions in box coordinates from the line until the rear has left the box.
  auto samples = [&](MovementId m, double inflate) {
    std::vector<Obb> out;
    const Route& r = routes_[m];
    for (double d = 0.0; d <= r.box_length_m + len + 1e-9; d += kZoneStep_m) {
      Obb o = footprint(m, r.box_entry_m + d, len, cfg_.vehicle_width_m);
      o.half_width += inflate;
      out.push_back(o);
    }
    return out;
  };
  struct Interval {
    double a0, a1, b0, b1;
  };
  auto find = [&](MovementId a, MovementId b, double inflate) -> std::optional<Interval> {
    const auto sa = samples(a, inflate), sb = samples(b, inflate);
    int ia0 = -1, ia1 = -1, ib0 = -1, ib1 = -1;
    for (int i = 0; i < static_cast<int>(sa.size()); ++i)
      for (int j = 0; j < static_cast<int>(sb.size()); ++j) {
        if (!overlaps(sa[i], sb[j])) continue;
        if (ia0 < 0 || i < ia0) ia0 = i;
        if (i > ia1) ia1 = i;
        if (ib0 < 0 || j < ib0) ib0 = j;
        if (j > ib1) ib1 = j;
      }
    if (ia0 < 0) return std::nullopt;
    // Widen by one sample on each side so the sampled interval covers the continuous one.
    auto lo = [](int i) { return std::max(0.0, (i - 1) * kZoneStep_m); };
    auto hi = [](int i) { return (i + 1) * kZoneStep_m; };
    return Interval{lo(ia0), hi(ia1), lo(ib0), hi(ib1)};
  };
  const bool paper = cfg_.conflict_set == ConflictSet::kPaper;
  for (MovementId a = 0; a < kNumMovements; ++a)
    for (MovementId b = a + 1; b < kNumMovements; ++b) {
      auto iv = find(a, b, 0.0);
      if (siblings(a, b)) {
        sibling_end_[a][b] = iv ? iv->a1 : 0.0;
        sibling_end_[b][a] = iv ? iv->b1 : 0.0;
        continue;
      }
      // The reference code also treats movements that end on the same exit road as
      // conflicting; their zone is where footprints widened by half a lane meet.
      if (!iv && paper && a < kNumControlledMovements && b < kNumControlledMovements &&
          links_[routes_[a].exit_link].road == links_[routes_[b].exit_link].road)
        iv = find(a, b, 0.5 * cfg_.lane_width_m);
      if (!iv) continue;
      zones_[a].push_back({b, iv->a0, iv->a1, iv->b0, iv->b1});
      zones_[b].push_back({a, iv->b0, iv->b1, iv->a0, iv->a1});
    }
}

std::vector<std::pair<MovementId, MovementId>> Layout::conflict_free_controlled_pairs() const {
  std::vector<std::pair<MovementId, MovementId>> out;
  for (MovementId a = 0; a < kNumControlledMovements; ++a)
    for (MovementId b = a + 1; b < kNumControlledMovements; ++b)
      if (!conflicts(a, b)) out.emplace_back(a, b);
  return out;
}

}  // namespace sacrwb::sim
