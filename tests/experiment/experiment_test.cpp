#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "run_dirs.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/compare.h"
#include "sacrwb/experiment/evaluate.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {
namespace {

namespace fs = std::filesystem;
using test_runs::deterministic_rows;
using test_runs::fresh_dir;

std::string tiny_config() {
  return test_runs::scratch_config("tiny",
                                   "[episode]\nsteps = 60\n"
                                   "[train]\nepisodes = 4\ncheckpoint_every = 2\n"
                                   "[sac]\nhidden = 32\nbatch = 32\nreplay_capacity = 20000\n"
                                   "warmup_steps = 40\nupdates_per_step = 1.0\n");
}

TEST(Train, WritesConfigMetricsAndCheckpoint) {
  TrainOptions o;
  o.config_path = tiny_config();
  o.out_dir = fresh_dir("run_a");
  o.quiet = true;
  const TrainSummary s = train(o);
  EXPECT_EQ(s.episodes, 4);
  EXPECT_EQ(s.env_steps, 240);
  EXPECT_GT(s.updates, 100);
  EXPECT_TRUE(fs::exists(o.out_dir + "/config.toml"));
  EXPECT_TRUE(fs::exists(o.out_dir + "/checkpoint.pt"));
  const CsvTable t = read_csv(o.out_dir + "/metrics.csv");
  EXPECT_EQ(t.rows.size(), 4u);
  for (const char* col :
       {"episode", "env_steps", "wall_s", "reward_total", "reward_eff", "reward_risk",
        "reward_safe", "conflict_rate", "collision_rate_pct", "awt_s", "delay_s", "aql_veh",
        "critic_loss", "actor_loss", "alpha", "risk_loss", "risk_acc", "steps_per_s"})
    EXPECT_GE(t.column(col), 0) << col;
  // The same --out again is refused rather than overwritten.
  EXPECT_THROW(train(o), Error);
}

TEST(Train, ResumeContinuesTheSameRun) {
  TrainOptions full;
  full.config_path = tiny_config();
  full.out_dir = fresh_dir("run_full");
  full.quiet = true;
  train(full);

  TrainOptions part = full;
  part.out_dir = fresh_dir("run_part");
  part.overrides = {"train.episodes=2"};
  train(part);
  TrainOptions resume;
  resume.out_dir = part.out_dir;
  resume.resume = true;
  resume.quiet = true;
  resume.overrides = {"train.episodes=4"};
  train(resume);
  EXPECT_EQ(deterministic_rows(full.out_dir), deterministic_rows(part.out_dir));
}

TEST(Train, CorruptCheckpointIsAClearError) {
  TrainOptions o;
  o.config_path = tiny_config();
  o.out_dir = fresh_dir("run_corrupt");
  o.quiet = true;
  o.overrides = {"train.episodes=1"};
  train(o);
  std::ofstream(o.out_dir + "/checkpoint.pt") << "not a checkpoint";
  TrainOptions r;
  r.out_dir = o.out_dir;
  r.resume = true;
  r.quiet = true;
  try {
    train(r);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint.pt"), std::string::npos) << e.what();
  }
}

TEST(TrainConfig, ErrorsNameTheLine) {
  auto err = [](const std::string& text) {
    const std::string path = ::testing::TempDir() + "bad_train.toml";
    std::ofstream(path) << text;
    try {
      load_train_config(path, {});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("[sac]\nbatchsize = 3\n").find("bad_train.toml:2"), std::string::npos);
  EXPECT_NE(err("[sac]\n\nbatch = \"big\"\n").find("bad_train.toml:3"), std::string::npos);
  const std::string range = err("[sac]\ngamma = 1.5\n");
  EXPECT_NE(range.find("bad_train.toml:2"), std::string::npos) << range;
  EXPECT_NE(range.find("sac.gamma"), std::string::npos) << range;
  EXPECT_NE(range.find("[0.0, 1.0]"), std::string::npos) << range;
}

TEST(Blas, LibTorchRunsOnOpenBlas) {
  // scripts/setup.sh installs libopenblas0-pthread; without it LibTorch is about 4x slower.
  EXPECT_NE(check_blas(false).find("openblas"), std::string::npos) << check_blas(false);
}

TEST(Eval, IntervalsAndProtocol) {
  EXPECT_NEAR(student_t95(2), 4.303, 1e-3);
  EXPECT_NEAR(student_t95(1000), 1.96, 1e-3);
  const auto [lo, hi] = wilson95(0, 10);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 0.2775, 1e-3);
  const auto [lo2, hi2] = wilson95(50, 100);
  EXPECT_NEAR(lo2, 0.4038, 1e-3);
  EXPECT_NEAR(hi2, 0.5962, 1e-3);

  EvalOptions o;
  o.controller = "fcfs";
  o.seeds = 3;
  o.episodes = 1;
  o.steps = 200;
  const EvalReport r = evaluate(o);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.crossed, 100);
  bool has_awt = false;
  for (const auto& m : r.metrics)
    if (m.key == "awt_s") {
      has_awt = true;
      EXPECT_GT(m.ci95, 0.0);
    }
  EXPECT_TRUE(has_awt);
}

