// The ordering rules (control/ordering.h) and the lookahead manager (control/lookahead.h).
#include "sacrwb/control/lookahead.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/ordering.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/sim/kinematics.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::control {
namespace {

sim::ScenarioConfig scenario(const char* demand, const char* layout, double rv_rate) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = demand;
  cfg.layout.layout = config::parse_enum("layout", layout, sim::kLaneLayouts);
  cfg.world.rv_rate = rv_rate;
  return cfg;
}

// One decision step of sub-steps, as the runner drives them.
void decision(sim::World& w, MixedTraffic& source) {
  w.begin_decision_interval();
  const int substeps = w.config().world.substeps_per_decision();
  for (int k = 0; k < substeps; ++k) {
    source.set_decision_due(k == 0);
    w.substep(source);
  }
  w.clear_events();
}

ControlConfig short_lookahead() {
  ControlConfig cfg;
  cfg.lookahead.horizon_s = 5.0;
  cfg.lookahead.futures = 1;
  return cfg;
}

TEST(Lookahead, TodaysOrderAloneIsItsBaseRuleBitForBit) {
  for (const char* layout : {"dedicated", "shared"})
    for (double rv : {1.0, 0.5}) {
      const sim::ScenarioConfig cfg = scenario("high", layout, rv);
      ControlConfig cc;
      cc.lookahead.candidates = "today";
      cc.lookahead.approach_blend = cc.aim.approach_blend;  // and no other approach
      LookaheadController lookahead(cc);
      AimController slots(cc.aim, cc.guard, cc.human, true);
      sim::World a(cfg, 5), b(cfg, 5);
      MixedTraffic sa(lookahead, cc.human), sb(slots, cc.human);
      for (int step = 0; step < 300; ++step) {
        decision(a, sa);
        decision(b, sb);
        ASSERT_EQ(a.state_hash(), b.state_hash()) << layout << " rv " << rv << " step " << step;
      }
      EXPECT_GT(a.metrics().crossed, 50) << layout << " rv " << rv;
    }
}

TEST(Lookahead, DeferringEveryHeadItMayLeavesNoCollisionAndNoGridlock) {
  // The layer's worst order: every head that may wait does, every decision step. Waiting is
  // capped (ordering.max_defer_wait_s), so traffic keeps crossing, and nobody collides.
  for (const char* layout : {"dedicated", "shared"})
    for (double rv : {1.0, 0.75, 0.5})
      for (std::uint64_t seed : {3u, 8u}) {
        const sim::ScenarioConfig cfg = scenario("high", layout, rv);
        const ControlConfig cc;
        OrderedAimController worst(OrderRule::kDeferAll, cc);
        sim::World w(cfg, seed);
        MixedTraffic source(worst, cc.human);
        std::int64_t crossed_half = 0;
        std::size_t deferred = 0;
        for (int step = 0; step < 600; ++step) {
          decision(w, source);
          deferred += worst.guard()->ordering().deferred.size();
          if (step == 299) crossed_half = w.metrics().crossed;
        }
        const sim::Metrics m = w.metrics();
        EXPECT_EQ(m.collisions, 0) << layout << " rv " << rv << " seed " << seed;
        EXPECT_GT(crossed_half, 50) << layout << " rv " << rv << " seed " << seed;
        EXPECT_GT(m.crossed - crossed_half, 50) << layout << " rv " << rv << " seed " << seed;
        EXPECT_GT(deferred, 100u) << layout << " rv " << rv << ": the order deferred nobody";
      }
}

// 200 decision steps of the lookahead manager at high demand: the world's metrics and how many
// decisions chose another order than today's.
std::pair<sim::Metrics, double> run_high(const ControlConfig& cc, const char* layout, double rv,
                                         std::uint64_t seed) {
  LookaheadController lookahead(cc);
  sim::World w(scenario("high", layout, rv), seed);
  MixedTraffic source(lookahead, cc.human);
  for (int step = 0; step < 200; ++step) decision(w, source);
  double reordered = 0;
  for (const auto& [key, value] : lookahead.episode_metrics())
    if (key == "lookahead_reordered") reordered = value;
  return {w.metrics(), reordered};
}

