#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "sacrwb/core/error.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/env/wang.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::env {
namespace {

using sim::Approach;
using sim::movement_id;
using sim::Turn;

class HoldAll final : public sim::CommandSource {
 public:
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i)
      sink.set(i, sim::Command::hold());
  }
};

sim::ScenarioConfig empty_scenario() {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "none";
  return cfg;
}

TEST(Observation, DirectionOrder) {
  const auto s_gs =
      ObservationBuilder::direction_order(movement_id(Approach::kSouth, Turn::kStraight));
  const std::array<std::string, 8> expect_gs = {"S-GS", "S-GL", "W-GS", "W-GL",
                                                "N-GS", "N-GL", "E-GS", "E-GL"};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(sim::movement_name(s_gs[i]), expect_gs[i]);
  const auto e_gl = ObservationBuilder::direction_order(movement_id(Approach::kEast, Turn::kLeft));
  const std::array<std::string, 8> expect_gl = {"E-GL", "E-GS", "S-GS", "S-GL",
                                                "W-GS", "W-GL", "N-GS", "N-GL"};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(sim::movement_name(e_gl[i]), expect_gl[i]);
}

TEST(Observation, HandBuiltSituation) {
  sim::World w(empty_scenario(), 1);
  // W-GL waits 15 s at its line.
  w.spawn({movement_id(Approach::kWest, Turn::kLeft), -0.6, 0.0});
  HoldAll hold;
  for (int i = 0; i < 150; ++i) w.substep(hold);
  // Ego S-GS halfway through the zone at half speed; N-GS in the middle of the box at 4 m/s;
  // E-GL stopped just past its line (the occupancy floor keeps it visible).
  const auto ego = w.spawn({movement_id(Approach::kSouth, Turn::kStraight), -15.0, 5.0});
  const double ngs_len =
      w.layout().route(movement_id(Approach::kNorth, Turn::kStraight)).box_length_m;
  w.spawn({movement_id(Approach::kNorth, Turn::kStraight), 0.5 * ngs_len + 0.01, 4.0});
  w.spawn({movement_id(Approach::kEast, Turn::kLeft), 1.0, 0.0});

  EnvConfig cfg;
  ObservationBuilder b(cfg.obs, cfg.reward, w.config(), w.layout());
  ASSERT_EQ(b.dim(), 98);
  EXPECT_DOUBLE_EQ(b.queue_capacity(), 2.0);  // 30 m / (5 m + 10 m)
  std::vector<float> obs(98, -1.0f);
  b.write(b.summarize(w), w.vehicles()[w.index_of(ego)], obs.data());

  std::vector<float> expected(98, 0.0f);
  expected[0] = 0.5f;                 // 15 m / 30 m
  expected[1] = 0.5f;                 // 5 / 10 m/s
  expected[2 + 3] = 15.0f / 300;      // U_S of W-GL (4th direction for S-GS)
  expected[10 + 0] = 0.5f;            // U_Q: ego in S-GS zone, 1 / Q_max
  expected[10 + 3] = 0.5f;            // U_Q: the W-GL car
  expected[18 + 4 * 10 + 5] = 0.4f;   // U_G: N-GS (5th direction), block 5, 4 / 10 m/s
  expected[18 + 7 * 10 + 0] = 0.05f;  // U_G: E-GL (8th), block 0, occupancy floor
  for (int i = 0; i < 98; ++i) EXPECT_NEAR(obs[i], expected[i], 1e-6) << "index " << i;

  cfg.obs.movement_onehot = true;
  ObservationBuilder b2(cfg.obs, cfg.reward, w.config(), w.layout());
  ASSERT_EQ(b2.dim(), 100);
  std::vector<float> obs2(100);
  b2.write(b2.summarize(w), w.vehicles()[w.index_of(ego)], obs2.data());
  EXPECT_EQ(obs2[98], 1.0f);
  EXPECT_EQ(obs2[99], 0.0f);
}