// Service ratios pool a seed's episodes before the ratio: with one seed the reported mean is
// exactly the ratio of the pooled counts (a mean of per-episode ratios would differ).
TEST(Eval, ServicePoolsCountsOverEpisodesAndFreeFlowIsNearlyFullyServed) {
  EvalOptions o;
  o.controller = "fcfs";
  o.demand = "low";
  o.seeds = 1;
  o.episodes = 3;
  o.steps = 400;
  const EvalReport r = evaluate(o);
  ASSERT_GT(r.by_movement.total_arrived(), 100);
  EXPECT_DOUBLE_EQ(r.metric("service").mean, r.by_movement.service());
  EXPECT_DOUBLE_EQ(r.metric("min_movement_service").mean, r.by_movement.min_movement_service());
  // Vehicles still approaching at each episode's end are not yet served, but nearly all are.
  EXPECT_LT(r.by_movement.service(), 1.0);
  EXPECT_GT(r.by_movement.service(), 0.9);
  EXPECT_GT(r.by_movement.min_movement_service(), 0.8);
  EXPECT_EQ(r.long_wait_episodes, 0);
  EXPECT_EQ(long_wait_warning(r), "");
  EXPECT_EQ(r.collisions_controlled + r.collisions_human, r.collisions);

  // Two seeds: the mean over seeds of each seed's pooled ratio, still within [0, 1].
  o.seeds = 2;
  const EvalReport two = evaluate(o);
  const MetricSummary& mms = two.metric("min_movement_service");
  EXPECT_GE(mms.mean, 0.0);
  EXPECT_LE(mms.mean, 1.0);
  EXPECT_GE(two.by_movement.total_arrived(), r.by_movement.total_arrived());
}

