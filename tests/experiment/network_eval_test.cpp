// `eval` on a grid of intersections (docs/simulator.md, "Networks"): one controller per
// intersection, the network's totals as the metrics; a policy trained on one intersection runs
// unchanged at every intersection of a 2 x 2 grid.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/experiment/evaluate.h"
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
  // It moves traffic: a trip's delay far below the all-stop rule's on the same grid.
  EvalOptions fcfs = o;
  fcfs.run_dir.clear();
  fcfs.controller = "fcfs";
  EXPECT_LT(r.metric("trip_delay_s").mean, 0.5 * evaluate(fcfs).metric("trip_delay_s").mean);
}

TEST(NetworkEval, RefusesWhatRecordsOneIntersection) {
  EvalOptions o;
  o.controller = "fcfs";
  o.overrides = kTwoByTwo;
  o.steps = 10;
  o.record_series = true;
  EXPECT_THROW(evaluate(o), ConfigError);
  o.record_series = false;
  o.controller = "sumo:priority";
  EXPECT_THROW(evaluate(o), ConfigError);
}

}  // namespace
}  // namespace sacrwb::experiment
