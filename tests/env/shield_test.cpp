#include "sacrwb/env/shield.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>

#include "sacrwb/core/error.h"
#include "sacrwb/core/units.h"
#include "sacrwb/env/outcome_credit.h"
#include "sacrwb/env/social_tail.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::env {
namespace {

using sim::Approach;
using sim::movement_id;
using sim::Turn;

constexpr double kAccMax_mps2 = 3.0;  // EnvConfig::reward.acc_max_mps2 (paper)
const sim::MovementId kSouthStraight = movement_id(Approach::kSouth, Turn::kStraight);
const sim::MovementId kWestStraight = movement_id(Approach::kWest, Turn::kStraight);

// ---- Risk rule ---------------------------------------------------------------------------

TEST(RiskRule, PolicyAtOrBelowThresholdIsKept) {
  const std::vector<double> acc{2.0, 0.0, -1.5, -3.0};
  EXPECT_EQ(choose_by_risk(acc, {0.3, 0.1, 0.0, 0.0}, 0, 0.5), 0);
  EXPECT_EQ(choose_by_risk(acc, {0.5, 0.1, 0.0, 0.0}, 0, 0.5), 0);  // P = tau is allowed
}

TEST(RiskRule, RiskyPolicyTakesStrongestSafeCandidate) {
  const std::vector<double> acc{2.0, 0.0, -1.5, -3.0};
  // 0 is unsafe too; -1.5 is the least braking the predictor accepts.
  EXPECT_EQ(choose_by_risk(acc, {0.9, 0.6, 0.2, 0.1}, 0, 0.5), 2);
  // The strongest safe acceleration wins even when a harder brake has lower risk.
  EXPECT_EQ(choose_by_risk(acc, {0.9, 0.4, 0.2, 0.0}, 0, 0.5), 1);
  // The rule looks at accelerations, not at candidate order.
  EXPECT_EQ(choose_by_risk({-3.0, 2.0, 1.0}, {0.1, 0.9, 0.3}, 1, 0.5), 2);
}

TEST(RiskRule, NoneSafeTakesLowestRiskAndLargerAccelerationOnTies) {
  EXPECT_EQ(choose_by_risk({2.0, 0.0, -1.5, -3.0}, {0.9, 0.8, 0.7, 0.75}, 0, 0.5), 2);
  EXPECT_EQ(choose_by_risk({2.0, -3.0, 0.0, -1.5}, {0.9, 0.7, 0.7, 0.8}, 0, 0.5), 2);
}

TEST(RiskRule, BadInputThrows) {
  EXPECT_THROW(choose_by_risk({1.0, 0.0}, {0.1}, 0, 0.5), Error);
  EXPECT_THROW(choose_by_risk({1.0, 0.0}, {0.1, 0.2}, 2, 0.5), Error);
}

TEST(RiskRule, CandidatesArePolicyFirstAndDeduplicated) {
  EXPECT_EQ(risk_candidates_mps2(2.0, kAccMax_mps2), (std::vector<double>{2.0, 0.0, -1.5, -3.0}));
  EXPECT_EQ(risk_candidates_mps2(-1.5, kAccMax_mps2), (std::vector<double>{-1.5, 0.0, -3.0}));
  EXPECT_EQ(risk_candidates_mps2(0.0, kAccMax_mps2), (std::vector<double>{0.0, -1.5, -3.0}));
}

// ---- Config ------------------------------------------------------------------------------

TEST(ShieldConfigTest, LoadsModesAndRejectsUnknownOnes) {
  ShieldConfig cfg;
  EXPECT_FALSE(cfg.uses_risk());
  EXPECT_FALSE(cfg.uses_kinematic());
  config::load_toml_string("mode = \"both\"\nrisk_threshold = 0.3\n", "shield.toml",
                           config::visitor_of(cfg));
  EXPECT_TRUE(cfg.uses_risk());
  EXPECT_TRUE(cfg.uses_kinematic());
  EXPECT_DOUBLE_EQ(cfg.risk_threshold, 0.3);

  ShieldConfig bad;
  EXPECT_THROW(
      config::load_toml_string("mode = \"sometimes\"\n", "shield.toml", config::visitor_of(bad)),
      ConfigError);
  EXPECT_THROW(
      config::load_toml_string("risk_threshold = 1.5\n", "shield.toml", config::visitor_of(bad)),
      ConfigError);
  EXPECT_THROW(config::parse_enum("shield.mode", "sometimes", kShieldModes), ConfigError);
  bad.margin_s = -1.0;  // set in code: caught at the API boundary
  EXPECT_THROW(bad.validate(), ConfigError);
}

// ---- Scenes ------------------------------------------------------------------------------

sim::ScenarioConfig empty_scenario() {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "none";
  return cfg;
}

// South and West straight at 8 m/s, placed so that at full throttle they reach the middle of
// their shared zone together. The zone lies at different depths on the two paths (S-GS meets
// W-GS about 8-15 m into the box, W-GS meets S-GS about 19-26 m in), so West starts closer.
void spawn_conflicting_pair(sim::World& world) {
  const sim::ConflictZone& z = *world.layout().zone(kSouthStraight, kWestStraight);
  const double west_ahead_m = 0.5 * (z.other_begin_m + z.other_end_m) - 0.5 * (z.begin_m + z.end_m);
  constexpr double kSouthStart_m = -28.0, kSpeed_mps = 8.0;
  world.spawn({kSouthStraight, kSouthStart_m, kSpeed_mps});
  world.spawn({kWestStraight, kSouthStart_m + west_ahead_m, kSpeed_mps});
}

// ---- Outcome credit ----------------------------------------------------------------------

TEST(OutcomeCredit, HeldUntilTheOutcomeAndPenalisedOnlyForCollisions) {
  OutcomeCredit credit(10.0);
  ASSERT_TRUE(credit.active());
  EXPECT_FALSE(OutcomeCredit(0.0).active());
  for (sim::VehicleId id : {4, 7, 9}) credit.hold({id, {1.0f}, {}, 0.5f, 2.0, true, false});
  EXPECT_EQ(credit.held(), 3u);
  // 7 collides, 4 leaves safely, 12 was never held (its last transition is not terminal).
  const auto released = credit.resolve({{7, true}, {4, false}, {12, true}});
  ASSERT_EQ(released.size(), 2u);
  EXPECT_EQ(released[0].id, 7);
  EXPECT_DOUBLE_EQ(released[0].reward, 2.0 - 10.0);
  EXPECT_TRUE(released[0].penalised);
  EXPECT_EQ(released[1].id, 4);
  EXPECT_DOUBLE_EQ(released[1].reward, 2.0);
  EXPECT_FALSE(released[1].penalised);
  // Episode end: 9's outcome is never known; it goes unchanged.
  const auto rest = credit.release_all();
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].id, 9);
  EXPECT_DOUBLE_EQ(rest[0].reward, 2.0);
  EXPECT_EQ(credit.held(), 0u);
  credit.hold({3, {}, {}, 0.0f, 0.0, true, false});
  EXPECT_THROW(credit.hold({3, {}, {}, 0.0f, 0.0, true, false}), Error);
}