TEST(Reward, RankWithTies) {
  const std::array<double, 8> w = {0, 5, 5, 1, 9, 0, 2, 0};
  EXPECT_DOUBLE_EQ(waiting_rank(w, 4), 8.0);  // longest
  EXPECT_DOUBLE_EQ(waiting_rank(w, 1), 6.5);  // tie for ranks 6 and 7
  EXPECT_DOUBLE_EQ(waiting_rank(w, 0), 2.0);  // three-way tie for ranks 1..3
  EXPECT_DOUBLE_EQ(waiting_rank(w, 3), 4.0);
  const std::array<double, 8> all_equal{};
  EXPECT_DOUBLE_EQ(waiting_rank(all_equal, 5), 4.5);  // r_eff = 0 for everyone
}

TEST(Reward, Components) {
  const RewardConfig c;
  const RewardParts free = reward_parts(c, 8.0, false, 3.0);
  EXPECT_DOUBLE_EQ(free.eff, 3.5);
  EXPECT_DOUBLE_EQ(free.safe, 1.0);
  EXPECT_DOUBLE_EQ(free.total(c), 3.5 + 10.0);
  const RewardParts braking_in_conflict = reward_parts(c, 1.0, true, -1.5);
  EXPECT_DOUBLE_EQ(braking_in_conflict.eff, 1.75);
  EXPECT_DOUBLE_EQ(braking_in_conflict.safe, 0.5);
  EXPECT_DOUBLE_EQ(reward_parts(c, 4.5, true, 3.0).safe, -1.0);
}

TEST(Reward, ConflictFlagNeedsAConflictingMovementActiveInTheBox) {
  sim::World w(empty_scenario(), 1);
  EnvConfig cfg;
  ObservationBuilder b(cfg.obs, cfg.reward, w.config(), w.layout());
  const auto sgs = movement_id(Approach::kSouth, Turn::kStraight);
  const auto wgs = movement_id(Approach::kWest, Turn::kStraight);
  const auto ngs = movement_id(Approach::kNorth, Turn::kStraight);
  const double len = w.layout().route(wgs).box_length_m;
  w.spawn({ngs, 5.0, 5.0});  // opposite straight: no conflict
  EXPECT_FALSE(conflict_flag(w.layout(), b.summarize(w), sgs));
  const auto far = w.spawn({wgs, 0.85 * len, 5.0});  // past 80% of its path
  (void)far;
  EXPECT_FALSE(conflict_flag(w.layout(), b.summarize(w), sgs));
  w.spawn({wgs, 0.3 * len, 5.0});
  EXPECT_TRUE(conflict_flag(w.layout(), b.summarize(w), sgs));
}

// An environment over a scripted world.
Environment scripted(std::function<void(sim::World&)> place, std::int64_t steps,
                     bool yielding = true) {
  EnvConfig cfg;
  cfg.episode_steps = steps;
  sim::ScenarioConfig sc = empty_scenario();
  sc.world.mode = sim::WorldMode::kTraining;
  sc.world.in_box_yielding = yielding;
  return Environment(cfg, [sc, place](std::uint64_t seed) {
    auto w = std::make_unique<sim::World>(sc, seed);
    place(*w);
    return w;
  });
}

TEST(Environment, TerminationAtTheLineTruncationAtTheEnd) {
  auto env = scripted(
      [](sim::World& w) {
        w.spawn({movement_id(Approach::kSouth, Turn::kStraight), -25.0, 10.0});
      },
      6);
  env.reset(1);
  ASSERT_EQ(env.num_agents(), 1);
  const auto id = env.agent_ids()[0];
  bool terminated = false, outcome_safe = false;
  int steps_as_agent = 0;
  while (!env.done()) {
    std::vector<float> a(env.num_agents(), 1.0f);
    const StepResult& r = env.step(a);
    for (const auto& t : r.transitions) {
      EXPECT_EQ(t.id, id);
      ++steps_as_agent;
      if (t.terminated) {
        EXPECT_EQ(t.next_row, -1);
        terminated = true;
      } else {
        EXPECT_GE(t.next_row, 0);
      }
    }
    for (const auto& o : r.outcomes) {
      EXPECT_EQ(o.id, id);
      outcome_safe = !o.collision;
    }
    EXPECT_EQ(r.truncated, env.done());
  }
  EXPECT_TRUE(terminated);
  EXPECT_TRUE(outcome_safe);
  EXPECT_GE(steps_as_agent, 2);
  EXPECT_LE(steps_as_agent, 4);
}

