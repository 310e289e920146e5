// Counterfactual risk labels (docs/training.md) and the predictor's ground-truth evaluation
// (docs/risk-eval.md): a branch is what the real world does with the same action, a scripted
// conflict is labelled both ways, the AUC and ECE helpers match hand-computed values, and the
// labels and the extended input train and evaluate end to end.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "branching.h"
#include "run_dirs.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/analyze.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
namespace {

using test_runs::deterministic_rows;
using test_runs::fresh_dir;

// A deterministic stand-in for the policy: each agent's action from its distance and speed.
std::vector<float> rule_policy(const float* obs, int n, int dim) {
  std::vector<float> a(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    a[k] = std::clamp(1.5f * obs[k * dim] - 1.2f * obs[k * dim + 1], -1.0f, 1.0f);
  return a;
}

TrainConfig training_config(const std::string& demand) {
  TrainConfig cfg;
  cfg.scenario.demand.profile = demand;
  cfg.scenario.world.mode = sim::WorldMode::kTraining;
  cfg.env.episode_steps = 200;
  cfg.validate();
  return cfg;
}

// A branch from a snapshot ends as the real world does when given the same actions: same
// outcome, same world state; the real world is untouched by the branch it spawned.
TEST(Counterfactual, BranchEqualsTheRealContinuationWithTheSameAction) {
  const TrainConfig cfg = training_config("high");
  TrainingEnv real(cfg, sim::BackendKind::kBuiltin), branch(cfg, sim::BackendKind::kBuiltin);
  const std::uint64_t seed = 77;
  real.reset(seed);
  branch.reset(seed);
  const int dim = real.obs_dim;
  const BranchPolicy policy = [dim](const float* obs, int n) { return rule_policy(obs, n, dim); };
  while (real.env.steps() < 40 || real.env.num_agents() < 2)
    real.step(policy(real.env.observations().data(), real.env.num_agents()));
  const std::vector<float> chosen = policy(real.env.observations().data(), real.env.num_agents());
  const TrainingEnv::Snapshot from = real.snapshot();
  const int agent = 1;
  const sim::VehicleId ego = real.env.agent_ids()[agent];
  for (float candidate : {-1.0f, 1.0f}) {
    const BranchOutcome b = run_branch(branch, from, agent, candidate, chosen, policy, 30);
    const auto& branch_world = dynamic_cast<const sim::World&>(branch.env.backend());
    // The same again on a freshly reset environment.
    TrainingEnv fresh(cfg, sim::BackendKind::kBuiltin);
    fresh.reset(seed);
    const BranchOutcome f = run_branch(fresh, from, agent, candidate, chosen, policy, 30);
    EXPECT_EQ(f.collision, b.collision);
    EXPECT_EQ(f.decisions, b.decisions);
    EXPECT_EQ(dynamic_cast<const sim::World&>(fresh.env.backend()).state_hash(),
              branch_world.state_hash());
    if (candidate != 1.0f) continue;
    // The real world, stepped by hand with the branch's actions.
    std::vector<float> actions = chosen;
    actions[agent] = candidate;
    BranchOutcome r;
    while (!r.known && r.decisions < 30) {
      if (r.decisions > 0) actions = policy(real.env.observations().data(), real.env.num_agents());
      const env::StepResult& step = real.step(actions);
      ++r.decisions;
      for (const env::Outcome& o : step.outcomes)
        if (o.id == ego) {
          r.known = true;
          r.collision = o.collision;
        }
    }
    EXPECT_EQ(r.known, b.known);
    EXPECT_EQ(r.collision, b.collision);
    EXPECT_EQ(r.decisions, b.decisions);
    EXPECT_EQ(dynamic_cast<const sim::World&>(real.env.backend()).state_hash(),
              branch_world.state_hash());
  }
}

// A resampled future keeps the present: with nothing left to arrive a branch from it is the
// branch from the snapshot itself; with traffic arriving, later arrivals differ, the same for
// the same seed.
TEST(Counterfactual, ResampledFutureKeepsThePresentAndRedrawsLaterArrivals) {
  for (const std::string demand : {"high", "none"}) {
    const TrainConfig cfg = training_config(demand);
    TrainingEnv real(cfg, sim::BackendKind::kBuiltin), branch(cfg, sim::BackendKind::kBuiltin);
    real.reset(5);
    branch.reset(5);
    auto& world = dynamic_cast<sim::World&>(real.env.backend());
    if (demand == "none") {  // a hand-placed pair: nothing else ever arrives
      world.spawn({sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight), -28.0, 8.0});
      world.spawn({sim::movement_id(sim::Approach::kWest, sim::Turn::kStraight), -27.0, 8.0});
    }
    const int dim = real.obs_dim;
    const BranchPolicy policy = [dim](const float* obs, int n) { return rule_policy(obs, n, dim); };
    const int warm = demand == "none" ? 1 : 20;
    for (int k = 0; k < 200 && (real.env.steps() < warm || real.env.num_agents() < 2); ++k)
      real.step(policy(real.env.observations().data(), real.env.num_agents()));
    ASSERT_GE(real.env.num_agents(), 2) << demand;
    const std::vector<float> chosen = policy(real.env.observations().data(), real.env.num_agents());
    const TrainingEnv::Snapshot from = real.snapshot();
    auto hash_after = [&](const TrainingEnv::Snapshot& s) {
      // Long enough for vehicles that arrive after the snapshot to reach the stop line.
      const auto& agents = s.env.agents;
      run_branch(branch, s, 0, -1.0f, chosen, policy, 1);
      for (int k = 0; k < 40 && !branch.env.done(); ++k)
        branch.step(policy(branch.env.observations().data(), branch.env.num_agents()));
      EXPECT_EQ(agents.size(), chosen.size());
      return dynamic_cast<const sim::World&>(branch.env.backend()).state_hash();
    };
    const std::uint64_t same = hash_after(from);
    const std::uint64_t resampled = hash_after(with_resampled_future(from, 3));
    EXPECT_EQ(hash_after(with_resampled_future(from, 3)), resampled) << demand;
    if (demand == "none")
      EXPECT_EQ(resampled, same);
    else
      EXPECT_NE(resampled, same);
  }
}

// Two controlled vehicles timed to meet in their shared zone at full acceleration: the ego's
// full acceleration is labelled a collision, its full braking (then the same policy) safe.
TEST(Counterfactual, ScriptedConflictLabelsBrakingSafeAndAcceleratingRisky) {
  TrainConfig cfg = training_config("none");
  TrainingEnv te(cfg, sim::BackendKind::kBuiltin), branch(cfg, sim::BackendKind::kBuiltin);
  te.reset(1);
  branch.reset(1);
  auto& world = dynamic_cast<sim::World&>(te.env.backend());
  const sim::MovementId south = sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight);
  const sim::MovementId west = sim::movement_id(sim::Approach::kWest, sim::Turn::kStraight);
  const sim::ConflictZone& z = *world.layout().zone(south, west);
  const double west_ahead_m = 0.5 * (z.other_begin_m + z.other_end_m) - 0.5 * (z.begin_m + z.end_m);
  const sim::VehicleId ego = world.spawn({south, -29.0, 8.0});
  world.spawn({west, -29.0 + west_ahead_m, 8.0});
  te.step({});  // the environment observes its two agents
  ASSERT_EQ(te.env.num_agents(), 2);
  const int agent = te.env.agent_ids()[0] == ego ? 0 : 1;
  // The policy keeps accelerating once the ego is committed: only the first action matters.
  const BranchPolicy full = [](const float*, int n) { return std::vector<float>(n, 1.0f); };
  const TrainingEnv::Snapshot from = te.snapshot();
  const std::vector<float> chosen(2, 1.0f);
  const BranchOutcome accelerate = run_branch(branch, from, agent, 1.0f, chosen, full, 30);
  EXPECT_TRUE(accelerate.known);
  EXPECT_TRUE(accelerate.collision) << "the scripted pair is no real conflict";
  const BranchOutcome brake = run_branch(branch, from, agent, -1.0f, chosen, full, 30);
  EXPECT_TRUE(brake.known);
  EXPECT_FALSE(brake.collision);
  // The simulated risk signal of the same scene: every future collides at full acceleration,
  // none with full braking (nothing else arrives, so the futures differ in nothing that
  // matters).
  EXPECT_EQ(simulated_risk(branch, from, agent, 1.0f, chosen, full, 30, 3, 11), 1.0);
  EXPECT_EQ(simulated_risk(branch, from, agent, -1.0f, chosen, full, 30, 3, 11), 0.0);
  EXPECT_THROW(simulated_risk(branch, from, agent, -1.0f, chosen, full, 30, 0, 11), Error);
}