// More demand than a lane can take in: every episode ends with a backlog waiting for minutes,
// and the evaluation says so once, on stderr, with the count and the longest wait.
TEST(Eval, WarnsOnceWhenEpisodesEndWithLongWaits) {
  EvalOptions o;
  o.controller = "fcfs";
  o.demand = "high";
  o.overrides = {"demand.scale=4"};
  o.seeds = 1;
  o.episodes = 2;
  o.steps = 300;
  ::testing::internal::CaptureStderr();
  const EvalReport r = evaluate(o);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.long_wait_episodes, 2);
  EXPECT_GT(r.long_waits, 0);
  EXPECT_GT(r.longest_wait_s, sim::kLongWait_s);
  EXPECT_LT(r.by_movement.service(), 0.9);
  const std::string warning = long_wait_warning(r);
  EXPECT_NE(warning.find("2 of 2 episodes"), std::string::npos) << warning;
  EXPECT_NE(warning.find(std::to_string(r.long_waits) + " such vehicles"), std::string::npos)
      << warning;
  std::size_t count = 0;
  for (auto at = err.find("warning: eval"); at != std::string::npos;
       at = err.find("warning: eval", at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << err;
  EXPECT_NE(err.find(warning + " [demand.scale=4]"), std::string::npos) << err;
  // The backlog counts in delay_s (from each vehicle's scheduled arrival), in neither split.
  EXPECT_GT(r.metric("delay_s").mean, 60.0);
  EXPECT_NE(r.metric("delay_s").mean, r.metric("delay_controlled_s").mean);
  EXPECT_EQ(r.metric("delay_human_s").mean, 0.0);
}

TEST(Eval, MinCrossedAddsRoundsAndSeriesFollowsTheRamp) {
  EvalOptions o;
  o.controller = "fcfs";
  o.seeds = 2;
  o.episodes = 1;
  o.steps = 150;
  const EvalReport base = evaluate(o);
  o.min_crossed = 3 * base.crossed;
  const EvalReport more = evaluate(o);
  EXPECT_GE(more.crossed, o.min_crossed);
  EXPECT_GT(more.episodes, 1);
  // The first round is the same episodes as before: rounds only add.
  EXPECT_GT(more.crossed, base.crossed);

  o.min_crossed = 0;
  o.demand = "ramp";
  o.record_series = true;
  o.steps = 400;
  const EvalReport ramp = evaluate(o);
  ASSERT_EQ(ramp.series.size(), 400u);
  EXPECT_DOUBLE_EQ(ramp.series.front().t_s, 1.0);
  EXPECT_DOUBLE_EQ(ramp.series.back().t_s, 400.0);
  EXPECT_LT(ramp.series[10].demand_vph, ramp.series[390].demand_vph);
  EXPECT_NEAR(ramp.series.back().awt_s, ramp.metric("awt_s").mean, 1e-9);
  double queue = 0;
  for (const auto& p : ramp.series) queue += p.queue_veh;
  EXPECT_GT(queue, 0.0);
  EXPECT_THROW(ramp.metric("no_such_metric"), Error);
}

TEST(Compare, TableRowsPerScenarioAndRunsOnlyOnTheirOwnLayout) {
  const std::string run_dir = fresh_dir("compare_run");
  TrainOptions t;
  t.config_path = tiny_config();
  t.out_dir = run_dir;
  t.overrides = {"variant=no-risk", "train.episodes=1"};
  t.quiet = true;
  train(t);
  const std::string out = fresh_dir("compare_out");
  CompareOptions o;
  o.out_dir = out;
  o.jobs = 2;
  o.quiet = true;
  o.overrides = {"compare.controllers=fcfs,idm",
                 "compare.runs=sac=" + run_dir + ",sac-k=" + run_dir + "@shield.mode=kinematic",
                 "compare.layouts=dedicated,shared",
                 "compare.idm=paper",
                 "compare.demands=low",
                 "compare.seeds=2",
                 "compare.episodes=1",
                 "compare.steps=120",
                 "compare.min_crossed=150",
                 "compare.ramp_episodes=1"};
  const auto rows = run_compare(o);
  // 2 layouts x (fcfs, idm) + the run twice (without and behind a test-time shield) on its own
  // (dedicated) layout, + 4 ramp series.
  ASSERT_EQ(rows.size(), 6u + 4u);
  const CsvTable table = read_csv(out + "/table.csv");
  ASSERT_EQ(table.rows.size(), 6u);
  const int controller = table.column("controller"), layout = table.column("layout");
  const int crossed = table.column("crossed"), lo = table.column("cr_lo_pct");
  ASSERT_GE(controller, 0);
  ASSERT_GE(lo, 0);
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    EXPECT_GE(parse_csv_number(table, i, crossed), 150) << i;
    if (table.rows[i][controller] == "sac") {
      EXPECT_EQ(table.rows[i][layout], "dedicated");
      EXPECT_EQ(table.rows[i][table.column("shield_rate")], "0");
    }
    if (table.rows[i][controller] == "sac-k") {
      EXPECT_FALSE(table.rows[i][table.column("shield_rate")].empty());
    }
    if (table.rows[i][controller] == "fcfs") {
      EXPECT_TRUE(table.rows[i][table.column("shield_rate")].empty());
    }
  }
  EXPECT_TRUE(fs::exists(out + "/ramp/fcfs.csv"));
  EXPECT_EQ(read_csv(out + "/ramp/sac.csv").rows.size(), 120u);
  std::ifstream md(out + "/table.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("### shared layout, paper IDM, low demand"), std::string::npos);
  EXPECT_NE(text.str().find("| sac |"), std::string::npos);

  o.overrides.push_back("compare.runs=sac=" + run_dir + "@shield.mode=sometimes");
  EXPECT_THROW(run_compare(o), ConfigError);
  o.overrides.push_back("compare.runs=sac=" + run_dir);
  o.overrides.push_back("compare.controllers=fcfs,teleport");
  EXPECT_THROW(run_compare(o), ConfigError);
}

// The drivers and the demand's scale are scenario axes too: every drivers x scale cell, the
// scale multiplying the demand, each labelled in table.csv and in table.md's headings.
TEST(Compare, DriversAndDemandScalesAreScenarioAxes) {
  const std::string out = fresh_dir("compare_drivers_scales");
  CompareOptions o;
  o.out_dir = out;
  o.quiet = true;
  o.overrides = {"compare.controllers=aim",     "compare.layouts=dedicated",
                 "compare.idm=paper",           "compare.rv_rates=0.5",
                 "compare.demands=medium",      "compare.drivers=identical,heterogeneous",
                 "compare.demand_scales=1,1.5", "compare.seeds=2",
                 "compare.episodes=1",          "compare.steps=300",
                 "compare.min_crossed=0",       "compare.ramp=false"};
  const auto rows = run_compare(o);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].drivers, "identical");
  EXPECT_EQ(rows[0].demand_scale, "1");
  EXPECT_EQ(rows[1].drivers, "identical");
  EXPECT_EQ(rows[1].demand_scale, "1.5");
  EXPECT_EQ(rows[2].drivers, "heterogeneous");
  EXPECT_NEAR(rows[1].report.demand_vph, 1.5 * rows[0].report.demand_vph, 1e-6);
  EXPECT_GT(rows[1].report.metric("arrived").mean, 1.2 * rows[0].report.metric("arrived").mean);
  // Heterogeneous drivers draw other traits: the human drivers' delay is another.
  EXPECT_NE(rows[0].report.metric("delay_human_s").mean,
            rows[2].report.metric("delay_human_s").mean);
  const CsvTable table = read_csv(out + "/table.csv");
  ASSERT_GE(table.column("drivers"), 0);
  ASSERT_GE(table.column("demand_scale"), 0);
  EXPECT_EQ(table.rows[3][table.column("drivers")], "heterogeneous");
  EXPECT_EQ(table.rows[3][table.column("demand_scale")], "1.5");
  std::ifstream md(out + "/table.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("heterogeneous drivers, medium x 1.5 demand"), std::string::npos) << text;
  for (const char* bad : {"compare.drivers=bold", "compare.demand_scales=0",
                          "compare.demand_scales=1,1", "compare.demand_scales="}) {
    CompareOptions b = o;
    b.overrides.push_back(bad);
    try {
      (void)run_compare(b);
      FAIL() << bad;
    } catch (const ConfigError& e) {
      const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
      EXPECT_EQ(e.key(), key) << e.what();
    }
  }
}