// A non-finite action is the caller's error, named by agent, and steps nothing: std::clamp
// passes NaN through, and the world's limits once read it as full throttle.
TEST(Environment, ANonFiniteActionIsAnErrorNamingTheAgent) {
  auto env = scripted(
      [](sim::World& w) {
        w.spawn({movement_id(Approach::kSouth, Turn::kStraight), -25.0, 10.0});
        w.spawn({movement_id(Approach::kWest, Turn::kStraight), -25.0, 10.0});
      },
      6);
  env.reset(1);
  ASSERT_EQ(env.num_agents(), 2);
  const std::string second = std::to_string(env.agent_ids()[1]);
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    try {
      env.step({0.5f, bad});
      FAIL() << "accepted " << bad;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("agent " + second), std::string::npos) << what;
      EXPECT_NE(what.find(std::isnan(bad) ? "NaN" : "infinite"), std::string::npos) << what;
    }
    EXPECT_EQ(env.steps(), 0);
  }
  EXPECT_NO_THROW(env.step({0.5f, 1.0f}));
  EXPECT_EQ(env.steps(), 1);
}

TEST(Environment, TruncatedAgentsBootstrap) {
  auto env = scripted(
      [](sim::World& w) {
        w.spawn({movement_id(Approach::kSouth, Turn::kStraight), -29.0, 0.0});
      },
      3);
  env.reset(1);
  const StepResult* last = nullptr;
  while (!env.done()) last = &env.step(std::vector<float>(env.num_agents(), -1.0f));
  ASSERT_NE(last, nullptr);
  EXPECT_TRUE(last->truncated);
  ASSERT_EQ(last->transitions.size(), 1u);
  EXPECT_FALSE(last->transitions[0].terminated);  // still approaching: bootstrap from s_T
  EXPECT_GE(last->transitions[0].next_row, 0);
}

TEST(Environment, CollisionGivesOutcomeOne) {
  auto env = scripted(
      [](sim::World& w) {
        const double h = w.layout().box_half_size_m();
        w.spawn({movement_id(Approach::kWest, Turn::kStraight), -10.0, 10.0});
        w.spawn({movement_id(Approach::kSouth, Turn::kStraight), -10.0 - 2 * 5.25, 10.0});
        (void)h;
      },
      8, /*yielding=*/false);
  env.reset(1);
  int collisions = 0;
  while (!env.done()) {
    const StepResult& r = env.step(std::vector<float>(env.num_agents(), 1.0f));
    for (const auto& o : r.outcomes) collisions += o.collision ? 1 : 0;
  }
  EXPECT_EQ(collisions, 2);
}

TEST(Environment, RewardUsesTheAppliedAcceleration) {
  // The follower commands +3 m/s^2 behind a stopped leader: IDM allows almost nothing.
  auto env = scripted(
      [](sim::World& w) {
        const auto m = movement_id(Approach::kSouth, Turn::kStraight);
        w.spawn({m, -1.0, 0.0});
        w.spawn({m, -16.5, 0.0});
      },
      2);
  env.reset(1);
  ASSERT_EQ(env.num_agents(), 2);
  const StepResult& r = env.step({-1.0f, 1.0f});
  ASSERT_EQ(r.transitions.size(), 2u);
  const Transition& follower = r.transitions[1];
  EXPECT_FLOAT_EQ(follower.action, 1.0f);
  EXPECT_LT(follower.acc_mps2, 0.3);
  EXPECT_LT(follower.parts.safe, 0.1);
}