// The red team's weight alone holds transitions too, and adds the weighted near miss after
// the line whatever the outcome.
TEST(OutcomeCredit, AddsTheWeightedNearMissOfTheOutcome) {
  OutcomeCredit credit(0.0, 2.0);
  ASSERT_TRUE(credit.active());
  for (sim::VehicleId id : {1, 2}) credit.hold({id, {1.0f}, {}, 0.5f, 0.25, true, false});
  const auto released = credit.resolve({{1, false, 0.5}, {2, true, 1.0}});
  ASSERT_EQ(released.size(), 2u);
  EXPECT_DOUBLE_EQ(released[0].reward, 0.25 + 2.0 * 0.5);
  EXPECT_DOUBLE_EQ(released[1].reward, 0.25 + 2.0 * 1.0);
  EXPECT_TRUE(released[1].penalised);  // a collision, with no penalty to subtract
}

// ---- Social tail -------------------------------------------------------------------------

// gamma 0.5, lambda_social 2, two steps: a transition of reward 1 held at intersection 1 adds
// 2 (0.5 s1 + 0.25 s2) and then 2 0.125 / 0.5 s2; one at intersection 0 sees only its own.
TEST(SocialTail, DiscountedSocialRewardsThenTheClosedForm) {
  SocialTail tail(2, 0.5, 2.0);
  ASSERT_TRUE(tail.active());
  EXPECT_FALSE(SocialTail(0, 0.5, 2.0).active());
  EXPECT_FALSE(SocialTail(2, 0.5, 0.0).active());
  EXPECT_THROW(SocialTail(2, 1.0, 1.0), Error);
  tail.hold(1, {5, {1.0f}, {}, 0.5f, 1.0, true, false});
  EXPECT_TRUE(tail.advance({-8.0, -1.0}).empty());
  tail.hold(0, {6, {2.0f}, {}, -0.5f, 0.0, true, false});
  const auto first = tail.advance({-4.0, -2.0});
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].id, 5);
  EXPECT_DOUBLE_EQ(first[0].reward, 1.0 + 2.0 * (0.5 * -1.0 + 0.25 * -2.0) + 2.0 * 0.25 * -2.0);
  EXPECT_TRUE(first[0].terminated);
  EXPECT_EQ(tail.held(), 1u);
  // The episode ends after one step of 6: the closed form from intersection 0's last value.
  const auto rest = tail.release_all({-3.0, -100.0});
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].id, 6);
  EXPECT_DOUBLE_EQ(rest[0].reward, 2.0 * 0.5 * -4.0 + 2.0 * 0.25 / 0.5 * -3.0);
  EXPECT_EQ(tail.held(), 0u);
}

