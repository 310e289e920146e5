// The learned intersection manager (algorithm safe-sac, docs/manager.md): it trains over the
// curriculum and resumes bit for bit; manager.policy = fixed is the safety layer driven at full
// acceleration; and no test-mode episode has a collision involving a controlled vehicle.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "manager_drive.h"
#include "run_dirs.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/control/zone_guard.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/compare.h"
#include "sacrwb/experiment/evaluate.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
namespace {

namespace fs = std::filesystem;
using test_runs::deterministic_rows;
using test_runs::fresh_dir;

std::string manager_config() {
  return test_runs::scratch_config(
      "manager",
      "algorithm = \"safe-sac\"\nvariant = \"no-risk\"\n"
      "[obs]\nmanager_features = true\n"
      "[reward]\nlambda_eff = 0\nlambda_risk = 0\nlambda_safe = 0\n"
      "lambda_delay = 1\nlambda_social = 1\nlambda_override = 0.5\n"
      "[curriculum]\nrv_rates = \"0.25,0.5,0.75,1\"\n"
      "demands = \"medium,high\"\ndrivers = \"identical,heterogeneous\"\n"
      "[episode]\nsteps = 60\n"
      "[train]\nepisodes = 4\ncheckpoint_every = 2\n"
      "[sac]\nhidden = 32\nbatch = 32\nreplay_capacity = 20000\n"
      "warmup_steps = 40\nupdates_per_step = 1.0\n");
}

std::string trained_run(const std::string& name, std::int64_t episodes) {
  return test_runs::trained_run(manager_config(), name, episodes);
}

TEST(Manager, TrainsOverTheCurriculumAndResumesBitIdentically) {
  const std::string full = trained_run("manager_full", 4);
  const std::string part = trained_run("manager_part", 2);
  test_runs::resume_run(part, 4);
  const std::vector<std::string> rows = deterministic_rows(full);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows, deterministic_rows(part));
  // The layer overrode some proposals, and the run saw traffic.
  const CsvTable t = read_csv(full + "/metrics.csv");
  double overrides = 0, crossed = 0;
  for (const auto& r : t.rows) {
    overrides += std::stod(r[t.column("shield_rate")]);
    crossed += std::stod(r[t.column("crossed")]);
  }
  EXPECT_GT(overrides, 0.0);
  EXPECT_GT(crossed, 20.0);
}

// The social tail holds terminal transitions past the agent's exit: it changes learning and
// the run still resumes bit for bit (nothing is held across an episode's end).
TEST(Manager, SocialTailChangesLearningAndResumesBitIdentically) {
  const std::string cfg = manager_config();
  const std::vector<std::string> tail = {"reward.social_tail_steps=5"};
  auto run = [&](const std::string& name, std::int64_t episodes,
                 const std::vector<std::string>& overrides) {
    return test_runs::trained_run(cfg, name, episodes, overrides);
  };
  const std::string full = run("manager_tail_full", 4, tail);
  const std::string part = run("manager_tail_part", 2, tail);
  test_runs::resume_run(part, 4);
  EXPECT_EQ(deterministic_rows(full), deterministic_rows(part));
  EXPECT_NE(deterministic_rows(full), deterministic_rows(run("manager_tail_off", 4, {})));
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"reward.social_tail_steps=5", "reward.lambda_social=0"},
        std::vector<std::string>{"reward.social_tail_steps=5", "reward.outcome_penalty=3"},
        std::vector<std::string>{"reward.social_tail_steps=-1"}}) {
    try {
      (void)load_train_config(cfg, bad);
      FAIL() << bad[1];
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("reward.social_tail_steps"), std::string::npos)
          << e.what();
    }
  }
}