// r_near_miss (the red team's reward): 1 for a collision, 1 - PET / 3 s for a close pass,
// credited to both vehicles of the pass (to the transition, or after the stop line to the
// outcome), and nothing unless its weight is set.
TEST(Environment, NearMissRewardIsHowCloseTheAgentPassed) {
  struct Run {
    double closest_wgs = 0, closest_sgs = 0, min_pet_s = -1;
  };
  auto run = [](double sgs_behind_m, double weight) {
    EnvConfig cfg;
    cfg.episode_steps = 8;
    cfg.reward.lambda_near_miss = weight;
    sim::ScenarioConfig sc = empty_scenario();
    sc.world.mode = sim::WorldMode::kTraining;
    sc.world.in_box_yielding = false;
    sc.world.warmup_s = 0.0;
    Environment env(cfg, [sc, sgs_behind_m](std::uint64_t seed) {
      auto w = std::make_unique<sim::World>(sc, seed);
      w->spawn({movement_id(Approach::kWest, Turn::kStraight), -10.0, 10.0});
      w->spawn({movement_id(Approach::kSouth, Turn::kStraight), -10.0 - sgs_behind_m, 10.0});
      return w;
    });
    env.reset(1);
    std::map<sim::VehicleId, double> closest;  // ids rise in spawn order: W-GS first
    while (!env.done()) {
      const StepResult& r = env.step(std::vector<float>(env.num_agents(), 1.0f));
      for (const Transition& t : r.transitions) {
        EXPECT_DOUBLE_EQ(t.parts.total(cfg.reward), weight * t.parts.near_miss);
        closest[t.id] = std::max(closest[t.id], t.parts.near_miss);
      }
      // Past its line a vehicle is no agent: its passes there come with its outcome.
      for (const Outcome& o : r.outcomes) closest[o.id] = std::max(closest[o.id], o.near_miss);
    }
    Run out;
    EXPECT_EQ(closest.size(), 2u);
    if (closest.size() == 2) {
      out.closest_wgs = closest.begin()->second;
      out.closest_sgs = closest.rbegin()->second;
    }
    out.min_pet_s = env.metrics().min_pet_s;
    return out;
  };
  const Run crash = run(2 * 5.25, 1.0);
  EXPECT_DOUBLE_EQ(crash.closest_wgs, 1.0);
  EXPECT_DOUBLE_EQ(crash.closest_sgs, 1.0);
  const Run close = run(25.0, 2.0);
  ASSERT_GE(close.min_pet_s, 0.0);
  ASSERT_LT(close.min_pet_s, kNearMissReach_s);
  EXPECT_GT(close.closest_sgs, 0.0);
  EXPECT_LT(close.closest_sgs, 1.0);
  EXPECT_DOUBLE_EQ(close.closest_sgs, near_miss_reward(close.min_pet_s));
  EXPECT_DOUBLE_EQ(close.closest_wgs, close.closest_sgs);  // the one that left first, too
  const Run off = run(2 * 5.25, 0.0);
  EXPECT_EQ(off.closest_wgs + off.closest_sgs, 0.0);
}

// r_social averages the lost time of the vehicles near the box: by default the control zone,
// with reward.social_reach_m also the queue beyond it; with reward.social_scale_veh it is their
// sum over that many vehicles.
TEST(Environment, SocialRewardReachesAsFarAsConfigured) {
  auto social_of = [](double reach_m, double scale_veh = 0.0) {
    EnvConfig cfg;
    cfg.episode_steps = 2;
    cfg.reward.social_reach_m = reach_m;
    cfg.reward.social_scale_veh = scale_veh;
    sim::ScenarioConfig sc = empty_scenario();
    Environment env(cfg, [sc](std::uint64_t seed) {
      auto w = std::make_unique<sim::World>(sc, seed);
      w->spawn({movement_id(Approach::kSouth, Turn::kStraight), -20.0, 10.0});  // the agent
      w->spawn({movement_id(Approach::kWest, Turn::kStraight), -100.0, 0.0});   // standing, far
      return w;
    });
    env.reset(1);
    EXPECT_EQ(env.num_agents(), 1);
    const StepResult& r = env.step({1.0f});
    EXPECT_EQ(r.transitions.size(), 1u);
    return r.transitions.empty()
               ? std::make_pair(0.0, 0.0)
               : std::make_pair(r.transitions[0].parts.delay, r.transitions[0].parts.social);
  };
  const auto [delay, zone_only] = social_of(0.0);
  EXPECT_DOUBLE_EQ(zone_only, delay);               // the agent is the only vehicle in the zone
  EXPECT_DOUBLE_EQ(social_of(90.0).second, delay);  // 100 m out: still beyond the reach
  // The standing vehicle lost most of the interval: the mean drops well below the agent's.
  const double mean = social_of(150.0).second;
  EXPECT_LT(mean, delay - 0.2);
  EXPECT_DOUBLE_EQ(social_of(150.0, 1.0).second, 2.0 * mean);  // two vehicles, summed
  EXPECT_DOUBLE_EQ(social_of(150.0, 4.0).second, 0.5 * mean);
}

}  // namespace
}  // namespace sacrwb::env