TEST(Lookahead, NoCollisionInMixedTrafficOnBothLayouts) {
  double reordered = 0;
  for (const char* layout : {"dedicated", "shared"})
    for (double rv : {1.0, 0.5}) {
      const auto [m, r] = run_high(short_lookahead(), layout, rv, 21);
      EXPECT_EQ(m.collisions, 0) << layout << " rv " << rv;
      EXPECT_GT(m.crossed, 50) << layout << " rv " << rv;
      reordered += r;
    }
  EXPECT_GT(reordered, 0) << "never chose another order than today's";
}

// Runs `steps` decision steps of the lookahead manager and returns the world's state hash.
std::uint64_t run_hash(std::uint64_t seed, int steps) {
  const ControlConfig cc = short_lookahead();
  LookaheadController lookahead(cc);
  sim::World w(scenario("high", "shared", 0.75), seed);
  MixedTraffic source(lookahead, cc.human);
  for (int step = 0; step < steps; ++step) decision(w, source);
  return w.state_hash();
}

TEST(Lookahead, IsDeterministicPerSeed) {
  EXPECT_EQ(run_hash(4, 150), run_hash(4, 150));
  EXPECT_NE(run_hash(4, 150), run_hash(5, 150));
}

TEST(Lookahead, DecidesTheSameWhateverTheRealWorldHides) {
  // Two worlds that look the same to the manager: the second has every coin (and so every
  // human driver's traits) redrawn, other future arrivals and another demand preset in its
  // config. The decision, every score included, must not change.
  const ControlConfig cc = short_lookahead();
  const sim::ScenarioConfig cfg = scenario("high", "dedicated", 0.5);
  LookaheadController lookahead(cc);
  sim::World a(cfg, 13);
  MixedTraffic source(lookahead, cc.human);
  int compared = 0;
  for (int step = 0; step < 400 && compared < 20; ++step) {
    decision(a, source);
    sim::ScenarioConfig other_cfg = cfg;
    other_cfg.demand.profile = "low";
    sim::World b(other_cfg, 99);
    sim::World::Snapshot hidden = a.snapshot();
    Rng coins(77, static_cast<std::uint64_t>(step));
    for (sim::Vehicle& v : hidden.vehicles) v.tiebreak = coins.uniform();
    hidden.demand.resample_after(hidden.time_s, 1234 + static_cast<std::uint64_t>(step));
    b.restore(hidden);
    LookaheadController copy_a = lookahead, copy_b = lookahead;
    const LookaheadController::Decision da = copy_a.decide(a), db = copy_b.decide(b);
    if (da.candidates.size() < 2) continue;
    ++compared;
    ASSERT_EQ(da.scores, db.scores) << "step " << step;
    EXPECT_EQ(da.chosen, db.chosen) << "step " << step;
    EXPECT_EQ(da.ordering.first, db.ordering.first) << "step " << step;
    EXPECT_EQ(da.ordering.deferred, db.ordering.deferred) << "step " << step;
    EXPECT_EQ(da.approach_blend, db.approach_blend) << "step " << step;
    EXPECT_EQ(std::isnan(da.approach_score), std::isnan(db.approach_score)) << "step " << step;
    if (!std::isnan(da.approach_score)) {
      EXPECT_EQ(da.approach_score, db.approach_score) << "step " << step;
    }
  }
  EXPECT_EQ(compared, 20) << "too few decisions with a choice to compare";
}