// The red team (configs/red-team.toml): raw accelerations behind the layer, rewarded for close
// passes only. Its held terminal transitions change learning, and it resumes bit for bit.
TEST(Manager, RedTeamRewardChangesLearningAndResumesBitIdentically) {
  const std::string cfg = manager_config();
  const std::vector<std::string> red = {"reward.lambda_delay=0", "reward.lambda_social=0",
                                        "reward.lambda_override=0", "reward.lambda_near_miss=1",
                                        "manager.action=acceleration"};
  const std::string full = test_runs::trained_run(cfg, "red_team_full", 4, red);
  const std::string part = test_runs::trained_run(cfg, "red_team_part", 2, red);
  test_runs::resume_run(part, 4);
  EXPECT_EQ(deterministic_rows(full), deterministic_rows(part));
  std::vector<std::string> off = red;
  off[3] = "reward.lambda_near_miss=0";
  EXPECT_NE(deterministic_rows(full),
            deterministic_rows(test_runs::trained_run(cfg, "red_team_off", 4, off)));
  const CsvTable t = read_csv(full + "/metrics.csv");
  double near_misses = 0;
  for (const auto& r : t.rows) near_misses += std::stod(r[t.column("near_misses")]);
  EXPECT_GT(near_misses, 0.0);
  try {
    (void)load_train_config(cfg, {"reward.lambda_near_miss=1", "reward.social_tail_steps=5"});
    FAIL() << "the social tail and the near-miss reward both hold terminal transitions";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("reward.lambda_near_miss"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)load_train_config(cfg, {"reward.lambda_near_miss=-1"}), ConfigError);
}

TEST(Manager, SharedNoiseChangesLearningAndResumesBitIdentically) {
  const std::string cfg = manager_config();
  const std::vector<std::string> shared = {"sac.shared_noise_steps=7"};
  const std::string full = test_runs::trained_run(cfg, "manager_noise_full", 4, shared);
  const std::string part = test_runs::trained_run(cfg, "manager_noise_part", 2, shared);
  test_runs::resume_run(part, 4);
  EXPECT_EQ(deterministic_rows(full), deterministic_rows(part));
  EXPECT_NE(deterministic_rows(full),
            deterministic_rows(test_runs::trained_run(cfg, "manager_noise_off", 4, {})));
  EXPECT_THROW((void)load_train_config(cfg, {"sac.shared_noise_steps=-1"}), ConfigError);
}

TEST(Manager, ConfigErrorsNameTheKey) {
  for (const char* bad :
       {"curriculum.rv_rates=1.5", "curriculum.drivers=bold", "shield.mode=kinematic"}) {
    try {
      (void)load_train_config(manager_config(), {bad});
      FAIL() << bad;
    } catch (const ConfigError& e) {
      const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)load_train_config("", {"manager.policy=fixed"}), ConfigError);
  TrainOptions fixed;
  fixed.config_path = manager_config();
  fixed.out_dir = fresh_dir("manager_fixed_train");
  fixed.quiet = true;
  fixed.overrides = {"manager.policy=fixed"};
  EXPECT_THROW(train(fixed), ConfigError);
}

// A run directory of the fixed policy: its config alone (no checkpoint needed).
std::string fixed_run(const std::string& name) {
  const std::string dir = fresh_dir(name);
  fs::create_directories(dir);
  TrainConfig cfg = load_train_config(manager_config(), {"manager.policy=fixed"});
  std::ofstream(dir + "/config.toml") << config::to_toml(config::visitor_of(cfg));
  return dir;
}

// What manager.policy = fixed must be: the manager's requests and the safety layer, with every
// controlled vehicle in the zone told to accelerate at acc_max.
class FullAccelerationBehindTheLayer final : public control::Controller {
 public:
  explicit FullAccelerationBehindTheLayer(const TrainConfig& cfg)
      : acc_max_(cfg.env.reward.acc_max_mps2),
        guard_({cfg.manager.buffer_s, cfg.manager.max_plan_s}, cfg.control.guard,
               cfg.control.human) {}
  std::string name() const override { return "full-acceleration"; }
  bool every_substep() const override { return false; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    guard_.ask_ahead(view);
    const double control = view.config().layout.control_distance_m;
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i) {
      const sim::ObservedVehicle& v = view.vehicles()[i];
      if (!v.in_control_zone(control)) continue;
      sink.set(i, v.movement < sim::kNumControlledMovements ? sim::Command::accel(acc_max_)
                                                            : sim::Command::free());
    }
  }
  control::ZoneGuard* guard() override { return &guard_; }
  void begin_episode() override { guard_.reset(); }

 private:
  double acc_max_;
  control::ZoneGuard guard_;
};

