// The learned ordering policy (src/experiment/ordering_policy.h): the labels the lookahead
// manager's rollouts give, and imitation of them on held-out states.
#include "ordering_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/runner.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
namespace {

sim::ScenarioConfig shared_high() {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "high";
  cfg.layout.layout = sim::LaneLayout::kShared;
  cfg.world.rv_rate = 1.0;
  return cfg;
}

// The rollouts cut short so that labels are cheap; the teacher is still the manager's rule.
control::ControlConfig cheap_planner() {
  control::ControlConfig cc;
  cc.lookahead.horizon_s = 10.0;
  cc.lookahead.futures = 1;
  return cc;
}

// The share of `labels` where always taking today's order (the first candidate) is among the
// least scores: what a policy that never reorders agrees with the teacher.
double agreement_of_today(const std::vector<OrderingLabel>& labels) {
  std::size_t agree = 0;
  for (const OrderingLabel& l : labels)
    if (l.scores[0] <= *std::min_element(l.scores.begin(), l.scores.end()) + 1e-9) ++agree;
  return static_cast<double>(agree) / static_cast<double>(labels.size());
}

OrderingPolicyShape small_network(std::int64_t width) {
  OrderingPolicyShape shape;
  shape.d_model = width;
  shape.layers = 1;
  shape.ffn = 2 * width;
  return shape;
}

// What always taking today's order costs against the rollouts' best, vehicle-seconds a label.
double regret_of_today(const std::vector<OrderingLabel>& labels) {
  double sum = 0;
  for (const OrderingLabel& l : labels)
    sum += l.scores[0] - *std::min_element(l.scores.begin(), l.scores.end());
  return sum / static_cast<double>(labels.size());
}

TEST(OrderingPolicy, LabelsAreTheRolloutsScoresAndTheirChoice) {
  const std::vector<OrderingLabel> labels =
      collect_ordering_labels(shared_high(), cheap_planner(), 4, 150);
  ASSERT_GT(labels.size(), 50u);
  for (const OrderingLabel& l : labels) {
    ASSERT_GE(l.observation.candidates, 2);
    ASSERT_EQ(l.scores.size(), static_cast<std::size_t>(l.observation.candidates));
    EXPECT_EQ(l.chosen, std::min_element(l.scores.begin(), l.scores.end()) - l.scores.begin());
    EXPECT_GT(l.observation.rows(), 0);
  }
  // With a driver (DAgger) the policy's choices are applied: an untrained policy leads the
  // world elsewhere, so the states labelled differ from the manager's own.
  OrderingPolicy untrained(3);
  const std::vector<OrderingLabel> driven =
      collect_ordering_labels(shared_high(), cheap_planner(), 4, 150, &untrained);
  ASSERT_GT(driven.size(), 50u);
  std::size_t same = 0;
  for (std::size_t i = 0; i < std::min(labels.size(), driven.size()); ++i)
    same += labels[i].observation.vehicles == driven[i].observation.vehicles ? 1 : 0;
  EXPECT_LT(same, std::min(labels.size(), driven.size()));
}

TEST(OrderingPolicy, LabelsBesideHumanDriversCarryTheApproach) {
  // With human drivers in view the rollouts also score their choice with the other approach:
  // such decisions are labels even with a single candidate, and the policy learns the approach.
  set_torch_threads(1);
  sim::ScenarioConfig cfg = shared_high();
  cfg.layout.layout = sim::LaneLayout::kDedicated;
  cfg.world.rv_rate = 0.5;
  std::vector<OrderingLabel> labels;
  for (std::uint64_t seed : {1u, 2u}) {
    std::vector<OrderingLabel> l = collect_ordering_labels(cfg, cheap_planner(), seed, 200);
    labels.insert(labels.end(), std::make_move_iterator(l.begin()),
                  std::make_move_iterator(l.end()));
  }
  std::size_t scored = 0, blended = 0, single = 0;
  for (const OrderingLabel& l : labels) {
    scored += l.approach_scored ? 1 : 0;
    blended += l.approach_blended ? 1 : 0;
    if (l.scores.size() < 2) {
      ++single;
      EXPECT_TRUE(l.approach_scored) << "a single candidate is a label only for its approach";
    }
    if (l.approach_blended) {
      EXPECT_TRUE(l.approach_scored);
    }
  }
  ASSERT_GT(single, 20u);
  ASSERT_GT(blended, 20u);
  ASSERT_LT(blended, scored);
  OrderingPolicy policy(1, small_network(32));
  ImitationOptions opt;
  opt.epochs = 10;
  policy.imitate(labels, opt);
  // On its own labels: above always taking the more frequent approach. (Measured: 0.74
  // against 0.62.)
  const double majority =
      static_cast<double>(std::max(blended, scored - blended)) / static_cast<double>(scored);
  EXPECT_GE(policy.approach_agreement(labels), majority + 0.05);
}

TEST(OrderingPolicy, AsAControllerNoControlledVehicleCollides) {
  // An untrained policy picks orders at random as far as traffic is concerned: the safety
  // layer must hold whatever it picks, on both layouts, with and without human drivers.
  set_torch_threads(1);
  auto policy = std::make_shared<OrderingPolicy>(5);
  const control::ControlConfig cc;
  for (sim::LaneLayout layout : {sim::LaneLayout::kDedicated, sim::LaneLayout::kShared})
    for (double rv : {0.25, 0.5, 0.75, 1.0}) {
      sim::ScenarioConfig cfg = shared_high();
      cfg.layout.layout = layout;
      cfg.world.rv_rate = rv;
      OrderingPolicyController learned(policy, cc);
      learned.begin_episode();
      sim::World world(cfg, 21);
      control::EpisodeOptions episode;
      episode.decision_steps = 300;
      const sim::Metrics m = control::run_episode(world, learned, cc.human, episode).metrics;
      const auto name =
          std::string(config::name_of(layout, sim::kLaneLayouts)) + " rv " + std::to_string(rv);
      EXPECT_EQ(m.collisions_controlled, 0) << name;
      EXPECT_GT(m.crossed, 75) << name;  // traffic flows: no gridlock behind the layer
      EXPECT_GT(learned.decisions(), 100) << name;
    }
}

// A hand-built label: one vehicle at `speed` (a fraction of the speed scale) and two candidates,
// today's order and one that makes the vehicle wait, scored `today` and `wait`.
OrderingLabel two_candidate_label(float speed, double today, double wait) {
  using O = control::OrderingObservation;
  OrderingLabel l;
  O& o = l.observation;
  o.ids = {0};
  o.vehicles.assign(O::kNumFeatures, 0.0f);
  o.vehicles[O::kControlled] = 1.0f;
  o.vehicles[O::kEntryX] = 1.0f;
  o.vehicles[O::kExitY] = 1.0f;
  o.vehicles[O::kSpeed] = speed;
  o.vehicles[O::kAsking] = 1.0f;
  o.candidates = 2;
  o.flags.assign(2 * O::kNumFlags, 0.0f);
  o.flags[O::kNumFlags + O::kDeferred] = 1.0f;
  o.rules.assign(2 * O::kNumRules, 0.0f);
  o.rules[0] = 1.0f;                 // today
  o.rules[O::kNumRules + 6] = 1.0f;  // later
  l.scores = {today, wait};
  l.chosen = today <= wait ? 0 : 1;
  return l;
}

TEST(OrderingPolicy, TheExpectedRegretFitPicksTheLeastCostlyCandidate) {
  set_torch_threads(1);
  // A slow vehicle should go now, a fast one wait; the near tie costs almost nothing either way.
  const std::vector<OrderingLabel> labels = {two_candidate_label(0.1f, 0.0, 3.0),
                                             two_candidate_label(0.9f, 4.0, 1.0),
                                             two_candidate_label(0.5f, 2.0, 2.01)};
  OrderingPolicy policy(7, small_network(16));
  ImitationOptions opt;
  opt.expected_regret = true;
  opt.epochs = 150;
  opt.learning_rate = 5e-3;
  const double loss = policy.imitate(labels, opt);
  EXPECT_EQ(policy.choose(labels[0].observation), 0);
  EXPECT_EQ(policy.choose(labels[1].observation), 1);
  EXPECT_LT(policy.regret_vs(labels), 0.011);
  // The expected regret per label, vehicle-seconds: far below a uniform pick's (1.17).
  EXPECT_LT(loss, 0.3);
}

TEST(OrderingPolicy, SavedAndLoadedItChoosesTheSame) {
  set_torch_threads(1);
  const std::vector<OrderingLabel> labels =
      collect_ordering_labels(shared_high(), cheap_planner(), 4, 150);
  const OrderingPolicyShape small = small_network(16);
  OrderingPolicy policy(2, small);
  ImitationOptions opt;
  opt.epochs = 2;
  policy.imitate(labels, opt);
  const std::string path = ::testing::TempDir() + "ordering_policy.pt";
  policy.save(path);
  OrderingPolicy loaded = OrderingPolicy::load(path);
  OrderingPolicy other(3, small);
  int differ = 0;
  for (const OrderingLabel& l : labels) {
    EXPECT_EQ(loaded.choose(l.observation), policy.choose(l.observation));
    differ += other.choose(l.observation) != policy.choose(l.observation) ? 1 : 0;
  }
  EXPECT_GT(differ, 0) << "another network should choose otherwise somewhere";
  // Not a policy: a file of another kind is refused naming it.
  const std::string bad = ::testing::TempDir() + "not_a_policy.pt";
  { std::ofstream(bad) << "hello"; }
  try {
    OrderingPolicy::load(bad);
    ADD_FAILURE() << "loaded a text file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
}

TEST(OrderingPolicy, ImitatesTheRolloutsOnHeldOutStates) {
  // Behaviour cloning on the labels of three worlds, judged on a fourth: the policy must agree
  // with the rollouts' best clearly more often than never reordering does, and cost less in
  // the rollouts' own measure. (Measured: 0.73 against 0.61, 0.27 against 0.37 veh-s.)
  set_torch_threads(1);  // a small network: a second thread only waits (11 s against 32 s)
  const sim::ScenarioConfig cfg = shared_high();
  const control::ControlConfig cc = cheap_planner();
  std::vector<OrderingLabel> train;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::vector<OrderingLabel> l = collect_ordering_labels(cfg, cc, seed, 400);
    train.insert(train.end(), std::make_move_iterator(l.begin()), std::make_move_iterator(l.end()));
  }
  const std::vector<OrderingLabel> held_out = collect_ordering_labels(cfg, cc, 99, 400);
  ASSERT_GT(train.size(), 1000u);
  ASSERT_GT(held_out.size(), 300u);
  OrderingPolicy policy(1, small_network(32));
  ImitationOptions opt;
  opt.epochs = 20;
  policy.imitate(train, opt);
  const double today = agreement_of_today(held_out), agreement = policy.agreement(held_out);
  EXPECT_GE(agreement, 0.68);
  EXPECT_GE(agreement, today + 0.05);
  EXPECT_LE(policy.regret_vs(held_out), 0.85 * regret_of_today(held_out));
}

}  // namespace
}  // namespace sacrwb::experiment