namespace sacrwb::env {
namespace {

TEST(Wang, ConflictRuleOnHandBuiltOccupancy) {
  const sim::Layout layout{sim::LayoutConfig{}};
  const auto sgs = movement_id(Approach::kSouth, Turn::kStraight);
  const auto wgs = movement_id(Approach::kWest, Turn::kStraight);   // conflicts with S-GS
  const auto ngs = movement_id(Approach::kNorth, Turn::kStraight);  // does not
  TrafficSummary s;
  EXPECT_FALSE(wang_conflict(layout, s, sgs, false));
  s.blocks[ngs][1] = 0.5f;
  EXPECT_FALSE(wang_conflict(layout, s, sgs, false));
  s.blocks[wgs][5] = 0.05f;  // a stopped foe in block 6 of 10
  EXPECT_TRUE(wang_conflict(layout, s, sgs, false));
  EXPECT_FALSE(wang_conflict(layout, s, sgs, true));  // longest-waiting: only blocks 1-3 count
  s.blocks[wgs][8] = 0.3f;
  s.blocks[wgs][5] = 0.0f;
  EXPECT_FALSE(wang_conflict(layout, s, sgs, false));  // past 8 of 10 blocks
  s.blocks[wgs][2] = 0.3f;
  EXPECT_TRUE(wang_conflict(layout, s, sgs, true));
}

TEST(Wang, ArbitrationLetsTheLongestWaitingGo) {
  const sim::Layout layout{sim::LayoutConfig{}};
  const auto sgs = movement_id(Approach::kSouth, Turn::kStraight);
  const auto wgs = movement_id(Approach::kWest, Turn::kStraight);
  const auto ngs = movement_id(Approach::kNorth, Turn::kStraight);
  // S-GS and W-GS conflict: W-GS waited longer; N-GS conflicts with W-GS only.
  const auto granted = arbitrate(layout, {{0, sgs, 5.0, 1}, {1, wgs, 9.0, 1}, {2, ngs, 1.0, 3}});
  EXPECT_EQ(granted, std::vector<int>({1}));
  // Equal waits: the longer queue wins; opposite straights go together.
  const auto g2 = arbitrate(layout, {{0, sgs, 2.0, 1}, {1, ngs, 2.0, 2}, {2, wgs, 2.0, 1}});
  EXPECT_EQ(g2, std::vector<int>({0, 1}));
  // The decision: "go" with a foe in the box becomes a soft stop (hold), the rule fired.
  TrafficSummary s;
  s.blocks[wgs][0] = 0.2f;
  const WangDecision d = wang_decide(layout, s, {sgs, ngs}, {1, 0}, 3.0);
  EXPECT_EQ(d.rule_fired[0], 1);
  EXPECT_EQ(d.went[0], 0);
  EXPECT_EQ(d.commands[0].kind, sim::Command::Kind::kHold);
  EXPECT_EQ(d.commands[1].kind, sim::Command::Kind::kHold);  // chose stop
}

}  // namespace
}  // namespace sacrwb::env

namespace sacrwb::env {
namespace {

// The learned manager's features of a hand-built scene, number by number (observation.h).
TEST(Observation, ManagerFeaturesOfAHandBuiltScene) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "none";
  sim::World w(cfg, 1);
  const auto sgs = movement_id(Approach::kSouth, Turn::kStraight);
  const auto wgs = movement_id(Approach::kWest, Turn::kStraight);
  const auto ngl = movement_id(Approach::kNorth, Turn::kLeft);
  const auto egs = movement_id(Approach::kEast, Turn::kStraight);
  const auto ngs = movement_id(Approach::kNorth, Turn::kStraight);
  const sim::VehicleId ego = w.spawn({sgs, -20.0, 5.0, true});
  const sim::VehicleId west_human = w.spawn({wgs, -10.0, 8.0, false});
  w.spawn({wgs, -26.0, 8.0, true});                                   // behind it: not the nearest
  const sim::VehicleId north_left = w.spawn({ngl, -5.0, 0.0, true});  // granted, standing
  w.spawn({ngs, -3.0, 6.0, true});  // opposite straight: shares no zone with the ego
  const sim::Layout& layout = w.layout();
  auto zone_with = [&](sim::MovementId other) -> const sim::ConflictZone* {
    for (const auto& z : layout.zones(sgs))
      if (z.other == other) return &z;
    return nullptr;
  };
  ASSERT_NE(zone_with(wgs), nullptr);
  ASSERT_NE(zone_with(ngl), nullptr);
  ASSERT_EQ(zone_with(ngs), nullptr);
  // East straight: one vehicle past the zone it shares with the ego, so none counts.
  ASSERT_NE(zone_with(egs), nullptr);
  const double east_d = zone_with(egs)->other_end_m + 1.0;
  const sim::VehicleId east_id = w.spawn({egs, east_d, 10.0, true});