TEST(Counterfactual, PickBranchAgentWeightsConflicts) {
  Rng rng(5, 1);
  std::vector<int> hits(3, 0);
  int none = 0;
  for (int i = 0; i < 20000; ++i) {
    const int k = pick_branch_agent({0, 1, 0}, 2.0, 4.0, rng);
    if (k < 0)
      ++none;
    else
      ++hits[k];
  }
  EXPECT_NEAR(none / 20000.0, 0.5, 0.02);
  // Weights 1 : 4 : 1 of the branched half.
  EXPECT_NEAR(hits[1] / 10000.0, 4.0 / 6.0, 0.03);
  EXPECT_NEAR(hits[0] / 10000.0, 1.0 / 6.0, 0.03);
  EXPECT_EQ(pick_branch_agent({}, 1.0, 4.0, rng), -1);
}

TEST(RiskEval, AucMatchesHandComputedValues) {
  // Positives 0.9, 0.4; negatives 0.8, 0.4, 0.1: pairs won 1 + 1 + 1 + 0.5 + 1 of 6.
  EXPECT_NEAR(roc_auc({0.9f, 0.8f, 0.4f, 0.4f, 0.1f}, {1, 0, 1, 0, 0}), 4.5 / 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(roc_auc({0.1f, 0.2f, 0.8f, 0.9f}, {0, 0, 1, 1}), 1.0);
  EXPECT_DOUBLE_EQ(roc_auc({0.1f, 0.2f, 0.8f, 0.9f}, {1, 1, 0, 0}), 0.0);
  EXPECT_DOUBLE_EQ(roc_auc({0.5f, 0.5f}, {1, 0}), 0.5);
  EXPECT_TRUE(std::isnan(roc_auc({0.5f, 0.7f}, {1, 1})));
  EXPECT_THROW(roc_auc({0.5f}, {1, 0}), Error);
}

TEST(RiskEval, EceMatchesHandComputedValues) {
  // Bin [0, 0.1): 0.05, 0.05 with labels 0, 1 -> |0.05 - 0.5| = 0.45, weight 2/5.
  // Bin [0.9, 1]: 0.95, 1.0, 0.9 with labels 1, 1, 0 -> |0.95 - 2/3|, weight 3/5.
  const Reliability r = reliability({0.05f, 0.05f, 0.95f, 1.0f, 0.9f}, {0, 1, 1, 1, 0}, 10);
  ASSERT_EQ(r.bins.size(), 10u);
  EXPECT_EQ(r.bins[0].count, 2);
  EXPECT_EQ(r.bins[9].count, 3);
  EXPECT_NEAR(r.bins[9].mean_p, 0.95, 1e-6);
  EXPECT_NEAR(r.bins[9].collision_share, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.ece, 0.4 * 0.45 + 0.6 * (0.95 - 2.0 / 3.0), 1e-6);
  EXPECT_NEAR(reliability({0.3f, 0.3f}, {0, 1}, 10).ece, 0.2, 1e-6);
}

std::string small_config() {
  return test_runs::scratch_config("counterfactual_small",
                                   "[demand]\nprofile = \"high\"\n"
                                   "[episode]\nsteps = 80\n"
                                   "[train]\nepisodes = 2\ncheckpoint_every = 1\n"
                                   "[sac]\nhidden = 32\nbatch = 32\nreplay_capacity = 20000\n"
                                   "warmup_steps = 40\nupdates_per_step = 0.5\n"
                                   "[risk]\nd_model = 16\nheads = 2\nffn = 32\nbatch = 16\n"
                                   "min_per_buffer = 2\ntrain_every = 10\nbatches = 2\n");
}

std::string train_small(const std::string& name, const std::vector<std::string>& overrides,
                        std::int64_t episodes = 2) {
  TrainOptions o;
  o.config_path = small_config();
  o.out_dir = fresh_dir("counterfactual_" + name);
  o.quiet = true;
  o.overrides = overrides;
  o.overrides.push_back("train.episodes=" + std::to_string(episodes));
  train(o);
  return o.out_dir;
}

// The branch settings are not read with observed labels: the paper's training, bit for bit.
TEST(Counterfactual, ObservedLabelsIgnoreTheBranchSettings) {
  const std::string plain = train_small("plain", {});
  const std::string set =
      train_small("observed", {"risk.labels=observed", "risk.candidates=3", "risk.branch_every=1"});
  EXPECT_EQ(deterministic_rows(plain), deterministic_rows(set));
}

// Counterfactual labels with the extended input train, resume bit for bit, and evaluate.
TEST(Counterfactual, TrainsResumesAndEvaluates) {
  const std::vector<std::string> cf = {"risk.labels=counterfactual", "risk.input=extended"};
  const std::string full = train_small("cf_full", cf, 2);
  const std::string part = train_small("cf_part", cf, 1);
  test_runs::resume_run(part, 2);
  EXPECT_EQ(deterministic_rows(full), deterministic_rows(part));
  const std::vector<std::string> observed = deterministic_rows(train_small("cf_obs", {}, 2));
  EXPECT_NE(deterministic_rows(full), observed);

  RiskEvalOptions o;
  o.episodes = 1;
  o.steps = 80;
  const RiskEvalReport r = analyze_risk_eval(full, o);
  EXPECT_GT(r.situations, 10);
  EXPECT_LE(r.decisive_situations, r.situations);
  std::ifstream in(r.json_path);
  std::stringstream text;
  text << in.rdbuf();
  for (const char* key : {"\"auc\"", "\"safe_ranked_lower\"", "\"ece\"", "\"decisive_situations\""})
    EXPECT_NE(text.str().find(key), std::string::npos) << key;
  if (r.decisive_situations > 0) {
    EXPECT_GE(r.safe_ranked_lower, 0.0);
    EXPECT_LE(r.safe_ranked_lower, 1.0);
    EXPECT_GE(r.ece, 0.0);
    EXPECT_EQ(r.sensitivity.size(), 13u);
    // Each decisive situation has both kinds, so each has an AUC of its own.
    EXPECT_GE(r.within_auc, 0.0);
    EXPECT_LE(r.within_auc, 1.0);
    EXPECT_LE(r.safe_ranked_lower_ci.lo, r.safe_ranked_lower_ci.hi);
    EXPECT_LE(r.within_auc_ci.lo, r.within_auc_ci.hi);
    ASSERT_EQ(r.scorers.size(), 4u);
    EXPECT_EQ(r.scorers[0].name, "random_pick");
    EXPECT_DOUBLE_EQ(r.scorers[0].within_auc, 0.5);
    for (const char* key :
         {"\"within_auc\"", "\"safe_ranked_lower_lo\"", "\"nearest_policy_action_within_auc_hi\""})
      EXPECT_NE(text.str().find(key), std::string::npos) << key;
  }
  EXPECT_TRUE(std::isnan(r.oracle_auc));
  // The oracle's branches leave the evaluation itself as it was.
  o.resamples = 2;
  o.resample_speed_sd_mps = 0.2;
  o.out_dir = fresh_dir("cf_oracle");
  const RiskEvalReport with = analyze_risk_eval(full, o);
  EXPECT_EQ(with.situations, r.situations);
  EXPECT_EQ(with.decisive_situations, r.decisive_situations);
  EXPECT_EQ(with.auc, r.auc);
  if (with.decisive_situations > 0) {
    EXPECT_GE(with.outcome_agreement, 0.0);
    EXPECT_LE(with.outcome_agreement, 1.0);
    EXPECT_GE(with.oracle_safe_ranked_lower, 0.0);
    EXPECT_LE(with.oracle_safe_ranked_lower, 1.0);
  }
  // The kinematic scorer and the fit-on-half ceiling come as scorers of their own.
  RiskEvalOptions more;
  more.episodes = 2;
  more.steps = 80;
  more.kinematic = true;
  more.fit_half_steps = 20;
  more.bootstrap = 50;
  more.progress = false;
  more.out_dir = fresh_dir("cf_more");
  const RiskEvalReport m = analyze_risk_eval(full, more);
  std::vector<std::string> names;
  for (const auto& sc : m.scorers) names.push_back(sc.name);
  EXPECT_NE(std::find(names.begin(), names.end(), "kinematic"), names.end());
  EXPECT_EQ(m.fit_half_situations + m.fit_half_test_situations, m.decisive_situations);
  if (m.fit_half_situations > 0 && m.fit_half_test_situations > 0) {
    EXPECT_EQ(names.back(), "fit_on_half");
    EXPECT_GE(m.fit_half_train_auc, 0.0);
    EXPECT_LE(m.fit_half_train_auc, 1.0);
  }
  o.resample_speed_sd_mps = -1;
  EXPECT_THROW(analyze_risk_eval(full, o), ConfigError);
  o.resample_speed_sd_mps = 0;
  o.fit_half_steps = -1;
  EXPECT_THROW(analyze_risk_eval(full, o), ConfigError);
}

// The simulated risk signal replaces the predictor's P in the reward, and resumes bit for bit.
TEST(Counterfactual, SimulatedRiskSignalChangesLearningAndResumesBitIdentically) {
  const std::vector<std::string> sim = {"risk.signal=simulated", "risk.signal_futures=2",
                                        "risk.branch_horizon=8"};
  const std::string full = train_small("signal_full", sim, 2);
  const std::string part = train_small("signal_part", sim, 1);
  test_runs::resume_run(part, 2);
  EXPECT_EQ(deterministic_rows(full), deterministic_rows(part));
  EXPECT_NE(deterministic_rows(full), deterministic_rows(train_small("signal_predictor", {}, 2)));
  EXPECT_THROW(load_train_config("", {"variant=no-risk", "risk.signal=simulated"}), ConfigError);
  EXPECT_THROW(load_train_config("", {"risk.signal=oracle"}), ConfigError);
  EXPECT_THROW(load_train_config("", {"risk.signal_futures=0"}), ConfigError);
}

TEST(Counterfactual, ConfigRefusesLabelsWithoutAPredictorOrWithTheHeuristic) {
  EXPECT_THROW(load_train_config("", {"variant=no-risk", "risk.labels=counterfactual"}),
               ConfigError);
  EXPECT_THROW(
      load_train_config("", {"risk.labels=counterfactual", "risk.braking_augmentation=true"}),
      ConfigError);
  EXPECT_THROW(load_train_config("", {"risk.input=wide"}), ConfigError);
}

}  // namespace
}  // namespace sacrwb::experiment