// A chooser that asks for every label and takes the rollouts' choice, or asks for none and
// takes the first candidate (today's order) with the configured approach.
class PlannerChooser final : public LookaheadController::Chooser {
 public:
  explicit PlannerChooser(bool follow) : follow_(follow) {}
  bool wants_label(const sim::TrafficView&) override { return follow_; }
  Choice choose(const sim::TrafficView&, const ZoneGuard&, const OrderingRules&,
                const LookaheadController::Decision& planner, bool labelled) override {
    EXPECT_EQ(labelled, follow_);
    EXPECT_EQ(planner.scores.empty(), !labelled || planner.candidates.empty());
    if (planner.candidates.size() > 1) ++choices;
    return {follow_ ? planner.chosen : 0, planner.approach_blend};
  }
  int choices = 0;

 private:
  bool follow_;
};

TEST(Lookahead, AChooserTakingTheRolloutsChoiceIsTheManagerBitForBit) {
  const ControlConfig cc = short_lookahead();
  for (double rv : {1.0, 0.5}) {
    const sim::ScenarioConfig cfg = scenario("high", "shared", rv);
    LookaheadController plain(cc), chosen(cc), unlabelled(cc);
    AimController slots(cc.aim, cc.guard, cc.human, true);
    PlannerChooser follow(true), first(false);
    chosen.set_chooser(&follow);
    unlabelled.set_chooser(&first);
    sim::World a(cfg, 6), b(cfg, 6), c(cfg, 6), d(cfg, 6);
    MixedTraffic sa(plain, cc.human), sb(chosen, cc.human), sc(unlabelled, cc.human),
        sd(slots, cc.human);
    for (int step = 0; step < 150; ++step) {
      decision(a, sa);
      decision(b, sb);
      decision(c, sc);
      decision(d, sd);
      ASSERT_EQ(a.state_hash(), b.state_hash()) << "rv " << rv << " step " << step;
      // Today's order with the configured approach, never scored: the base rule alone.
      ASSERT_EQ(c.state_hash(), d.state_hash()) << "rv " << rv << " step " << step;
    }
    EXPECT_GT(follow.choices, 20) << "rv " << rv;
    EXPECT_GT(first.choices, 20) << "rv " << rv;
  }
}

// The metric `key` of a controller's episode.
double episode_metric(const Controller& c, const std::string& key) {
  for (const auto& [k, value] : c.episode_metrics())
    if (k == key) return value;
  ADD_FAILURE() << "no metric " << key;
  return 0;
}

TEST(Lookahead, ScoresTheOtherApproachOnlyBesideHumanDrivers) {
  // Without a human driver in view the approach candidate is never scored: the manager is
  // the one without it, bit for bit. Beside human drivers it is, and is sometimes chosen.
  ControlConfig with = short_lookahead(), without = short_lookahead();
  without.lookahead.approach_blend = without.aim.approach_blend;
  {
    LookaheadController a(with), b(without);
    sim::World wa(scenario("high", "shared", 1.0), 6), wb(scenario("high", "shared", 1.0), 6);
    MixedTraffic sa(a, with.human), sb(b, without.human);
    for (int step = 0; step < 200; ++step) {
      decision(wa, sa);
      decision(wb, sb);
      ASSERT_EQ(wa.state_hash(), wb.state_hash()) << "step " << step;
    }
    EXPECT_EQ(episode_metric(a, "lookahead_blended"), 0.0);
  }
  for (const char* layout : {"dedicated", "shared"}) {
    LookaheadController a(with);
    sim::World w(scenario("medium", layout, 0.5), 6);
    MixedTraffic source(a, with.human);
    int scored = 0;
    for (int step = 0; step < 300; ++step) {
      decision(w, source);
      LookaheadController copy = a;
      if (!std::isnan(copy.decide(w).approach_score)) ++scored;
    }
    EXPECT_GT(scored, 50) << layout;
    EXPECT_GT(episode_metric(a, "lookahead_blended"), 0.0) << layout << ": never chose it";
    EXPECT_EQ(w.metrics().collisions, 0) << layout;
  }
}

