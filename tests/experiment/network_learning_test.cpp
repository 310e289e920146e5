// Learned policies on a grid of intersections (docs/simulator.md, "Networks"): `eval` runs one
// controller per intersection with the network's totals as the metrics, a policy trained on one
// intersection runs unchanged on a 2 x 2 grid, and `train` learns on a grid (one policy shared
// by the agents of every intersection) and resumes bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "run_dirs.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/experiment/analyze.h"
#include "sacrwb/experiment/compare.h"
#include "sacrwb/experiment/evaluate.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/network.h"

namespace sacrwb::experiment {
namespace {

const std::vector<std::string> kTwoByTwo = {"network.rows=2", "network.cols=2"};

// eval's episode is the network of the episode's seed with one controller per intersection: the
// same figures as running that network directly.
TEST(NetworkEval, RuleControllerEpisodeIsTheNetworkOfTheEpisodeSeed) {
  EvalOptions o;
  o.controller = "fcfs";
  o.overrides = kTwoByTwo;
  o.seeds = 1;
  o.episodes = 1;
  o.steps = 300;
  const EvalReport r = evaluate(o);

  TrainConfig cfg = load_train_config("", kTwoByTwo);
  cfg.scenario.world.mode = sim::WorldMode::kTest;
  cfg.scenario.world.warmup_s = 0;
  sim::Network network(cfg.scenario, derive_seed(1001, 0));
  control::EpisodeOptions opt;
  opt.decision_steps = 300;
  const sim::NetworkMetrics m =
      control::run_network_episode(
          network, [&] { return control::make_rule_controller("fcfs", cfg.control); },
          cfg.control.human, opt)
          .metrics;
  EXPECT_EQ(r.crossed, m.totals.crossed);
  EXPECT_DOUBLE_EQ(r.metric("travel_time_s").mean, m.travel_time_s);
  EXPECT_DOUBLE_EQ(r.metric("crossings").mean, static_cast<double>(m.crossings));
  EXPECT_DOUBLE_EQ(r.metric("delay_s").mean, m.totals.delay_s);
  // Trips that cross two intersections are one trip in the totals and two crossings.
  EXPECT_GT(m.crossings, m.totals.crossed);
  EXPECT_GT(m.hops_per_trip, 1.2);
}

// The shipped learned manager, trained on one intersection, drives every intersection of a
// 2 x 2 grid as it is (each agent observes its own intersection) and keeps it collision-free.
TEST(NetworkEval, PolicyTrainedOnOneIntersectionRunsUnchangedOnTwoByTwo) {
  const std::string dir = std::string(SACRWB_SOURCE_DIR) + "/models/safe-sac";
  ASSERT_EQ(load_train_config(dir + "/config.toml", {}).scenario.network.nodes(), 1);
  EvalOptions o;
  o.run_dir = dir;
  o.overrides = kTwoByTwo;
  o.seeds = 1;
  o.episodes = 1;
  o.steps = 400;
  const EvalReport r = evaluate(o);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.crossed, 150);
  EXPECT_GT(r.metric("crossings").mean, 1.5 * static_cast<double>(r.crossed));
  EXPECT_EQ(r.metric("backlog").mean, 0);
  // On two threads (one row each; the policy commands the intersections one at a time) the
  // same figures.
  EvalOptions threaded = o;
  threaded.overrides.push_back("network.threads=2");
  const EvalReport t = evaluate(threaded);
  EXPECT_EQ(t.crossed, r.crossed);
  EXPECT_EQ(t.metric("trip_delay_s").mean, r.metric("trip_delay_s").mean);
  EXPECT_EQ(t.metric("crossings").mean, r.metric("crossings").mean);
  // It moves traffic: a trip's delay far below the all-stop rule's on the same grid.
  EvalOptions fcfs = o;
  fcfs.run_dir.clear();
  fcfs.controller = "fcfs";
  EXPECT_LT(r.metric("trip_delay_s").mean, 0.5 * evaluate(fcfs).metric("trip_delay_s").mean);
}

// Every episode of a grid is a network made anew: a learned controller that kept observing
// through the first episode's layout read freed memory from the second on (its figures then
// changed from run to run). Each episode of a two-episode eval is the episode run alone.
TEST(NetworkEval, LearnedPolicyEpisodesAreTheEpisodesRunAlone) {
  const std::string dir = std::string(SACRWB_SOURCE_DIR) + "/models/safe-sac";
  EvalOptions o;
  o.run_dir = dir;
  o.overrides = kTwoByTwo;
  o.seeds = 1;
  o.episodes = 2;
  o.steps = 200;
  const EvalReport r = evaluate(o);

  TrainConfig cfg = load_train_config(dir + "/config.toml", kTwoByTwo);
  cfg.scenario.world.mode = sim::WorldMode::kTest;
  cfg.scenario.world.warmup_s = 0;
  double delay_sum = 0;
  for (std::uint64_t e = 0; e < 2; ++e) {
    sim::Network network(cfg.scenario, derive_seed(1001, e));
    control::EpisodeOptions opt;
    opt.decision_steps = 200;
    delay_sum +=
        control::run_network_episode(
            network, [&] { return load_policy_controller(dir, cfg); }, cfg.control.human, opt)
            .metrics.totals.delay_s;
  }
  EXPECT_DOUBLE_EQ(r.metric("delay_s").mean, delay_sum / 2);
}

TEST(NetworkEval, RefusesWhatRecordsOneIntersection) {
  EvalOptions o;
  o.controller = "fcfs";
  o.overrides = kTwoByTwo;
  o.steps = 10;
  o.record_series = true;
  EXPECT_THROW(evaluate(o), ConfigError);
}

// compare.networks evaluates every controller and run on each grid; table.csv says which, and
// carries the network's travel time where there is a network.
TEST(NetworkEval, CompareEvaluatesEveryEntryOnEachNetwork) {
  const std::string out = test_runs::fresh_dir("compare_networks");
  const std::string cfg = ::testing::TempDir() + "compare_networks.toml";
  std::ofstream(cfg) << "[compare]\ncontrollers = \"fcfs\"\n"
                     << "runs = \"manager=" << SACRWB_SOURCE_DIR << "/models/safe-sac\"\n"
                     << "layouts = \"dedicated\"\nidm = \"paper\"\nnetworks = \"1x1,1x2\"\n"
                        "demands = \"medium\"\nseeds = 1\nepisodes = 1\nsteps = 150\n"
                        "min_crossed = 0\nramp = false\n";
  CompareOptions o;
  o.config_path = cfg;
  o.out_dir = out;
  o.quiet = true;
  const std::vector<CompareRow> rows = run_compare(o);
  ASSERT_EQ(rows.size(), 4u);
  const CsvTable t = read_csv(out + "/table.csv");
  ASSERT_EQ(t.rows.size(), 4u);
  const int network = t.column("network"), travel = t.column("travel_time_s");
  ASSERT_GE(network, 0);
  ASSERT_GE(travel, 0);
  EXPECT_EQ(t.rows[0][network], "1x1");
  EXPECT_EQ(t.rows[0][travel], "");
  EXPECT_EQ(t.rows[3][network], "1x2");
  EXPECT_EQ(t.rows[3][t.column("controller")], "manager");
  EXPECT_GT(std::stod(t.rows[3][travel]), 10.0);

  o.overrides = {"compare.networks=4by4"};
  try {
    run_compare(o);
    ADD_FAILURE() << "4by4 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("compare.networks"), std::string::npos) << e.what();
  }
}

// The learned manager on a 2 x 2 grid, behind a safety layer per intersection.
std::string grid_manager_config() {
  return test_runs::scratch_config("grid_manager",
                                   "algorithm = \"safe-sac\"\nvariant = \"no-risk\"\n"
                                   "[obs]\nmanager_features = true\n"
                                   "[reward]\nlambda_eff = 0\nlambda_risk = 0\nlambda_safe = 0\n"
                                   "lambda_delay = 1\nlambda_social = 1\nlambda_override = 1\n"
                                   "[network]\nrows = 2\ncols = 2\n"
                                   "[world]\nrv_rate = 0.5\n"
                                   "[episode]\nsteps = 60\n"
                                   "[train]\nepisodes = 4\ncheckpoint_every = 2\n"
                                   "[sac]\nhidden = 32\nbatch = 32\nreplay_capacity = 20000\n"
                                   "warmup_steps = 40\nupdates_per_step = 1.0\n");
}

TEST(NetworkTraining, ManagerTrainsOnTwoByTwoAndResumesBitIdentically) {
  const std::string full = test_runs::trained_run(grid_manager_config(), "grid_full", 4);
  const std::string part = test_runs::trained_run(grid_manager_config(), "grid_part", 2);
  test_runs::resume_run(part, 4);
  const std::vector<std::string> rows = test_runs::deterministic_rows(full);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows, test_runs::deterministic_rows(part));
  // Four intersections' agents: well over twice the transitions of one intersection's run,
  // and the layers overrode some proposals.
  auto sum = [](const std::string& dir, const char* column, std::size_t n) {
    const CsvTable t = read_csv(dir + "/metrics.csv");
    double total = 0;
    for (std::size_t i = 0; i < n && i < t.rows.size(); ++i)
      total += std::stod(t.rows[i][t.column(column)]);
    return total;
  };
  TrainOptions one;
  one.config_path = grid_manager_config();
  one.out_dir = test_runs::fresh_dir("grid_one");
  one.quiet = true;
  one.overrides = {"train.episodes=4", "network.rows=1", "network.cols=1"};
  train(one);
  EXPECT_GT(sum(full, "transitions", 4), 2.5 * sum(one.out_dir, "transitions", 4));
  EXPECT_GT(sum(full, "shield_rate", 4), 0.0);
  // The trained run evaluates on the grid it trained on.
  EvalOptions e;
  e.run_dir = full;
  e.seeds = 1;
  e.episodes = 1;
  e.steps = 100;
  EXPECT_GT(evaluate(e).metric("crossings").mean, 20.0);
}

