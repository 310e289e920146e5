// The scripted adversaries (manager.policy = random, bang-bang, full-throttle,
// brake-then-throttle; src/experiment/adversary.h): what each commands, and that neither the
// manager's safety layer nor SAC-RWB's kinematic shield lets one collide.
#include "adversary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/network.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
namespace {

constexpr ManagerPolicy kAdversaries[] = {ManagerPolicy::kRandom, ManagerPolicy::kBangBang,
                                          ManagerPolicy::kFullThrottle,
                                          ManagerPolicy::kBrakeThenThrottle};

std::string model(const char* name) { return std::string(SACRWB_SOURCE_DIR) + "/models/" + name; }

// The long soak's 1.25 x high demand (configs/flows-high-1.25.csv) as an override.
std::string soak_demand_high_125() {
  return "demand.profile=" + std::string(SACRWB_SOURCE_DIR) + "/configs/flows-high-1.25.csv";
}

// The controlled vehicles of the world in its control zone that are before their line.
std::vector<int> agents(const sim::World& w) {
  std::vector<int> out;
  const double control = w.config().layout.control_distance_m;
  for (int i = 0; i < static_cast<int>(w.vehicles().size()); ++i) {
    const sim::ObservedVehicle& v = w.vehicles()[i];
    if (v.controlled && v.in_control_zone(control) && v.movement < sim::kNumControlledMovements)
      out.push_back(i);
  }
  return out;
}

TEST(Adversary, EachCommandsWhatItsNameSays) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "high";
  sim::World w(cfg, 3);
  control::AimController aim;
  Adversary random(ManagerPolicy::kRandom), bang(ManagerPolicy::kBangBang),
      throttle(ManagerPolicy::kFullThrottle), dash(ManagerPolicy::kBrakeThenThrottle);
  int near = 0, far = 0, switches = 0, bang_values = 0;
  float lowest = 1.0f, highest = -1.0f;
  std::vector<float> last_bang;
  std::vector<sim::VehicleId> last_ids;
  // After every decision step of 'aim' driving the world, what each adversary would command.
  control::EpisodeOptions eo;
  eo.decision_steps = 120;
  eo.on_step = [&](std::int64_t step) {
    const std::vector<int> index = agents(w);
    if (index.empty()) return;
    const std::vector<float> r = random.act(w, index);
    EXPECT_EQ(r, random.act(w, index)) << "a draw of the vehicle and the step, step " << step;
    for (float a : r) EXPECT_TRUE(a >= -1.0f && a <= 1.0f) << a;
    lowest = std::min(lowest, *std::min_element(r.begin(), r.end()));
    highest = std::max(highest, *std::max_element(r.begin(), r.end()));
    for (float a : throttle.act(w, index)) EXPECT_EQ(a, 1.0f);
    const std::vector<float> d = dash.act(w, index);
    const std::vector<float> b = bang.act(w, index);
    for (std::size_t k = 0; k < index.size(); ++k) {
      const sim::ObservedVehicle& v = w.vehicles()[index[k]];
      const bool braking =
          v.d_m < -Adversary::kDashDistanceM && v.speed_mps > Adversary::kCrawlSpeedMps;
      EXPECT_EQ(d[k], braking ? -1.0f : 1.0f) << v.d_m << " m, " << v.speed_mps << " m/s";
      ++(braking ? far : near);
      EXPECT_TRUE(b[k] == 1.0f || b[k] == -1.0f) << b[k];
      ++bang_values;
      const auto it = std::find(last_ids.begin(), last_ids.end(), v.id);
      if (it != last_ids.end() && last_bang[it - last_ids.begin()] != b[k]) ++switches;
    }
    last_bang = b;
    last_ids.clear();
    for (int i : index) last_ids.push_back(w.vehicles()[i].id);
  };
  control::run_episode(w, aim, {}, eo);
  EXPECT_LT(lowest, -0.8f);
  EXPECT_GT(highest, 0.8f);
  EXPECT_GT(near, 20);
  EXPECT_GT(far, 20);
  // About kSwitchProbability of the steps a vehicle is seen again switch.
  EXPECT_GT(switches, bang_values / 10);
  EXPECT_LT(switches, bang_values / 2);
  EXPECT_THROW(Adversary(ManagerPolicy::kFixed).act(w, agents(w)), Error);
}

// One episode of 300 decision steps of the adversary behind the controller of `run`.
sim::Metrics attack(const std::string& run, TrainConfig cfg, std::uint64_t seed) {
  const std::unique_ptr<control::Controller> c = load_policy_controller(run, cfg);
  control::EpisodeOptions eo;
  eo.decision_steps = 300;
  sim::World w(cfg.scenario, seed);
  c->begin_episode();
  return control::run_episode(w, *c, cfg.control.human, eo).metrics;
}