TEST(Lookahead, EstimatesArrivalRatesFromWhatItSees) {
  sim::World w(scenario("high", "dedicated", 0.75), 2);
  const ControlConfig cc;
  AimController aim(cc.aim, cc.guard, cc.human);
  MixedTraffic source(aim, cc.human);
  ArrivalEstimator est;
  for (int step = 0; step < 3600; ++step) {
    decision(w, source);
    est.observe(w);
  }
  const auto rates = est.rates_vph(150.0, 120.0);
  for (sim::MovementId m = 0; m < sim::kNumControlledMovements; ++m)
    EXPECT_NEAR(rates[m], sim::kHighFlow_vph, 0.2 * sim::kHighFlow_vph) << sim::movement_name(m);
  EXPECT_NEAR(est.controlled_share(), 0.75, 0.05);
}

TEST(Lookahead, BadCandidatesNameTheKey) {
  ControlConfig cc;
  cc.lookahead.candidates = "today,soonest";
  try {
    LookaheadController bad(cc);
    FAIL() << "accepted an unknown candidate";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "lookahead.candidates");
    EXPECT_NE(std::string(e.what()).find("soonest"), std::string::npos) << e.what();
  }
  cc.lookahead.candidates = " , ";
  EXPECT_THROW(LookaheadController{cc}, ConfigError);
  cc.lookahead.candidates = "today,defer_all";
  EXPECT_THROW(LookaheadController{cc}, ConfigError);
}

TEST(Ordering, CandidatesAreDistinctAndGroupsDeferOnlyTheirFoes) {
  const sim::ScenarioConfig cfg = scenario("high", "dedicated", 1.0);
  const ControlConfig cc;
  AimController aim(cc.aim, cc.guard, cc.human, true);
  sim::World w(cfg, 6);
  MixedTraffic source(aim, cc.human);
  const OrderingRules rules(w.layout(), cc.ordering);
  const std::vector<OrderRule> all = {OrderRule::kToday,        OrderRule::kEarliest,
                                      OrderRule::kLongestQueue, OrderRule::kGroup,
                                      OrderRule::kPlatoon,      OrderRule::kLater};
  int with_choice = 0;
  for (int step = 0; step < 300; ++step) {
    decision(w, source);
    const std::vector<OrderCandidate> cs = rules.candidates(all, w, aim.layer(), 4);
    ASSERT_FALSE(cs.empty());
    EXPECT_EQ(cs.front().rule, OrderRule::kToday);
    std::vector<ZoneGuard::Ordering> orders;
    for (const OrderCandidate& c : cs) {
      const ZoneGuard::Ordering o = rules.order(c, w, aim.layer());
      for (const ZoneGuard::Ordering& p : orders)
        EXPECT_FALSE(p.first == o.first && p.deferred == o.deferred) << "step " << step;
      if (c.rule == OrderRule::kGroup)
        for (sim::VehicleId id : o.deferred) {
          const sim::MovementId m = w.vehicles()[w.index_of(id)].movement;
          EXPECT_FALSE(contains(rules.groups()[c.arg], m)) << "a group deferred its own";
        }
      orders.push_back(o);
    }
    with_choice += cs.size() > 1 ? 1 : 0;
  }
  EXPECT_GT(with_choice, 10);
}

TEST(Adopt, AWorldRebuiltFromAViewDrivesItsVehiclesTheSame) {
  const sim::ScenarioConfig cfg = scenario("high", "dedicated", 0.5);
  sim::World real(cfg, 3);
  const ControlConfig cc;
  AimController aim(cc.aim, cc.guard, cc.human);
  MixedTraffic source(aim, cc.human);
  for (int step = 0; step < 120; ++step) decision(real, source);
  sim::ScenarioConfig quiet = cfg;
  quiet.demand.profile = "none";
  sim::World model(quiet, 1);
  sim::World::Snapshot at = model.snapshot();
  at.time_s = real.time_s();
  model.restore(at);
  for (int i = 0; i < static_cast<int>(real.vehicles().size()); ++i)
    model.adopt(real.vehicles()[i], real.tiebreak(i));
  EXPECT_THROW(model.adopt(real.vehicles()[0], 0.0), Error);
  AimController aim_model = aim;
  MixedTraffic model_source(aim_model, cc.human);
  // Ten sub-steps: new arrivals in the real world enter behind everyone and touch nobody yet.
  const std::vector<sim::Vehicle> before = real.vehicle_records();
  for (int k = 0; k < 10; ++k) {
    real.substep(source);
    model.substep(model_source);
  }
  int compared = 0;
  for (const sim::Vehicle& v : before) {
    const int i = real.index_of(v.id), j = model.index_of(v.id);
    if (i < 0 || j < 0) continue;
    EXPECT_DOUBLE_EQ(real.vehicles()[i].pos_m, model.vehicles()[j].pos_m) << "vehicle " << v.id;
    EXPECT_DOUBLE_EQ(real.vehicles()[i].speed_mps, model.vehicles()[j].speed_mps);
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

}  // namespace
}  // namespace sacrwb::control