  ObsConfig obs;
  obs.manager_features = true;
  const ObservationBuilder b(obs, RewardConfig{}, cfg, layout);
  ASSERT_EQ(b.dim(), kBaseObsDim + kManagerFeatures);
  ASSERT_EQ(kManagerFeatures, 53);
  const GrantLookup granted = [&](sim::VehicleId id) { return id == ego || id == north_left; };
  std::vector<float> out(b.dim(), -1.0f);
  const int ei = w.index_of(ego);
  b.write(b.summarize(w), w, ei, granted, out.data());
  const float* f = out.data() + kBaseObsDim;

  double first_zone = 1e9;
  for (const auto& z : layout.zones(sgs)) first_zone = std::min(first_zone, z.begin_m);
  EXPECT_FLOAT_EQ(f[0], 1.0f);  // granted
  EXPECT_FLOAT_EQ(f[1], 0.0f);  // before the line: no progress through the box
  EXPECT_FLOAT_EQ(f[2], 1.0f);  // alone on its lane: the head
  EXPECT_FLOAT_EQ(f[3], static_cast<float>(std::min(1.0, (first_zone + 20.0) / 5.0 / 10.0)));

  const auto order = ObservationBuilder::direction_order(sgs);
  auto block = [&](sim::MovementId m) {
    for (int i = 1; i < kDirections; ++i)
      if (order[i] == m) return f + kManagerEgo + (i - 1) * kManagerPerDirection;
    return static_cast<const float*>(nullptr);
  };
  // West straight: the human 10 m before its line is nearer its zone than the one behind.
  const float* west = block(wgs);
  const double west_m = zone_with(wgs)->other_begin_m + 10.0;
  EXPECT_FLOAT_EQ(west[0], 1.0f);
  EXPECT_FLOAT_EQ(west[1], 1.0f);
  EXPECT_FLOAT_EQ(west[2], static_cast<float>(std::min(1.0, west_m / 30.0)));
  EXPECT_FLOAT_EQ(west[3], 0.8f);
  EXPECT_FLOAT_EQ(west[4], static_cast<float>(std::min(1.0, west_m / 8.0 / 10.0)));
  EXPECT_FLOAT_EQ(west[5], 1.0f);  // human-driven
  EXPECT_FLOAT_EQ(west[6], 0.0f);
  (void)west_human;
  // North left: standing, so its time uses the 0.5 m/s floor; granted, controlled.
  const float* north = block(ngl);
  const double north_m = zone_with(ngl)->other_begin_m + 5.0;
  EXPECT_FLOAT_EQ(north[0], 1.0f);
  EXPECT_FLOAT_EQ(north[1], 1.0f);
  EXPECT_FLOAT_EQ(north[2], static_cast<float>(std::min(1.0, north_m / 30.0)));
  EXPECT_FLOAT_EQ(north[3], 0.0f);
  EXPECT_FLOAT_EQ(north[4], static_cast<float>(std::min(1.0, north_m / 0.5 / 10.0)));
  EXPECT_FLOAT_EQ(north[5], 0.0f);
  EXPECT_FLOAT_EQ(north[6], 1.0f);
  // East straight conflicts but its only vehicle has cleared the zone; north straight and the
  // ego's own approach share no zone: all 0 but the conflict flag.
  const float* east = block(egs);
  EXPECT_FLOAT_EQ(east[0], 1.0f);
  for (int k = 1; k < kManagerPerDirection; ++k) EXPECT_FLOAT_EQ(east[k], 0.0f) << k;
  for (sim::MovementId m : {ngs, movement_id(Approach::kSouth, Turn::kLeft)}) {
    const float* none = block(m);
    if (zone_with(m)) continue;  // (S-GL shares no zone with S-GS on this layout)
    for (int k = 0; k < kManagerPerDirection; ++k) EXPECT_FLOAT_EQ(none[k], 0.0f) << k;
  }
  // Without the lookup nobody is granted; the base 98 floats are those of the plain builder.
  std::vector<float> plain(kBaseObsDim);
  ObservationBuilder(ObsConfig{}, RewardConfig{}, cfg, layout)
      .write(b.summarize(w), w.vehicles()[ei], plain.data());
  EXPECT_EQ(std::vector<float>(out.begin(), out.begin() + kBaseObsDim), plain);
  b.write(b.summarize(w), w, ei, GrantLookup{}, out.data());
  EXPECT_FLOAT_EQ(f[0], 0.0f);
  EXPECT_FLOAT_EQ(block(ngl)[6], 0.0f);
  // The east vehicle inside the box: its progress through it, and no longer a lane head.
  b.write(b.summarize(w), w, w.index_of(east_id), granted, out.data());
  EXPECT_FLOAT_EQ(f[1], static_cast<float>(std::min(1.0, east_d / layout.route(egs).box_length_m)));
  EXPECT_FLOAT_EQ(f[2], 0.0f);
}

// The risk predictor's extended input sees foes beyond the control zone: the two nearest of a
// conflicting direction within 150 m of the shared zone, nearest first, with the ego's own
// distance and time to that zone.
TEST(Observation, FoeFeaturesReachBeyondTheControlZone) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "none";
  sim::World w(cfg, 1);
  const auto sgs = movement_id(Approach::kSouth, Turn::kStraight);
  const auto wgs = movement_id(Approach::kWest, Turn::kStraight);
  const sim::VehicleId ego = w.spawn({sgs, -20.0, 5.0, true});
  w.spawn({wgs, -60.0, 10.0, false});   // second nearest, beyond the control zone
  w.spawn({wgs, -40.0, 8.0, true});     // nearest
  w.spawn({wgs, -190.0, 10.0, false});  // beyond 150 m of the zone: not seen
  const sim::ConflictZone& z = *w.layout().zone(sgs, wgs);
  ObsConfig obs;
  obs.foe_features = true;
  const ObservationBuilder b(obs, RewardConfig{}, cfg, w.layout());
  ASSERT_EQ(b.dim(), kBaseObsDim + kFoeFeatures);
  std::vector<float> out(b.dim(), -1.0f);
  b.write(b.summarize(w), w, w.index_of(ego), {}, out.data());
  const auto order = ObservationBuilder::direction_order(sgs);
  const int i = static_cast<int>(std::find(order.begin(), order.end(), wgs) - order.begin());
  const float* f = out.data() + kBaseObsDim + (i - 1) * kFoeFeaturesPerDirection;
  EXPECT_FLOAT_EQ(f[0], 1.0f);
  EXPECT_FLOAT_EQ(f[1], static_cast<float>((z.begin_m + 20.0) / kFoeRange_m));
  EXPECT_FLOAT_EQ(f[2], static_cast<float>((z.begin_m + 20.0) / 5.0 / 10.0));
  EXPECT_FLOAT_EQ(f[3], 1.0f);
  EXPECT_FLOAT_EQ(f[4], static_cast<float>((z.other_begin_m + 40.0) / kFoeRange_m));
  EXPECT_FLOAT_EQ(f[5], 0.8f);
  EXPECT_FLOAT_EQ(f[6], static_cast<float>(std::min(1.0, (z.other_begin_m + 40.0) / 8.0 / 10.0)));
  EXPECT_FLOAT_EQ(f[7], 1.0f);
  EXPECT_FLOAT_EQ(f[8], static_cast<float>((z.other_begin_m + 60.0) / kFoeRange_m));
  EXPECT_FLOAT_EQ(f[9], 1.0f);
  // A direction that shares no zone with the ego is all zero.
  const auto ngs = movement_id(Approach::kNorth, Turn::kStraight);
  const int j = static_cast<int>(std::find(order.begin(), order.end(), ngs) - order.begin());
  for (int k = 0; k < kFoeFeaturesPerDirection; ++k)
    EXPECT_FLOAT_EQ(out[kBaseObsDim + (j - 1) * kFoeFeaturesPerDirection + k], 0.0f);
}

}  // namespace
}  // namespace sacrwb::env