TEST(Manager, FixedPolicyIsTheSafetyLayerAtFullAcceleration) {
  const std::string dir = fixed_run("manager_fixed");
  const TrainConfig cfg = load_train_config(dir + "/config.toml", {});
  for (const char* drivers : {"identical", "heterogeneous"}) {
    TrainConfig c = cfg;
    c.control.human.drivers = config::parse_enum("human.drivers", drivers, control::kDriverMixes);
    c.scenario.world.rv_rate = 0.5;
    c.scenario.demand.profile = "high";
    auto fixed = load_policy_controller(dir, c);
    FullAccelerationBehindTheLayer reference(c);
    control::EpisodeOptions eo;
    eo.decision_steps = 300;
    sim::World a(c.scenario, 11), b(c.scenario, 11);
    fixed->begin_episode();
    reference.begin_episode();
    const sim::Metrics ma = control::run_episode(a, *fixed, c.control.human, eo).metrics;
    const sim::Metrics mb = control::run_episode(b, reference, c.control.human, eo).metrics;
    EXPECT_GT(ma.crossed, 100) << drivers;
    EXPECT_EQ(ma.crossed, mb.crossed) << drivers;
    EXPECT_EQ(ma.collisions, mb.collisions) << drivers;
    EXPECT_DOUBLE_EQ(ma.delay_s, mb.delay_s) << drivers;
    EXPECT_DOUBLE_EQ(ma.awt_s, mb.awt_s) << drivers;
    EXPECT_EQ(a.vehicles().size(), b.vehicles().size()) << drivers;
    for (std::size_t k = 0; k < a.vehicles().size() && k < b.vehicles().size(); ++k)
      EXPECT_DOUBLE_EQ(a.vehicles()[k].pos_m, b.vehicles()[k].pos_m) << drivers << " " << k;
  }
}

// What manager.fixed_action = a < 1 must be: the manager's requests and the safety layer, with
// every agent given the constant blend a (ManagerDrive) for every decision.
class ConstantBlendBehindTheLayer final : public control::Controller {
 public:
  ConstantBlendBehindTheLayer(const TrainConfig& cfg, float a)
      : a_(a),
        guard_({cfg.manager.buffer_s, cfg.manager.max_plan_s}, cfg.control.guard,
               cfg.control.human),
        drive_(cfg.env.reward.acc_max_mps2) {}
  std::string name() const override { return "constant-blend"; }
  bool every_substep() const override { return true; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    if (control::rules::decision_due(view)) {
      guard_.ask_ahead(view);
      const double control = view.config().layout.control_distance_m;
      std::vector<sim::VehicleId> ids;
      for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i) {
        const sim::ObservedVehicle& v = view.vehicles()[i];
        if (!v.in_control_zone(control)) continue;
        if (v.movement >= env::kDirections)
          sink.set(i, sim::Command::free());
        else
          ids.push_back(v.id);
      }
      drive_.set(ids, std::vector<float>(ids.size(), a_));
    }
    drive_.command(view, sink);
  }
  control::ZoneGuard* guard() override { return &guard_; }
  void begin_episode() override {
    guard_.reset();
    drive_.clear();
  }

 private:
  float a_;
  control::ZoneGuard guard_;
  ManagerDrive drive_;
};