// A constant r_social s: with or without the tail the terminal transition's return is the
// same as an agent that never left, s / (1 - gamma) from its last interval on.
TEST(SocialTail, AConstantSocialRewardGivesTheReturnOfAnAgentThatStays) {
  const double gamma = 0.9, s = -0.7;
  for (std::int64_t steps : {1, 3, 40}) {
    SocialTail tail(steps, gamma, 1.0);
    tail.hold(0, {1, {}, {}, 0.0f, s, true, false});
    std::vector<HeldTransition> out;
    for (int k = 0; k < 100 && out.empty(); ++k) out = tail.advance({s});
    ASSERT_EQ(out.size(), 1u) << steps;
    EXPECT_NEAR(out[0].reward, s / (1.0 - gamma), 1e-9) << steps;
  }
}

// Through the environment: the scripted pair enters at full throttle and collides in the box
// after both episodes ended at the line; a North straight vehicle (no conflict with either)
// crosses safely. The penalty lands on the last transition of each collider, on none of the
// safe vehicle's.
TEST(OutcomeCredit, LandsOnTheCollidersLastTransitionsThroughTheEnvironment) {
  EnvConfig ec;
  ec.episode_steps = 30;
  ec.reward.outcome_penalty = 10.0;
  const sim::MovementId north = movement_id(Approach::kNorth, Turn::kStraight);
  Environment env(ec, [&](std::uint64_t seed) {
    auto w = std::make_unique<sim::World>(empty_scenario(), seed);
    spawn_conflicting_pair(*w);
    w->spawn({north, -28.0, 8.0});
    return w;
  });
  env.reset(1);
  OutcomeCredit credit(ec.reward.outcome_penalty);
  std::map<sim::VehicleId, int> terminal, penalised, released;
  while (!env.done()) {
    const StepResult& r = env.step(std::vector<float>(env.num_agents(), 1.0f));
    for (const Transition& t : r.transitions) {
      if (!t.terminated) continue;
      ++terminal[t.id];
      credit.hold({t.id, {}, {}, t.action, t.parts.total(ec.reward), true, false});
    }
    for (const HeldTransition& h : credit.resolve(r.outcomes)) {
      ++released[h.id];
      penalised[h.id] += h.penalised;
    }
  }
  for (const HeldTransition& h : credit.release_all()) ++released[h.id];
  ASSERT_EQ(terminal.size(), 3u);  // each vehicle ends its episode once
  int collided = 0;
  for (const auto& [id, n] : terminal) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(released[id], 1) << id;  // every held transition reaches the replay once
    collided += penalised[id];
  }
  EXPECT_EQ(collided, 2);
  EXPECT_EQ(penalised[2], 0);  // the North vehicle (spawned third) left safely
}

}  // namespace
}  // namespace sacrwb::env