namespace sacrwb::control {
namespace {

// aim.approach_blend, the contract: a controlled lane head that holds no grant is told the
// blend of the hold and full acceleration (0: the hold itself); the safety layer runs after it.
TEST(ApproachBlend, AnUngrantedHeadIsToldTheBlendOfTheHoldAndFullAcceleration) {
  const sim::ScenarioConfig cfg = scenario("none", "dedicated", 1.0);
  for (double blend : {0.0, 0.5}) {
    sim::World w(cfg, 1);
    // East asks first and is granted; south, due at their shared zone with east, is refused.
    w.spawn({sim::movement_id(sim::Approach::kEast, sim::Turn::kStraight), -21.0, 8.0});
    w.spawn({sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight), -12.0, 8.0});
    ControlConfig cc;
    cc.aim.approach_blend = blend;
    AimController aim(cc.aim, cc.guard, cc.human);
    std::vector<sim::Vehicle> vs = w.vehicle_records();
    sim::CommandSink sink(vs);
    aim.command(w, sink);
    ASSERT_TRUE(aim.layer().is_granted(vs[0].id));
    ASSERT_FALSE(aim.layer().is_granted(vs[1].id));
    const sim::Vehicle& south = vs[1];
    const double hold =
        sim::hold_accel_mps2(sim::IdmModel(sim::idm_params(cfg)), south.speed_mps, south.d_m);
    ASSERT_LT(hold, 0.0);  // near its line the hold brakes
    if (blend == 0.0) {
      EXPECT_EQ(south.command.kind, sim::Command::Kind::kHold);
    } else {
      EXPECT_EQ(south.command.kind, sim::Command::Kind::kAccel);
      EXPECT_DOUBLE_EQ(south.command.acc_mps2, hold + blend * (cfg.idm.a_max_mps2 - hold));
    }
  }
}

// With the blend, 'aim_slots' and the lookahead manager on it keep every controlled vehicle
// clear in mixed traffic on both layouts.
TEST(ApproachBlend, NoControlledVehicleCollidesInMixedTraffic) {
  for (const char* layout : {"dedicated", "shared"}) {
    ControlConfig cc;
    cc.aim.approach_blend = 0.5;
    AimController aim(cc.aim, cc.guard, cc.human, true);
    sim::World w(scenario("medium", layout, 0.75), 9);
    MixedTraffic source(aim, cc.human);
    for (int step = 0; step < 300; ++step) decision(w, source);
    EXPECT_EQ(w.metrics().collisions_controlled, 0) << layout;
    EXPECT_GT(w.metrics().crossed, 60) << layout;
  }
  for (const char* layout : {"dedicated", "shared"})
    for (double rv : {0.75, 0.5}) {
      ControlConfig cc = short_lookahead();
      cc.aim.approach_blend = 0.5;
      const sim::Metrics m = run_high(cc, layout, rv, 23).first;
      EXPECT_EQ(m.collisions_controlled, 0) << layout << " rv " << rv;
      EXPECT_GT(m.crossed, 50) << layout << " rv " << rv;
    }
}

}  // namespace
}  // namespace sacrwb::control