TEST(Manager, FixedActionIsTheSafetyLayerWithAConstantBlend) {
  const std::string dir = fixed_run("manager_fixed_blend");
  TrainConfig c = load_train_config(dir + "/config.toml", {"manager.fixed_action=-0.5"});
  c.scenario.world.rv_rate = 0.5;
  c.scenario.demand.profile = "high";
  auto fixed = load_policy_controller(dir, c);
  ConstantBlendBehindTheLayer reference(c, -0.5f);
  control::EpisodeOptions eo;
  eo.decision_steps = 300;
  sim::World a(c.scenario, 11), b(c.scenario, 11), full(c.scenario, 11);
  fixed->begin_episode();
  reference.begin_episode();
  const sim::Metrics ma = control::run_episode(a, *fixed, c.control.human, eo).metrics;
  const sim::Metrics mb = control::run_episode(b, reference, c.control.human, eo).metrics;
  EXPECT_GT(ma.crossed, 100);
  EXPECT_EQ(ma.crossed, mb.crossed);
  EXPECT_DOUBLE_EQ(ma.delay_s, mb.delay_s);
  ASSERT_EQ(a.vehicles().size(), b.vehicles().size());
  for (std::size_t k = 0; k < a.vehicles().size(); ++k)
    EXPECT_DOUBLE_EQ(a.vehicles()[k].pos_m, b.vehicles()[k].pos_m) << k;
  // It is not full acceleration.
  c.manager.fixed_action = 1.0;
  auto at_full = load_policy_controller(dir, c);
  at_full->begin_episode();
  const sim::Metrics mf = control::run_episode(full, *at_full, c.control.human, eo).metrics;
  EXPECT_NE(ma.delay_s, mf.delay_s);
  // Only the fixed policy has a fixed action.
  EXPECT_THROW((void)load_train_config(manager_config(), {"manager.fixed_action=-0.5"}),
               ConfigError);
}

// manager.action_offset shifts and manager.action_scale scales the learned policy's action
// before the blend: the drive of action a with offset o and scale k is the drive of o + k a
// (clamped), and an untrained policy centred on 0 starts at the constant blend o.
TEST(Manager, ActionOffsetShiftsTheBlend) {
  sim::ScenarioConfig sc;
  sc.demand.profile = "none";
  sim::World w(sc, 1);
  const sim::VehicleId id =
      w.spawn({sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight), -20.0, 8.0, true});
  const int i = w.index_of(id);
  auto command_of = [&](double offset, float a, double scale = 1.0) {
    ManagerDrive drive(3.0, offset, scale);
    drive.set({id}, {a});
    std::vector<sim::Vehicle> records = w.vehicle_records();
    sim::CommandSink sink(records);
    drive.command(w, sink);
    return records[static_cast<std::size_t>(i)].command.acc_mps2;
  };
  EXPECT_DOUBLE_EQ(command_of(-0.25, 0.0f), command_of(0.0, -0.25f));
  EXPECT_DOUBLE_EQ(command_of(-0.25, 0.5f), command_of(0.0, 0.25f));
  EXPECT_DOUBLE_EQ(command_of(-0.25, -1.0f), command_of(0.0, -1.0f));  // clamped
  EXPECT_NE(command_of(-0.25, 0.0f), command_of(0.0, 0.0f));
  EXPECT_DOUBLE_EQ(command_of(-0.25, 1.0f, 0.25), command_of(0.0, 0.0f));
  EXPECT_DOUBLE_EQ(command_of(-0.25, -1.0f, 0.25), command_of(0.0, -0.5f));
  EXPECT_DOUBLE_EQ(command_of(-0.25, 0.6f, 0.0), command_of(0.0, -0.25f));
  EXPECT_NO_THROW((void)load_train_config(manager_config(), {"manager.action_scale=0.25"}));
  EXPECT_THROW((void)load_train_config(
                   manager_config(), {"manager.action=acceleration", "manager.action_scale=0.25"}),
               ConfigError);
  EXPECT_THROW((void)load_train_config(manager_config(), {"manager.action_scale=1.5"}),
               ConfigError);
  EXPECT_NO_THROW((void)load_train_config(manager_config(), {"manager.action_offset=-0.25"}));
  EXPECT_THROW((void)load_train_config(manager_config(), {"manager.action=acceleration",
                                                          "manager.action_offset=-0.25"}),
               ConfigError);
}