// SAC-RWB (with its risk predictor) trains on a grid too; risk-eval, which branches one world,
// judges the run's predictor on one intersection.
TEST(NetworkTraining, SacRwbTrainsOnAGridAndItsPredictorIsJudgedOnOneIntersection) {
  TrainOptions o;
  o.out_dir = test_runs::fresh_dir("grid_sac_rwb");
  o.quiet = true;
  o.overrides = {"network.rows=2", "network.cols=2", "train.episodes=2", "episode.steps=60",
                 "sac.warmup_steps=40", "sac.hidden=32", "sac.batch=32", "risk.batch=16",
                 "risk.train_every=10",
                 // The predictor trains as soon as each buffer holds a few windows: the second
                 // episode's collisions give them.
                 "risk.min_per_buffer=8"};
  const TrainSummary s = train(o);
  EXPECT_EQ(s.episodes, 2);
  EXPECT_GT(s.updates, 0);  // past the warm-up: SAC updated
  // Both episodes moved traffic through the grid, and the predictor trained on its windows.
  const TrainingLog log = read_training_log(o.out_dir + "/metrics.csv");
  ASSERT_EQ(log.episodes.size(), 2u);
  for (const EpisodeRecord& ep : log.episodes) EXPECT_GT(ep.crossed, 0) << ep.episode;
  const EpisodeRecord& last = log.episodes.back();
  ASSERT_TRUE(last.risk_loss.has_value());
  EXPECT_TRUE(std::isfinite(*last.risk_loss));
  EXPECT_GT(*last.risk_loss, 0.0);
  RiskEvalOptions e;
  e.episodes = 1;
  e.steps = 60;
  e.progress = false;
  const RiskEvalReport r = analyze_risk_eval(o.out_dir, e);
  EXPECT_EQ(r.episodes, 1);
  EXPECT_GT(r.situations, 0);
  // Some branched situation was decisive (one candidate collides, another does not), each is
  // branched over the run's candidates (at least two), and the predictor scored every
  // (decisive situation, candidate): the reliability bins hold them all.
  EXPECT_GT(r.decisive_situations, 0);
  EXPECT_LE(r.decisive_situations, r.situations);
  EXPECT_GE(r.candidates, 2);
  std::int64_t scored = 0;
  for (const ReliabilityBin& b : r.bins) scored += b.count;
  EXPECT_EQ(scored, r.decisive_situations * r.candidates);
  EXPECT_GE(r.auc, 0.0);
  EXPECT_LE(r.auc, 1.0);
}

TEST(NetworkTraining, WhatWorksOnOneIntersectionOnlyIsRefusedWithTheKey) {
  for (const auto& [bad, key] : std::vector<std::pair<std::string, std::string>>{
           {"algorithm=wang", "algorithm"},
           {"shield.mode=risk", "shield.mode"},
           {"risk.labels=counterfactual", "risk.labels"},
       }) {
    TrainOptions o;
    o.out_dir = test_runs::fresh_dir("grid_bad");
    o.quiet = true;
    o.overrides = {"network.rows=2", "train.episodes=1", "episode.steps=5", bad};
    try {
      train(o);
      ADD_FAILURE() << bad << " trained on a grid";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace sacrwb::experiment