// Mixed traffic is a scenario axis: one table section per rv_rate (fully automated keeps the
// old heading), and human drivers in the mix change what the controller achieves.
TEST(Compare, RvRatesAreAScenarioAxis) {
  const std::string out = fresh_dir("compare_rv");
  CompareOptions o;
  o.out_dir = out;
  o.quiet = true;
  o.overrides = {"compare.controllers=fcfs", "compare.layouts=dedicated", "compare.idm=paper",
                 "compare.rv_rates=0.5,1",   "compare.demands=medium",    "compare.seeds=2",
                 "compare.episodes=1",       "compare.steps=300",         "compare.min_crossed=0",
                 "compare.ramp=false"};
  const auto rows = run_compare(o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].rv_rate, "0.5");
  EXPECT_EQ(rows[1].rv_rate, "1");
  // Human drivers stop at the line; fcfs's automated vehicles stop too, but queue differently.
  EXPECT_NE(rows[0].report.metric("delay_s").mean, rows[1].report.metric("delay_s").mean);
  // Only the mixed scenario has human drivers to measure.
  EXPECT_GT(rows[0].report.metric("delay_human_s").mean, 0.0);
  EXPECT_EQ(rows[1].report.metric("delay_human_s").mean, 0.0);
  const CsvTable table = read_csv(out + "/table.csv");
  ASSERT_GE(table.column("rv_rate"), 0);
  EXPECT_EQ(table.rows[0][table.column("rv_rate")], "0.5");
  for (const char* col :
       {"delay_s", "delay_crossed_s", "delay_human_s", "delay_controlled_s", "min_movement_service",
        "service", "collisions_controlled", "collisions_human"})
    ASSERT_GE(table.column(col), 0) << col;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    EXPECT_EQ(parse_csv_number(table, r, table.column("collisions_controlled")) +
                  parse_csv_number(table, r, table.column("collisions_human")),
              parse_csv_number(table, r, table.column("collisions")))
        << r;
    // table.csv holds 10 significant digits.
    EXPECT_NEAR(parse_csv_number(table, r, table.column("min_movement_service")),
                rows[r].report.by_movement.min_movement_service(), 1e-8);
    EXPECT_NEAR(parse_csv_number(table, r, table.column("delay_crossed_s")),
                rows[r].report.metric("delay_crossed_s").mean, 1e-6);
  }
  std::ifstream md(out + "/table.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("### dedicated layout, paper IDM, rv_rate 0.5, medium demand"),
            std::string::npos)
      << text.str();
  EXPECT_NE(text.str().find("### dedicated layout, paper IDM, medium demand"), std::string::npos);

  for (const char* bad : {"compare.rv_rates=1.5", "compare.rv_rates=half", "compare.rv_rates="}) {
    CompareOptions b = o;
    b.overrides.push_back(bad);
    EXPECT_THROW(run_compare(b), ConfigError) << bad;
  }
}