namespace sacrwb::env {
namespace {

Environment::NetworkFactory grid_of(const sim::ScenarioConfig& scenario) {
  return [scenario](std::uint64_t seed) { return std::make_unique<sim::Network>(scenario, seed); };
}

// Actions of a fixed pattern from each agent's id and the step, so both runs act alike.
std::vector<float> pattern(const Environment& env, int step) {
  std::vector<float> a;
  for (sim::VehicleId id : env.agent_ids())
    a.push_back(static_cast<float>(((id * 7 + step) % 5) - 2) / 2.0f);
  return a;
}

// A 1 x 1 network is the single intersection: the same agents, observations and transitions.
TEST(NetworkEnvironment, OneByOneIsTheSingleIntersectionBitForBit) {
  sim::ScenarioConfig scenario;
  scenario.world.mode = sim::WorldMode::kTraining;
  EnvConfig cfg;
  cfg.episode_steps = 300;
  Environment single(cfg, [&](std::uint64_t seed) -> std::unique_ptr<sim::Backend> {
    return std::make_unique<sim::World>(scenario, seed);
  });
  Environment grid(cfg, grid_of(scenario), 1);
  single.reset(7);
  grid.reset(7);
  std::size_t transitions = 0, outcomes = 0;
  for (int step = 0; !single.done(); ++step) {
    ASSERT_EQ(single.agent_ids(), grid.agent_ids()) << "step " << step;
    ASSERT_EQ(single.observations(), grid.observations()) << "step " << step;
    const StepResult a = single.step(pattern(single, step));
    const StepResult& b = grid.step(pattern(grid, step));
    ASSERT_EQ(a.transitions.size(), b.transitions.size());
    for (std::size_t k = 0; k < a.transitions.size(); ++k) {
      EXPECT_EQ(a.transitions[k].id, b.transitions[k].id);
      EXPECT_EQ(a.transitions[k].next_row, b.transitions[k].next_row);
      EXPECT_EQ(a.transitions[k].parts.total(cfg.reward), b.transitions[k].parts.total(cfg.reward));
    }
    ASSERT_EQ(a.outcomes.size(), b.outcomes.size());
    transitions += a.transitions.size();
    outcomes += a.outcomes.size();
  }
  EXPECT_GT(transitions, 300u);
  EXPECT_GT(outcomes, 80u);
  // (The network's own `crossed` counts trips that left it; its intersection's, stop lines.)
  EXPECT_EQ(single.metrics().crossed, grid.node(0).metrics().crossed);
}

// On a 2 x 2 grid every intersection has agents; their ids are network-wide and unique, each
// observation is its own intersection's, and every agent's outcome arrives once.
TEST(NetworkEnvironment, AgentsOfEveryIntersectionWithNetworkWideIds) {
  sim::ScenarioConfig scenario;
  scenario.network.rows = 2;
  scenario.network.cols = 2;
  EnvConfig cfg;
  cfg.episode_steps = 200;
  Environment env(cfg, grid_of(scenario), 4);
  env.reset(3);
  std::set<int> nodes;
  std::set<sim::VehicleId> seen, finished;
  for (int step = 0; !env.done(); ++step) {
    const std::vector<sim::VehicleId> ids = env.agent_ids();
    ASSERT_TRUE(std::is_sorted(ids.begin(), ids.end()));
    ASSERT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const int node = env.node_of(ids[k]);
      nodes.insert(node);
      seen.insert(ids[k]);
      const sim::Backend& b = env.node(node);
      const int index = b.index_of(env.local_id(ids[k]));
      ASSERT_GE(index, 0);
      EXPECT_TRUE(b.vehicles()[index].in_control_zone(scenario.layout.control_distance_m));
    }
    const StepResult& r = env.step(std::vector<float>(ids.size(), 1.0f));
    for (const Outcome& o : r.outcomes) {
      EXPECT_TRUE(seen.count(o.id)) << o.id;
      EXPECT_TRUE(finished.insert(o.id).second) << "outcome twice: " << o.id;
    }
  }
  EXPECT_EQ(nodes.size(), 4u);
  EXPECT_GT(finished.size(), 200u);
  EXPECT_THROW(env.backend(), Error);
  EXPECT_THROW(env.snapshot(), Error);
}

}  // namespace
}  // namespace sacrwb::env
