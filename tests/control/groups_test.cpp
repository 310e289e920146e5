#include "sacrwb/control/groups.h"

#include <gtest/gtest.h>

#include <bitset>

#include "sacrwb/core/error.h"

namespace sacrwb::control {
namespace {

using sim::Approach;
using sim::Turn;

sim::Layout layout_of(sim::LaneLayout lanes) {
  sim::LayoutConfig cfg;
  cfg.layout = lanes;
  return sim::Layout(cfg);
}

// Every group is conflict-free and maximal, and none repeats; larger groups come first.
void expect_groups_of(const sim::Layout& layout, const std::vector<MovementSet>& groups) {
  ASSERT_FALSE(groups.empty());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const MovementSet s = groups[g];
    for (int a = 0; a < sim::kNumControlledMovements; ++a) {
      if (!contains(s, a)) {
        bool joins = true;
        for (int b = 0; b < sim::kNumControlledMovements; ++b)
          if (contains(s, b) && layout.conflicts(a, b)) joins = false;
        EXPECT_FALSE(joins) << sim::movement_name(a) << " could join group " << g;
        continue;
      }
      for (int b = 0; b < sim::kNumControlledMovements; ++b) {
        if (a == b || !contains(s, b)) continue;
        EXPECT_FALSE(layout.conflicts(a, b))
            << sim::movement_name(a) << " and " << sim::movement_name(b) << " in group " << g;
      }
    }
    for (std::size_t h = g + 1; h < groups.size(); ++h) {
      EXPECT_NE(s, groups[h]);
      EXPECT_GE(std::bitset<32>(s).count(), std::bitset<32>(groups[h]).count());
    }
  }
}

TEST(CompatibleGroups, AreConflictFreeAndMaximalOnBothLayouts) {
  for (const sim::LaneLayout lanes : {sim::LaneLayout::kDedicated, sim::LaneLayout::kShared}) {
    const sim::Layout layout = layout_of(lanes);
    const auto groups = compatible_groups(layout, 64);
    // Below the cap: every maximal group is there to be checked; and some movements do go
    // together on either layout.
    EXPECT_LT(groups.size(), 64u);
    EXPECT_GE(std::bitset<32>(groups.front()).count(), 2u);
    expect_groups_of(layout, groups);
  }
}

// Opposing straights cross no path of each other, nor do opposing lefts on the dedicated layout.
TEST(CompatibleGroups, OpposingStraightsGoTogether) {
  const sim::Layout layout = layout_of(sim::LaneLayout::kDedicated);
  const auto groups = compatible_groups(layout, 64);
  const sim::MovementId ns = sim::movement_id(Approach::kNorth, Turn::kStraight);
  const sim::MovementId ss = sim::movement_id(Approach::kSouth, Turn::kStraight);
  const sim::MovementId es = sim::movement_id(Approach::kEast, Turn::kStraight);
  bool together = false, crossing = false;
  for (const MovementSet s : groups) {
    together = together || (contains(s, ns) && contains(s, ss));
    crossing = crossing || (contains(s, ns) && contains(s, es));
  }
  EXPECT_TRUE(together);
  EXPECT_FALSE(crossing);
}

TEST(CompatibleGroups, KeepsToTheCapAndRejectsABadOne) {
  const sim::Layout layout = layout_of(sim::LaneLayout::kDedicated);
  const auto all = compatible_groups(layout, 64);
  ASSERT_GT(all.size(), 2u);
  const auto two = compatible_groups(layout, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], all[0]);
  EXPECT_EQ(two[1], all[1]);
  EXPECT_THROW(compatible_groups(layout, 0), Error);
}

}  // namespace
}  // namespace sacrwb::control
