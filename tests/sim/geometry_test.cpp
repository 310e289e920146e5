#include "sacrwb/sim/geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "sacrwb/core/units.h"
#include "sacrwb/sim/layout.h"

namespace sacrwb::sim {
namespace {

using units::kPi;

std::set<std::pair<std::string, std::string>> free_pairs(const Layout& layout) {
  std::set<std::pair<std::string, std::string>> out;
  for (auto [a, b] : layout.conflict_free_controlled_pairs()) {
    std::string x = movement_name(a), y = movement_name(b);
    if (y < x) std::swap(x, y);
    out.insert({x, y});
  }
  return out;
}

std::set<std::pair<std::string, std::string>> named(
    std::initializer_list<std::pair<const char*, const char*>> pairs) {
  std::set<std::pair<std::string, std::string>> out;
  for (auto [a, b] : pairs) {
    std::string x = a, y = b;
    if (y < x) std::swap(x, y);
    out.insert({x, y});
  }
  return out;
}

TEST(Obb, OverlapCases) {
  const Obb a{{0, 0}, {1, 0}, 2.5, 1.0};
  EXPECT_TRUE(overlaps(a, Obb{{4.9, 0}, {1, 0}, 2.5, 1.0}));
  EXPECT_FALSE(overlaps(a, Obb{{5.1, 0}, {1, 0}, 2.5, 1.0}));
  EXPECT_FALSE(overlaps(a, Obb{{0, 2.1}, {1, 0}, 2.5, 1.0}));
  // Perpendicular rectangle crossing the end of a.
  EXPECT_TRUE(overlaps(a, Obb{{3.0, 0}, {0, 1}, 2.5, 1.0}));
  EXPECT_FALSE(overlaps(a, Obb{{3.6, 0}, {0, 1}, 2.5, 1.0}));
  // Rotated 45 degrees: corner-to-corner separation that bounding circles would miss.
  const double r = std::sqrt(0.5);
  EXPECT_FALSE(overlaps(Obb{{0, 0}, {1, 0}, 1.0, 1.0}, Obb{{2.5, 0}, {r, r}, 1.0, 0.1}));
  EXPECT_TRUE(overlaps(Obb{{0, 0}, {1, 0}, 1.0, 1.0}, Obb{{1.5, 0}, {r, r}, 1.0, 0.1}));
}

TEST(Polyline, ArcPoseAndLength) {
  const Polyline arc = Polyline::arc({0, 0}, 10.0, 0.0, kPi / 2, 0.1);
  EXPECT_NEAR(arc.length(), 10.0 * kPi / 2, 1e-9);
  const Pose mid = arc.pose(arc.length() / 2);
  EXPECT_NEAR(mid.p.x, 10.0 * std::cos(kPi / 4), 1e-3);
  EXPECT_NEAR(mid.p.y, 10.0 * std::sin(kPi / 4), 1e-3);
  EXPECT_NEAR(mid.heading_rad(), kPi / 4 + kPi / 2, 1e-3);
}

TEST(Layout, DedicatedPathLengths) {
  const Layout layout(LayoutConfig{});
  const double h = 3 * 3.5 + 4.0;  // box half size: three lanes plus the setback
  EXPECT_DOUBLE_EQ(layout.box_half_size_m(), h);
  for (int a = 0; a < kNumApproaches; ++a) {
    const auto ap = static_cast<Approach>(a);
    EXPECT_NEAR(layout.route(movement_id(ap, Turn::kStraight)).box_length_m, 2 * h, 1e-9);
    EXPECT_NEAR(layout.route(movement_id(ap, Turn::kLeft)).box_length_m, kPi / 2 * (h + 1.75),
                1e-9);
    // Right-turn radius = setback + half a lane.
    EXPECT_NEAR(layout.route(movement_id(ap, Turn::kRight)).box_length_m, kPi / 2 * (4.0 + 1.75),
                1e-9);
  }
}

TEST(Layout, RoutesAreContinuousAndRightHanded) {
  const Layout layout(LayoutConfig{});
  for (MovementId m = 0; m < kNumMovements; ++m) {
    const Route& r = layout.route(m);
    // Continuity at both ends of the box path.
    const Pose a = layout.pose(m, r.box_entry_m - 1e-6), b = layout.pose(m, r.box_entry_m + 1e-6);
    EXPECT_LT((a.p - b.p).norm(), 1e-3) << movement_name(m);
    const Pose c = layout.pose(m, r.exit_start_m - 1e-6), d = layout.pose(m, r.exit_start_m + 1e-6);
    EXPECT_LT((c.p - d.p).norm(), 1e-3) << movement_name(m);
    EXPECT_NEAR(c.dir.dot(d.dir), 1.0, 1e-3) << movement_name(m);
    // Right-hand traffic: the stop-line point lies to the right of the travel direction.
    const Vec2 p = r.stop_line_point, u = r.approach_dir;
    EXPECT_LT(u.x * p.y - u.y * p.x, 0.0) << movement_name(m);
  }
  // The south approach heads north.
  const Route& s = layout.route(movement_id(Approach::kSouth, Turn::kStraight));
  EXPECT_NEAR(s.approach_dir.y, 1.0, 1e-9);
  EXPECT_GT(s.stop_line_point.x, 0.0);
}

TEST(Layout, DedicatedConflictFreePairsAreTheTwelve) {
  const Layout layout(LayoutConfig{});
  const auto expected = named({// the reference code's 8
                               {"N-GS", "N-GL"},
                               {"E-GS", "E-GL"},
                               {"S-GS", "S-GL"},
                               {"W-GS", "W-GL"},
                               {"N-GS", "S-GS"},
                               {"E-GS", "W-GS"},
                               {"N-GL", "S-GL"},
                               {"E-GL", "W-GL"},
                               // same exit road, different lanes
                               {"S-GS", "W-GL"},
                               {"W-GS", "N-GL"},
                               {"N-GS", "E-GL"},
                               {"E-GS", "S-GL"}});
  EXPECT_EQ(free_pairs(layout), expected);
}

TEST(Layout, PaperConflictSetIsTheReferenceEight) {
  LayoutConfig cfg;
  cfg.conflict_set = ConflictSet::kPaper;
  const Layout layout(cfg);
  const auto expected = named({{"N-GS", "N-GL"},
                               {"E-GS", "E-GL"},
                               {"S-GS", "S-GL"},
                               {"W-GS", "W-GL"},
                               {"N-GS", "S-GS"},
                               {"E-GS", "W-GS"},
                               {"N-GL", "S-GL"},
                               {"E-GL", "W-GL"}});
  EXPECT_EQ(free_pairs(layout), expected);
  // The added pairs get a zone near the shared exit road.
  const ConflictZone* z = layout.zone(movement_id(Approach::kSouth, Turn::kStraight),
                                      movement_id(Approach::kWest, Turn::kLeft));
  ASSERT_NE(z, nullptr);
  EXPECT_GT(z->begin_m, 10.0);
}

TEST(Layout, SharedLayout) {
  LayoutConfig cfg;
  cfg.layout = LaneLayout::kShared;
  const Layout layout(cfg);
  EXPECT_EQ(layout.lanes_per_road(), 2);
  EXPECT_EQ(layout.controlled_approach_links().size(), 4u);
  // Same-lane pairs are siblings (car-following), the same-exit pairs now merge into one lane
  // and conflict; opposite straights and opposite lefts still pass each other.
  const auto expected = named({{"N-GS", "N-GL"},
                               {"E-GS", "E-GL"},
                               {"S-GS", "S-GL"},
                               {"W-GS", "W-GL"},
                               {"N-GS", "S-GS"},
                               {"E-GS", "W-GS"},
                               {"N-GL", "S-GL"},
                               {"E-GL", "W-GL"}});
  EXPECT_EQ(free_pairs(layout), expected);
  const MovementId sgs = movement_id(Approach::kSouth, Turn::kStraight);
  const MovementId sgl = movement_id(Approach::kSouth, Turn::kLeft);
  EXPECT_TRUE(layout.siblings(sgs, sgl));
  EXPECT_GT(layout.sibling_end_m(sgl, sgs), 0.0);
  EXPECT_NEAR(layout.route(sgs).box_length_m, 2 * (2 * 3.5 + 4.0), 1e-9);
}

TEST(Layout, RightTurnsConflictWithNothing) {
  for (const LaneLayout kind : {LaneLayout::kDedicated, LaneLayout::kShared}) {
    LayoutConfig cfg;
    cfg.layout = kind;
    const Layout layout(cfg);
    for (int a = 0; a < kNumApproaches; ++a)
      EXPECT_TRUE(layout.zones(movement_id(static_cast<Approach>(a), Turn::kRight)).empty())
          << to_string(kind);
  }
}

TEST(Layout, ZonesAreSymmetricAndInsideTheBox) {
  const Layout layout(LayoutConfig{});
  for (MovementId a = 0; a < kNumMovements; ++a)
    for (const ConflictZone& z : layout.zones(a)) {
      const ConflictZone* back = layout.zone(z.other, a);
      ASSERT_NE(back, nullptr);
      EXPECT_DOUBLE_EQ(back->begin_m, z.other_begin_m);
      EXPECT_DOUBLE_EQ(back->other_end_m, z.end_m);
      EXPECT_GE(z.begin_m, 0.0);
      EXPECT_LT(z.begin_m, z.end_m);
      EXPECT_LE(z.end_m, layout.route(a).box_length_m + layout.vehicle_length_m() + 0.2);
    }
}

TEST(Layout, MovementNames) {
  EXPECT_EQ(movement_name(movement_id(Approach::kSouth, Turn::kStraight)), "S-GS");
  EXPECT_EQ(parse_movement("w_gl"), movement_id(Approach::kWest, Turn::kLeft));
  EXPECT_EQ(parse_movement("X-GS"), -1);
}

}  // namespace
}  // namespace sacrwb::sim
