// The learned ordering policy as a learned algorithm (algorithm ordering-policy,
// src/experiment/ordering_trainer.cpp): rounds of labelled worlds, bit-identical resume, the
// same run on any number of labelling threads, its config errors, and the exported policy
// driving a grid behind the safety layer.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "run_dirs.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/evaluate.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {
namespace {

using test_runs::deterministic_rows;

// Two rounds of two short worlds (100 decision steps) at shared-lane high demand, a cheap planner
// and a small network: a few seconds.
std::string small_config() {
  return test_runs::scratch_config(
      "ordering_policy",
      "algorithm = \"ordering-policy\"\n"
      "[layout]\nlayout = \"shared\"\n[demand]\nprofile = \"high\"\n"
      "[lookahead]\nhorizon_s = 10.0\nfutures = 1\n"
      "[curriculum]\nrv_rates = \"0.5,1\"\n"
      "[ordering_policy]\nsteps = 100\nworlds_per_round = 2\nepochs = 3\n"
      "d_model = 16\nlayers = 1\nffn = 32\n");
}

TEST(OrderingPolicyTraining, RoundsOfLabelledWorldsResumeBitIdentically) {
  const std::string cfg = small_config();
  const std::string full = test_runs::trained_run(cfg, "ordering_full", 4);
  const std::string part = test_runs::trained_run(cfg, "ordering_part", 2);
  test_runs::resume_run(part, 4);
  const std::vector<std::string> rows = deterministic_rows(full);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows, deterministic_rows(part));
  // Two labelling threads train the same run.
  EXPECT_EQ(rows, deterministic_rows(test_runs::trained_run(cfg, "ordering_threads", 4,
                                                            {"ordering_policy.threads=2"})));
  // The first round's worlds are the manager's own (no agreement: no policy drives), the
  // second's are driven by the policy fitted after the first; each round ends on a fit.
  const CsvTable t = read_csv(full + "/metrics.csv");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& row = t.rows[r];
    EXPECT_EQ(row[t.column("agreement")].empty(), r < 2) << "episode " << r + 1;
    EXPECT_EQ(row[t.column("actor_loss")].empty(), r % 2 == 0) << "episode " << r + 1;
    EXPECT_GT(std::stod(row[t.column("transitions")]), 20.0) << "episode " << r + 1;
    EXPECT_EQ(std::stod(row[t.column("collisions")]), 0.0) << "episode " << r + 1;
  }
  // The two runs' policies are the same: they drive an evaluation episode alike.
  auto drive = [](const std::string& run) {
    EvalOptions o;
    o.run_dir = run;
    o.seeds = 1;
    o.episodes = 1;
    o.steps = 200;
    const EvalReport r = evaluate(o);
    std::string out = std::to_string(r.crossed);
    for (const MetricSummary& m : r.metrics) out += " " + m.key + "=" + std::to_string(m.mean);
    return out;
  };
  EXPECT_EQ(drive(full), drive(part));
}

TEST(OrderingPolicyTraining, ItsConfigErrorsNameTheKey) {
  const std::string cfg = small_config();
  for (const auto& [override, key] : std::vector<std::pair<std::string, std::string>>{
           {"ordering_policy.heads=3", "ordering_policy.heads"},
           {"ordering_policy.layouts=dedicated,diagonal", "ordering_policy.layouts"},
           {"train.episodes=3", "train.episodes"},
           {"ordering_policy.demand_scales=1,0", "ordering_policy.demand_scales"},
           {"shield.mode=kinematic", "shield.mode"},
           {"ordering_policy.worlds_per_round=0", "ordering_policy.worlds_per_round"}}) {
    try {
      (void)load_train_config(cfg, {override});
      ADD_FAILURE() << override << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  // A grid trains nowhere yet: the run is refused before it starts, naming the key.
  TrainOptions o;
  o.config_path = cfg;
  o.out_dir = test_runs::fresh_dir("ordering_grid");
  o.quiet = true;
  o.overrides = {"train.episodes=2", "network.rows=2"};
  try {
    train(o);
    ADD_FAILURE() << "a grid was trained";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("network.rows"), std::string::npos) << e.what();
  }
}

// One trained policy at every intersection of a 2 x 2 grid, in test mode, with human drivers:
// the layer holds whatever it picks.
TEST(OrderingPolicyTraining, ATrainedRunDrivesAGridWithoutAControlledCollision) {
  const std::string run = test_runs::trained_run(small_config(), "ordering_grid_run", 2);
  for (const char* layout : {"shared", "dedicated"}) {
    EvalOptions o;
    o.run_dir = run;
    o.seeds = 1;
    o.episodes = 1;
    o.steps = 300;
    o.demand = "medium";
    o.overrides = {"network.rows=2", "network.cols=2", "world.rv_rate=0.5",
                   std::string("layout.layout=") + layout};
    const EvalReport r = evaluate(o);
    EXPECT_EQ(r.collisions_controlled, 0) << layout;
    EXPECT_GT(r.crossed, 100) << layout;
  }
}

}  // namespace
}  // namespace sacrwb::experiment
