// The ranking measures of `analyze risk-eval` (docs/risk-eval.md) on hand-built situations,
// every value computed by hand.
#include "sacrwb/experiment/risk_ranking.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sacrwb/core/error.h"
#include "sacrwb/sim/config.h"

namespace sacrwb::experiment {
namespace {

// Three candidates each. A: the riskiest collides, the lowest is safe. B: the lowest ties a
// colliding and a safe candidate. C: two collide, the lowest is safe.
std::vector<RankedSituation> three_situations() {
  return {{{0.9f, 0.1f, 0.5f}, {1, 0, 0}, 0},
          {{0.2f, 0.8f, 0.2f}, {1, 0, 0}, 1},
          {{0.3f, 0.6f, 0.9f}, {0, 1, 1}, 1}};
}

TEST(RiskRanking, SafeRankedLowerSplitsATieAtTheLowest) {
  // A 1, B half (one of the two tied is safe), C 1.
  EXPECT_NEAR(safe_ranked_lower(three_situations()), 2.5 / 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(safe_ranked_lower({})));
  EXPECT_THROW(safe_ranked_lower({{{0.1f}, {1, 0}, 0}}), Error);
}

TEST(RiskRanking, WithinSituationAucAveragesEachSituationsOwn) {
  // A: 0.9 above 0.1 and 0.5: 1. B: 0.2 below 0.8, tied with 0.2: 0.25. C: 0.6 and 0.9 above
  // 0.3: 1.
  EXPECT_NEAR(within_situation_auc(three_situations()), 2.25 / 3.0, 1e-12);
  // A situation with one kind only has no AUC of its own and is left out.
  auto s = three_situations();
  s.push_back({{0.5f, 0.4f}, {0, 0}, 0});
  EXPECT_NEAR(within_situation_auc(s), 2.25 / 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(within_situation_auc({{{0.5f, 0.4f}, {1, 1}, 0}})));
}

TEST(RiskRanking, PooledAucMixesTheSituations) {
  // Positives 0.9, 0.2, 0.6, 0.9 against negatives 0.1, 0.5, 0.8, 0.2, 0.3: 5 + 1.5 + 4 + 5
  // of 20 pairs.
  EXPECT_NEAR(pooled_auc(three_situations()), 15.5 / 20.0, 1e-12);
}

TEST(RiskRanking, ChanceBaselinesRankByTheActionsAlone) {
  const std::vector<float> candidates = {-1.0f, 0.0f, 1.0f};
  const std::vector<float> policy = {0.9f, -0.2f, 0.1f};
  const auto s = three_situations();
  auto by = [&](ChanceRule rule) { return scored_by(rule, s, candidates, policy); };
  // A pick at random: the mean safe share (2/3, 2/3, 1/3); every pair tied.
  EXPECT_NEAR(safe_ranked_lower(by(ChanceRule::kRandom)), 5.0 / 9.0, 1e-12);
  EXPECT_NEAR(within_situation_auc(by(ChanceRule::kRandom)), 0.5, 1e-12);
  // The hardest brake: only C's is safe; A's and B's colliding brake ranks lowest (AUC 0).
  EXPECT_NEAR(safe_ranked_lower(by(ChanceRule::kStrongestBrake)), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(within_situation_auc(by(ChanceRule::kStrongestBrake)), 1.0 / 3.0, 1e-12);
  // The middle candidate: safe in A and B; AUC 0.75, 0.75, 0.25 (|a| ties -1 and 1).
  EXPECT_NEAR(safe_ranked_lower(by(ChanceRule::kMiddle)), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(within_situation_auc(by(ChanceRule::kMiddle)), 1.75 / 3.0, 1e-12);
  // Nearest the policy: A's 1 (safe), B's 0 (safe), C's 0 (collides); AUC 1, 0.5, 0.
  EXPECT_NEAR(safe_ranked_lower(by(ChanceRule::kNearestPolicy)), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(within_situation_auc(by(ChanceRule::kNearestPolicy)), 0.5, 1e-12);
  EXPECT_EQ(chance_rules().size(), 4u);
  EXPECT_EQ(chance_rule_name(ChanceRule::kNearestPolicy), "nearest_policy_action");
  EXPECT_THROW(scored_by(ChanceRule::kMiddle, s, candidates, {0.0f}), Error);
}

TEST(RiskRanking, BootstrapDrawsWholeEpisodes) {
  // Episode 0 ranks its one situation right, episode 1 wrong: draws give 0, 1/2 or 1 with
  // chances 1/4, 1/2, 1/4, so the 2.5th and 97.5th percentiles are 0 and 1.
  const std::vector<RankedSituation> s = {{{0.1f, 0.9f}, {0, 1}, 0}, {{0.9f, 0.1f}, {0, 1}, 1}};
  const Interval ci = bootstrap_episodes(s, 2, 2000, 5, safe_ranked_lower);
  EXPECT_EQ(ci.lo, 0.0);
  EXPECT_EQ(ci.hi, 1.0);
  // The same seed, the same interval; a measure the same in every draw, a point.
  const Interval again = bootstrap_episodes(s, 2, 2000, 5, safe_ranked_lower);
  EXPECT_EQ(again.lo, ci.lo);
  EXPECT_EQ(again.hi, ci.hi);
  const Interval point = bootstrap_episodes(three_situations(), 2, 200, 5, [](const auto& d) {
    return static_cast<double>(d.empty() ? 0 : 1);
  });
  EXPECT_EQ(point.lo, 1.0);
  EXPECT_EQ(point.hi, 1.0);
  // A situation of episode 1 enters with both of its episode's: within AUC of B and C.
  const Interval only_b_and_c = bootstrap_episodes({three_situations()[1], three_situations()[2]},
                                                   2, 500, 7, within_situation_auc);
  EXPECT_NEAR(only_b_and_c.lo, 1.25 / 2.0, 1e-12);
  EXPECT_NEAR(only_b_and_c.hi, 1.25 / 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(bootstrap_episodes(s, 2, 0, 5, safe_ranked_lower).lo));
  EXPECT_THROW(bootstrap_episodes(s, 1, 10, 5, safe_ranked_lower), Error);
}

// Ego and foe 10 m before the zone they share at 10 m/s: at a constant speed both fronts enter
// at 1 s, so they overlap by the shorter interval's 0.1 s per metre. Braking at 3 m/s^2 for
// 1 s leaves 1.5 m at 7 m/s.
TEST(RiskRanking, KinematicScoreIsMinusTheLeastTimeSeparationInASharedZone) {
  const sim::Layout layout(sim::LayoutConfig{});
  const sim::ConflictZone z = layout.zones(0).front();
  const double ego_len = z.end_m - z.begin_m, foe_len = z.other_end_m - z.other_begin_m;
  std::vector<sim::Vehicle> vs(3);
  vs[0].movement = 0;
  vs[0].d_m = z.begin_m - 10.0;
  vs[0].speed_mps = 10.0;
  vs[1].movement = z.other;
  vs[1].d_m = z.other_begin_m - 10.0;
  vs[1].speed_mps = 10.0;
  vs[2].movement = 0;  // the ego's own movement: no zone with it
  vs[2].d_m = vs[0].d_m - 8.0;
  vs[2].speed_mps = 10.0;
  const std::vector<float> s =
      kinematic_scores({&layout, sim::ObservedVehicles(vs), 0}, {-3.0, 0.0}, 10.0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[1], std::min(ego_len, foe_len) / 10.0, 1e-5);
  EXPECT_NEAR(s[0], -std::max(-(1.5 + ego_len) / 7.0, 1.5 / 7.0 - foe_len / 10.0), 1e-5);
  EXPECT_LT(s[0], s[1]);
  // A foe that has left the zone, or one standing still, never meets the ego.
  vs[1].d_m = z.other_end_m + 1.0;
  EXPECT_FLOAT_EQ(kinematic_scores({&layout, sim::ObservedVehicles(vs), 0}, {0.0}, 10.0).front(),
                  -20.0f);
  vs[1].d_m = z.other_begin_m - 10.0;
  vs[1].speed_mps = 0.0;
  EXPECT_FLOAT_EQ(kinematic_scores({&layout, sim::ObservedVehicles(vs), 0}, {0.0}, 10.0).front(),
                  -20.0f);
}

}  // namespace
}  // namespace sacrwb::experiment