TEST(Manager, CompareRunsTheAblationOnItsOwnLayoutOrEverywhereWithTransfer) {
  const std::string run = fixed_run("manager_compare_run");
  CompareOptions o;
  o.out_dir = fresh_dir("manager_compare");
  o.quiet = true;
  o.overrides = {
      "compare.controllers=aim", "compare.runs=fixed=" + run, "compare.layouts=dedicated,shared",
      "compare.idm=paper",       "compare.rv_rates=0.5",      "compare.demands=medium",
      "compare.seeds=1",         "compare.episodes=1",        "compare.steps=200",
      "compare.min_crossed=0",   "compare.ramp=false"};
  const auto own = run_compare(o);
  ASSERT_EQ(own.size(), 3u);  // aim on both layouts, the run on its own (dedicated)
  CompareOptions t = o;
  t.out_dir = fresh_dir("manager_compare_transfer");  // another config: its own directory
  t.overrides.push_back("compare.transfer=true");
  const auto all = run_compare(t);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[3].layout, "shared");
  EXPECT_EQ(all[3].controller, "fixed");
  EXPECT_EQ(all[3].report.layout, "shared");
  EXPECT_GT(all[3].report.crossed, 50);
  EXPECT_EQ(all[3].report.collisions_controlled, 0);
}

// Every sub-step, the same command to every vehicle.
class Always final : public sim::CommandSource {
 public:
  explicit Always(std::function<sim::Command(const sim::TrafficView&, int)> f) : f_(std::move(f)) {}
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i) sink.set(i, f_(view, i));
  }

 private:
  std::function<sim::Command(const sim::TrafficView&, int)> f_;
};

TEST(Manager, HoldToFullBlendsTheHoldAtTheLineAndFullAcceleration) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "none";
  auto run = [&](const std::function<sim::Command(const sim::TrafficView&, int)>& f) {
    sim::World w(cfg, 1);
    w.spawn({sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight), -28.0, 9.0, true});
    Always src(f);
    std::vector<std::pair<double, double>> track;
    for (int k = 0; k < 200; ++k) {
      w.substep(src);
      track.push_back({w.vehicles()[0].pos_m, w.vehicles()[0].speed_mps});
    }
    return track;
  };
  const double acc_max = 3.0;
  // a = -1: exactly the world's hold (the vehicle stops before the line); a = 1: acc_max.
  const auto hold = run([](const sim::TrafficView&, int) { return sim::Command::hold(); });
  const auto low = run(
      [&](const sim::TrafficView& v, int i) { return ManagerDrive::blend(v, i, 0.0, acc_max); });
  EXPECT_EQ(hold, low);
  EXPECT_LT(hold.back().second, 0.1);
  const auto full = run([&](const sim::TrafficView&, int) { return sim::Command::accel(acc_max); });
  const auto high = run(
      [&](const sim::TrafficView& v, int i) { return ManagerDrive::blend(v, i, 1.0, acc_max); });
  EXPECT_EQ(full, high);
  // Half way: between the two, every sub-step.
  const auto mid = run(
      [&](const sim::TrafficView& v, int i) { return ManagerDrive::blend(v, i, 0.5, acc_max); });
  for (std::size_t k = 0; k < mid.size(); ++k) {
    EXPECT_GE(mid[k].first, hold[k].first - 1e-9) << k;
    EXPECT_LE(mid[k].first, full[k].first + 1e-9) << k;
  }
  EXPECT_GT(mid.back().first, hold.back().first + 1.0);
}

