// The shield and outcome credit in training and evaluation: shield off reproduces the
// unshielded run bit for bit, the risk rule on a stub predictor, outcome credit is wired in.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include "checkpoint.h"
#include "run_dirs.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/evaluate.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/world.h"
#include "shielding.h"

namespace sacrwb::experiment {
namespace {

namespace fs = std::filesystem;

// Short episodes, small networks, a risk predictor that starts training within the run.
std::string small_config() {
  return test_runs::scratch_config("shield_small",
                                   "[episode]\nsteps = 80\n"
                                   "[train]\nepisodes = 3\ncheckpoint_every = 3\n"
                                   "[sac]\nhidden = 32\nbatch = 32\nreplay_capacity = 20000\n"
                                   "warmup_steps = 40\nupdates_per_step = 0.5\n"
                                   "[risk]\nd_model = 16\nheads = 2\nffn = 32\nbatch = 16\n"
                                   "min_per_buffer = 2\ntrain_every = 10\nbatches = 2\n");
}

std::string train_run(const std::string& name, const std::vector<std::string>& overrides) {
  TrainOptions o;
  o.config_path = small_config();
  o.out_dir = ::testing::TempDir() + "shield_" + name;
  fs::remove_all(o.out_dir);
  o.quiet = true;
  o.overrides = overrides;
  train(o);
  return o.out_dir;
}

// Every tensor of a checkpoint's networks, flattened into one.
torch::Tensor weights(const std::string& dir) {
  torch::serialize::InputArchive in, sac, actor, critic;
  load_archive(in, dir + "/checkpoint.pt");
  in.read("sac", sac);
  std::vector<torch::Tensor> all;
  for (const char* k : {"actor", "critic"}) {
    torch::serialize::InputArchive a;
    sac.read(k, a);
    std::function<void(torch::serialize::InputArchive&)> collect =
        [&](torch::serialize::InputArchive& x) {
          for (const auto& key : x.keys()) {
            torch::Tensor t;
            torch::serialize::InputArchive sub;
            if (x.try_read(key, t))
              all.push_back(t.reshape({-1}));
            else if (x.try_read(key, sub))
              collect(sub);
          }
        };
    collect(a);
  }
  return torch::cat(all);
}

std::vector<std::string> rows_without(const std::string& dir,
                                      const std::vector<std::string>& skip) {
  const CsvTable t = read_csv(dir + "/metrics.csv");
  std::vector<std::string> out;
  for (const auto& r : t.rows) {
    std::string s;
    for (std::size_t c = 0; c < r.size(); ++c)
      if (std::find(skip.begin(), skip.end(), t.header[c]) == skip.end()) s += r[c] + ",";
    out.push_back(s);
  }
  return out;
}

// The risk rule with tau = 1 never replaces an action (every P <= 1) but runs the whole
// shield path (candidate windows, the batched forward pass, step_commands): the run must be
// the unshielded one bit for bit. The kinematic shield does change actions.
TEST(ShieldTraining, ShieldThatNeverActsReproducesTheUnshieldedRunBitForBit) {
  const std::string off = train_run("off", {});
  const std::string idle = train_run("idle", {"shield.mode=risk", "shield.risk_threshold=1"});
  EXPECT_TRUE(torch::equal(weights(off), weights(idle)));
  const std::vector<std::string> wall = {"wall_s", "steps_per_s"};
  EXPECT_EQ(rows_without(off, wall), rows_without(idle, wall));
  const CsvTable idle_log = read_csv(idle + "/metrics.csv");
  EXPECT_EQ(idle_log.rows.back()[idle_log.column("shield_rate")], "0");

  const std::string kin = train_run("kinematic", {"shield.mode=kinematic"});
  const CsvTable t = read_csv(kin + "/metrics.csv");
  double rate = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    rate += parse_csv_number(t, r, t.column("shield_rate"));
  EXPECT_GT(rate, 0.0);
  EXPECT_FALSE(torch::equal(weights(off), weights(kin)));
  // The shielded policy evaluates with its shield and reports the rate.
  EvalOptions e;
  e.run_dir = kin;
  e.seeds = 1;
  e.steps = 200;
  const EvalReport rep = evaluate(e);
  EXPECT_GE(rep.metric("shield_rate").mean, 0.0);
  e.run_dir = off;
  e.overrides = {"shield.mode=kinematic"};  // a test-time shield on an unshielded policy
  EXPECT_GT(evaluate(e).metric("shield_rate").mean, 0.0);
}

TEST(ShieldTraining, OutcomeCreditChangesLearningOnlyWhenOn) {
  const std::string off = train_run("credit0", {});
  const std::string zero = train_run("credit00", {"reward.outcome_penalty=0"});
  const std::string on = train_run("credit10", {"reward.outcome_penalty=10"});
  EXPECT_TRUE(torch::equal(weights(off), weights(zero)));
  EXPECT_FALSE(torch::equal(weights(off), weights(on)));
}

// The risk rule of DecisionShield on a stub predictor that calls any accelerating last action
// risky: a risky full-throttle proposal becomes 0 (the strongest safe candidate), a braking one
// is kept, and with everything risky the lowest-risk candidate is applied.
TEST(ShieldTraining, RiskRulePicksTheStrongestSafeCandidateOfAStubPredictor) {
  sim::ScenarioConfig sc;
  sc.demand.profile = "none";
  sim::World world(sc, 1);
  const sim::MovementId m = sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight);
  const sim::VehicleId a = world.spawn({m, -25.0, 8.0});
  const sim::VehicleId b = world.spawn({m, -10.0, 5.0});
  constexpr int kHistory = 10, kState = 98;
  agents::TrajectoryLog log(kHistory, kState);
  std::vector<float> obs(2 * kState, 0.25f);
  log.append(a, obs.data(), 0.5f);  // a has one step of history, b none
  double floor = 0.0;               // P of a non-accelerating action
  std::int64_t seen_rows = 0;
  RiskModel stub = [&](const float* x, const bool* valid, std::int64_t n) {
    std::vector<float> p(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i) {
      const float last_action = x[(i * kHistory + kHistory - 1) * (kState + 1) + kState];
      EXPECT_TRUE(valid[i * kHistory + kHistory - 1]);
      p[static_cast<std::size_t>(i)] =
          last_action > 0.0f ? 0.9f : static_cast<float>(floor + 0.1 * last_action);
    }
    seen_rows += n;
    return p;
  };
  env::ShieldConfig cfg;
  cfg.mode = env::ShieldMode::kRisk;
  cfg.risk_threshold = 0.5;
  DecisionShield shield(cfg, 3.0, stub);
  shield.apply(world, {a, b}, obs.data(), {1.0f, -0.5f}, log, 1.0);
  // Both policy actions, then a's other candidates {0, -1.5, -3}; b's own P is below tau.
  EXPECT_EQ(seen_rows, 2 + 3);
  EXPECT_EQ(shield.commands()[0].kind, sim::Command::Kind::kAccel);
  EXPECT_EQ(shield.commands()[0].acc_mps2, 0.0);
  EXPECT_EQ(shield.recorded()[0], 0.0f);
  EXPECT_TRUE(shield.changed()[0]);
  EXPECT_EQ(shield.commands()[1].acc_mps2, -1.5);  // its own P = -0.05: kept
  EXPECT_EQ(shield.recorded()[1], -0.5f);
  EXPECT_FALSE(shield.changed()[1]);
  EXPECT_EQ(shield.interventions(), 1);
  EXPECT_EQ(shield.decisions(), 2);
  // Nothing at or below tau: the lowest P wins, the hardest braking (P = 0.7 - 0.1 = 0.6).
  floor = 0.7;
  shield.apply(world, {a}, obs.data(), {1.0f}, log, 1.0);
  EXPECT_EQ(shield.commands()[0].acc_mps2, -3.0);
  // Until the predictor has trained, the rule lets every action pass.
  shield.set_risk_ready(false);
  shield.apply(world, {a}, obs.data(), {1.0f}, log, 1.0);
  EXPECT_EQ(shield.commands()[0].acc_mps2, 3.0);
  EXPECT_FALSE(shield.changed()[0]);
}

// mode "both" on the scripted conflicting pair (South and West straight heading for the empty
// box together at full throttle, as in tests/env/shield_test.cpp): with a predictor that finds
// nothing risky the kinematic rule still holds one of them, and nobody collides.
TEST(ShieldTraining, BothHoldsOneOfAScriptedConflictingPair) {
  for (const bool shielded : {false, true}) {
    sim::ScenarioConfig sc;
    sc.demand.profile = "none";
    sim::World world(sc, 1);
    const sim::MovementId south = sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight);
    const sim::MovementId west = sim::movement_id(sim::Approach::kWest, sim::Turn::kStraight);
    const sim::ConflictZone& z = *world.layout().zone(south, west);
    const double west_ahead_m =
        0.5 * (z.other_begin_m + z.other_end_m) - 0.5 * (z.begin_m + z.end_m);
    world.spawn({south, -28.0, 8.0});
    world.spawn({west, -28.0 + west_ahead_m, 8.0});
    env::ShieldConfig cfg;
    cfg.mode = shielded ? env::ShieldMode::kBoth : env::ShieldMode::kOff;
    RiskModel never_risky = [](const float*, const bool*, std::int64_t n) {
      return std::vector<float>(static_cast<std::size_t>(n), 0.0f);
    };
    DecisionShield shield(cfg, 3.0, never_risky);
    // The kinematic rule is the safety layer, the last word in every sub-step.
    const std::unique_ptr<control::ZoneGuard> guard =
        make_kinematic_guard(cfg, control::ControlConfig{});
    ASSERT_EQ(guard != nullptr, shielded);
    sim::HeldCommands held;
    sim::CommandSource& last_word = guard ? static_cast<sim::CommandSource&>(*guard) : held;
    agents::TrajectoryLog log(10, 98);
    const std::vector<float> obs(2 * 98, 0.0f);
    int crossed = 0;
    for (int step = 0; step < 30; ++step) {
      std::vector<sim::VehicleId> ids;
      for (const sim::ObservedVehicle& v : world.vehicles())
        if (v.in_control_zone(sc.layout.control_distance_m)) ids.push_back(v.id);
      std::vector<float> full(ids.size(), 1.0f);
      sim::CommandSink sink = world.command_sink();
      if (shielded) {
        shield.add_interventions(guard->take_braked());
        shield.apply(world, ids, obs.data(), full, log, 1.0);
        for (std::size_t k = 0; k < ids.size(); ++k)
          sink.set(world.index_of(ids[k]), shield.commands()[k]);
      } else {
        for (sim::VehicleId id : ids) sink.set(world.index_of(id), sim::Command::accel(3.0));
      }
      world.advance_decision(last_word);
      crossed = static_cast<int>(world.events().crossed.size());
    }
    const auto collisions = world.events().collisions.size();
    if (shielded) {
      EXPECT_EQ(collisions, 0u);
      EXPECT_GE(shield.interventions(), 1);
      EXPECT_EQ(crossed, 2);
    } else {
      EXPECT_GE(collisions, 1u) << "the scripted pair is no real conflict";
    }
  }
}

TEST(ShieldTraining, ConfigRefusesAShieldThatCannotWork) {
  EXPECT_THROW(load_train_config("", {"variant=no-risk", "shield.mode=risk"}), ConfigError);
  EXPECT_THROW(load_train_config("", {"variant=no-risk", "shield.mode=both"}), ConfigError);
  EXPECT_NO_THROW(load_train_config("", {"variant=no-risk", "shield.mode=kinematic"}));
  EXPECT_THROW(load_train_config("", {"algorithm=wang", "shield.mode=kinematic"}), ConfigError);
  EXPECT_THROW(load_train_config("", {"algorithm=wang", "reward.outcome_penalty=5"}), ConfigError);
  EXPECT_THROW(load_train_config("", {"shield.mode=sometimes"}), ConfigError);
}

}  // namespace
}  // namespace sacrwb::experiment