TEST(Train, WangBaselineTrainsResumesAndEvaluates) {
  TrainOptions full;
  full.config_path = tiny_config();
  full.out_dir = fresh_dir("run_wang_full");
  full.quiet = true;
  full.overrides = {"algorithm=wang", "dqn.warmup_steps=40", "dqn.hidden=32", "dqn.batch=32"};
  train(full);
  TrainOptions part = full;
  part.out_dir = fresh_dir("run_wang_part");
  part.overrides.push_back("train.episodes=2");
  train(part);
  TrainOptions resume;
  resume.out_dir = part.out_dir;
  resume.resume = true;
  resume.quiet = true;
  resume.overrides = {"train.episodes=4"};
  train(resume);
  EXPECT_EQ(deterministic_rows(full.out_dir), deterministic_rows(part.out_dir));
  EvalOptions o;
  o.run_dir = full.out_dir;
  o.seeds = 2;
  o.episodes = 1;
  o.steps = 100;
  // Four 60-step episodes teach little (a greedy untrained Q-net may stop everyone); the
  // protocol must still run on the loaded network and see traffic.
  const EvalReport r = evaluate(o);
  EXPECT_EQ(r.controller, "wang:" + o.run_dir);
  double inserted = 0;
  for (const auto& m : r.metrics)
    if (m.key == "inserted") inserted = m.mean;
  EXPECT_GT(inserted, 30);
}

TEST(Eval, TrainedRunEvaluates) {
  TrainOptions t;
  t.config_path = tiny_config();
  t.out_dir = fresh_dir("run_eval");
  t.quiet = true;
  t.overrides = {"train.episodes=1"};
  train(t);
  EvalOptions o;
  o.run_dir = t.out_dir;
  o.seeds = 2;
  o.episodes = 1;
  o.steps = 100;
  const EvalReport r = evaluate(o);
  EXPECT_GT(r.crossed, 30);
  EvalOptions both = o;
  both.controller = "fcfs";
  EXPECT_THROW(evaluate(both), ConfigError);
}

}  // namespace
}  // namespace sacrwb::experiment