TEST(Manager, TestModeEpisodesHaveNoCollisionInvolvingAControlledVehicle) {
  // A barely trained policy proposes nearly anything: the layer must keep every one safe.
  const std::string run = trained_run("manager_safety", 2);
  std::int64_t crossed = 0;
  for (const char* drivers : {"identical", "heterogeneous"})
    for (const char* rv : {"0.25", "0.5", "0.75", "1"})
      for (const char* demand : {"medium", "high"}) {
        EvalOptions o;
        o.run_dir = run;
        o.demand = demand;
        o.overrides = {std::string("world.rv_rate=") + rv, std::string("human.drivers=") + drivers};
        o.seeds = 4;
        o.episodes = 1;
        o.steps = 400;
        const EvalReport r = evaluate(o);
        EXPECT_EQ(r.collisions_controlled, 0) << drivers << " rv " << rv << " " << demand;
        crossed += r.crossed;
      }
  EXPECT_GT(crossed, 6000);
}

// The shipped model: its scenario keys are the tool's defaults (so `eval --run models/safe-sac
// --demand D --set world.rv_rate=R` compares like with like), and a short mixed episode of it
// has no collision involving a controlled vehicle.
TEST(Manager, ShippedModelUsesTheDefaultScenarioAndDrivesSafely) {
  const std::string dir = std::string(SACRWB_SOURCE_DIR) + "/models/safe-sac";
  TrainConfig shipped = load_train_config(dir + "/config.toml", {});
  EXPECT_EQ(shipped.algorithm, kSafeSac);
  TrainConfig defaults;
  auto scenario = [](TrainConfig& c) {
    return config::to_toml([&c](config::Visitor& v) {
      c.scenario.visit(v);
      v.section("human", c.control.human, "");
    });
  };
  EXPECT_EQ(scenario(shipped), scenario(defaults));
  EvalOptions o;
  o.run_dir = dir;
  o.demand = "high";
  o.overrides = {"world.rv_rate=0.5"};
  o.seeds = 2;
  o.episodes = 1;
  o.steps = 600;
  const EvalReport r = evaluate(o);
  EXPECT_GT(r.crossed, 500);
  EXPECT_EQ(r.collisions, 0);
}

// `export --set` changes the setting a model ships with in the exported config.toml (the
// shipped managers train without a reservation buffer and run with one): evaluating the export
// is evaluating its source with the same override. An override of the policy itself (its
// algorithm, architecture, action) or an unknown key is refused.
TEST(Manager, ExportOverridesTheShippedSetting) {
  const std::string src = std::string(SACRWB_SOURCE_DIR) + "/models/safe-sac";
  const std::string out = test_runs::fresh_dir("manager_export_set");
  export_policy(src, out, {"manager.buffer_s=0.25"});
  EXPECT_DOUBLE_EQ(load_train_config(out + "/config.toml", {}).manager.buffer_s, 0.25);
  EvalOptions o;
  o.demand = "high";
  o.seeds = 1;
  o.episodes = 1;
  o.steps = 300;
  o.run_dir = out;
  const EvalReport exported = evaluate(o);
  o.run_dir = src;
  o.overrides = {"manager.buffer_s=0.25"};
  const EvalReport overridden = evaluate(o);
  o.overrides.clear();
  const EvalReport shipped = evaluate(o);
  EXPECT_DOUBLE_EQ(exported.metric("delay_s").mean, overridden.metric("delay_s").mean);
  EXPECT_NE(exported.metric("delay_s").mean, shipped.metric("delay_s").mean);

  for (const char* policy_key : {"sac.hidden=64", "algorithm=sac", "manager.action_scale=0.5"})
    EXPECT_THROW(export_policy(src, test_runs::fresh_dir("manager_export_arch"), {policy_key}),
                 ConfigError)
        << policy_key;
  EXPECT_THROW(
      export_policy(src, test_runs::fresh_dir("manager_export_key"), {"manager.bufer_s=0"}),
      ConfigError);
}

}  // namespace
}  // namespace sacrwb::experiment