TEST(Adversary, NoneCollidesBehindTheSafetyLayerOrTheKinematicShield) {
  // Behind the manager's layer (its shipped config) and behind SAC-RWB's kinematic shield (no
  // checkpoint read: the adversary has no actor and the shield no predictor).
  struct Behind {
    const char* run;
    std::vector<std::string> overrides;
  };
  const Behind behind[] = {{"safe-sac", {}}, {"sac-rwb-medium", {"shield.mode=kinematic"}}};
  for (const Behind& b : behind)
    for (ManagerPolicy p : kAdversaries)
      for (const char* layout : {"dedicated", "shared"})
        for (double rv : {1.0, 0.5}) {
          std::vector<std::string> o = b.overrides;
          o.push_back(std::string("manager.policy=") + to_string(p));
          o.push_back(std::string("layout.layout=") + layout);
          o.push_back("world.rv_rate=" + std::to_string(rv));
          o.push_back("demand.profile=high");
          const TrainConfig cfg = load_train_config(model(b.run) + "/config.toml", o);
          for (std::uint64_t seed : {17u, 18u, 19u}) {
            const sim::Metrics m = attack(model(b.run), cfg, seed);
            const std::string where = std::string(b.run) + " " + to_string(p) + " " + layout +
                                      " rv " + std::to_string(rv) + " seed " + std::to_string(seed);
            EXPECT_EQ(m.collisions_controlled, 0) << where;
            EXPECT_GT(m.crossed, 30) << where << ": the layer must not gridlock";
          }
        }
}

// One of the long soak's episodes (the second of `eval` seed 1003): bang-bang behind the
// kinematic shield, shared lanes, three human drivers in four, heterogeneous, 1.25 x high. A
// standstill at the line (box empty, every lane head standing) waived a driver for a held
// controlled vehicle c although the rule put that driver before c: it was waiting for another
// held controlled vehicle, which was granted later; the driver then went, and c, granted on
// the waiver once its foes' windows had passed, met it in the box.
TEST(Adversary, AStandstillWaivesNoDriverTheRuleLetsGoFirst) {
  const std::vector<std::string> o = {"shield.mode=kinematic",       "manager.policy=bang-bang",
                                      "layout.layout=shared",        "world.rv_rate=0.25",
                                      "human.drivers=heterogeneous", soak_demand_high_125()};
  const TrainConfig cfg = load_train_config(model("sac-rwb-medium") + "/config.toml", o);
  const std::unique_ptr<control::Controller> c =
      load_policy_controller(model("sac-rwb-medium"), cfg);
  control::EpisodeOptions eo;
  eo.decision_steps = 1000;
  sim::World w(cfg.scenario, derive_seed(1003, 1));
  c->begin_episode();
  const sim::Metrics m = control::run_episode(w, *c, cfg.control.human, eo).metrics;
  EXPECT_EQ(m.collisions_controlled, 0);
  EXPECT_GT(m.crossed, 200) << "the layer must not gridlock";
}

// Another of the long soak's episodes (the first of `eval` seed 1001): random accelerations
// behind the learned manager's layer on a 4 x 4 grid, shared lanes, every vehicle automated,
// 1.25 x high. A vehicle granted from a crawl, bound for the exit lane of one granted a second
// later, was taken at its crawl speed in the later plan: behind that vehicle in the plan, ahead
// of it on the road, where it slowed it out of its last window into a foe. Plans follow such a
// vehicle along its own slow track.
TEST(Adversary, AVehicleMergingAheadIsFollowedAlongItsSlowTrack) {
  const std::vector<std::string> o = {"manager.policy=random", "layout.layout=shared",
                                      "world.rv_rate=1",       "network.rows=4",
                                      "network.cols=4",        soak_demand_high_125()};
  const TrainConfig cfg = load_train_config(model("safe-sac") + "/config.toml", o);
  std::vector<std::unique_ptr<control::Controller>> nodes;
  std::vector<control::Controller*> borrowed;
  for (int k = 0; k < 16; ++k) {
    nodes.push_back(load_policy_controller(model("safe-sac"), cfg));
    nodes.back()->begin_episode();
    borrowed.push_back(nodes.back().get());
  }
  sim::Network network(cfg.scenario, derive_seed(1001, 0));
  control::EpisodeOptions eo;
  eo.decision_steps = 1000;
  const sim::NetworkMetrics m =
      control::run_network_episode(network, borrowed, cfg.control.human, eo).metrics;
  EXPECT_EQ(m.totals.collisions_controlled, 0);
  EXPECT_GT(m.totals.crossed, 1000) << "the layer must not gridlock";
}

TEST(Adversary, HasNothingToTrainOrExportAndIsRefusedElsewhere) {
  for (ManagerPolicy p : kAdversaries) {
    const std::string set = std::string("manager.policy=") + to_string(p);
    EXPECT_NO_THROW((void)load_train_config(model("safe-sac") + "/config.toml", {set}));
    try {
      (void)load_train_config(model("wang-medium") + "/config.toml", {set});
      FAIL() << set;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "manager.policy");
    }
    const TrainConfig cfg = load_train_config(model("safe-sac") + "/config.toml", {set});
    EXPECT_THROW((void)load_policy_function(model("safe-sac"), cfg), InputError) << set;
  }
}

}  // namespace
}  // namespace sacrwb::experiment
