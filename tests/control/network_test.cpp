// Grids of intersections (sim/network.h) with every rule controller at every intersection.
#include "sacrwb/sim/network.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"

namespace sacrwb {
namespace {

std::string temp_file(const std::string& name, const std::string& text) {
  const char* dir = std::getenv("TEST_TMPDIR");
  const std::string path = std::string(dir ? dir : "/tmp/") + "/network_" + name;
  std::ofstream(path) << text;
  return path;
}

// One controller of a kind per intersection.
// The lookahead manager with one short future and three rules: what these tests check (every
// node's own state, threads) does not depend on how far it looks.
control::ControlConfig light_config() {
  control::ControlConfig cfg;
  cfg.lookahead.futures = 1;
  cfg.lookahead.horizon_s = 2.0;
  cfg.lookahead.commit_s = 1.0;
  cfg.lookahead.candidates = "today,later";
  cfg.lookahead.max_later = 1;
  // Beside human drivers the approach candidate has the manager build its model and roll out
  // at every decision, half as much work again in the thread test: its own tests are in
  // lookahead_test.cpp.
  cfg.lookahead.approach_blend = cfg.aim.approach_blend;
  return cfg;
}

// The rule controllers, of the ordering rules (one class, control/ordering.h) only the one
// that defers most: the thread test runs each on a 4 x 3 grid three times, also under the
// sanitizers.
std::vector<std::string> distinct_rule_controllers() {
  std::vector<std::string> out;
  for (const std::string& name : control::rule_controller_names())
    if (name.rfind("order_", 0) != 0 || name == "order_group") out.push_back(name);
  return out;
}

struct Controllers {
  Controllers(const sim::Network& net, const std::string& name)
      : cfg(light_config()),
        run(
            net.size(), [this, name] { return control::make_rule_controller(name, cfg); },
            cfg.human) {}
  void decision(sim::Network& net, const std::function<void()>& after_substep = {}) {
    run.decision(net, after_substep);
  }
  control::ControlConfig cfg;
  control::NetworkControllers run;
};

sim::ScenarioConfig grid(int rows, int cols, const std::string& demand = "medium") {
  sim::ScenarioConfig cfg;
  cfg.network.rows = rows;
  cfg.network.cols = cols;
  cfg.demand.profile = demand;
  return cfg;
}

TEST(Network, OneByOneIsTheSingleIntersectionBitForBit) {
  for (const char* name : {"fcfs", "aim"}) {
    sim::ScenarioConfig cfg = grid(1, 1, "high");
    sim::World world(cfg, 5);
    sim::Network net(cfg, 5);
    Controllers per_node(net, name);
    auto single = control::make_rule_controller(name, per_node.cfg);
    control::MixedTraffic source(*single, per_node.cfg.human);
    for (int step = 0; step < 300; ++step) {
      world.begin_decision_interval();
      for (int k = 0; k < cfg.world.substeps_per_decision(); ++k) {
        source.set_decision_due(k == 0);
        world.substep(source);
      }
      world.clear_events();
      per_node.decision(net);
      ASSERT_EQ(world.state_hash(), net.node(0).state_hash()) << name << " step " << step;
    }
    EXPECT_EQ(world.metrics().items(), net.node(0).metrics().items()) << name;
    EXPECT_EQ(world.metrics().inserted, net.metrics().totals.inserted) << name;
    EXPECT_GT(world.metrics().crossed, 50) << name;
  }
}

TEST(Network, RoutesVisitTheIntersectionsTheyName) {
  sim::Network net(grid(3, 3), 2);
  Controllers c(net, "aim");
  // (trip slot, first inserted time) -> intersections seen, in order.
  std::map<std::pair<int, double>, std::vector<int>> seen;
  std::map<std::pair<int, double>, std::vector<sim::Hop>> named;
  std::int64_t checked = 0;
  for (int step = 0; step < 400; ++step)
    c.decision(net, [&] {
      for (int k = 0; k < net.size(); ++k)
        for (const sim::Vehicle& v : net.node(k).vehicle_records()) {
          const auto& route = net.route_of(v);
          ASSERT_LT(v.trip.hop, static_cast<int>(route.size()));
          ASSERT_EQ(route[v.trip.hop].node, k);
          ASSERT_EQ(route[v.trip.hop].movement, v.movement);
          const auto key = std::make_pair(v.trip.slot, v.trip.scheduled_s);
          auto& s = seen[key];
          if (s.empty() || s.back() != k) s.push_back(k);
          named[key] = route;
          ++checked;
        }
    });
  EXPECT_GT(checked, 10000);
  int multi_hop = 0;
  for (const auto& [key, nodes] : seen) {
    const auto& route = named[key];
    ASSERT_LE(nodes.size(), route.size());
    for (std::size_t h = 0; h < nodes.size(); ++h) EXPECT_EQ(nodes[h], route[h].node);
    // Consecutive hops are neighbours.
    for (std::size_t h = 1; h < route.size(); ++h) {
      const int a = route[h - 1].node, b = route[h].node;
      EXPECT_EQ(std::abs(a / 3 - b / 3) + std::abs(a % 3 - b % 3), 1);
    }
    multi_hop += nodes.size() > 1;
  }
  EXPECT_GT(multi_hop, 100);
}

TEST(Network, ConservesVehiclesEverySubstep) {
  sim::ScenarioConfig cfg = grid(2, 3, "high");
  cfg.world.rv_rate = 0.5;
  sim::Network net(cfg, 3);
  Controllers c(net, "fcfs");
  for (int step = 0; step < 300; ++step)
    c.decision(net, [&] {
      ASSERT_EQ(net.inserted(), net.exited() + net.removed() + net.present());
      std::int64_t in = 0, out = 0;
      for (int k = 0; k < net.size(); ++k) {
        const sim::MetricsRecorder& r = net.node(k).recorder();
        ASSERT_EQ(r.inserted, r.exited + r.removed +
                                  static_cast<std::int64_t>(net.node(k).vehicle_records().size()));
        in += r.transfers_in;
        out += r.transfers_out;
      }
      ASSERT_EQ(in, out);
    });
  EXPECT_GT(net.exited(), 100);
}

TEST(Network, AVehicleCrossingTwoIntersectionsCountsOnceInTheTotals) {
  // Only west-to-east straight vehicles for 200 s, straight on at both intersections.
  std::string csv = "time_s,W_GS\n0,360\n200,0\n";
  sim::ScenarioConfig cfg = grid(1, 2, temp_file("corridor.csv", csv));
  cfg.network.turning = temp_file("straight.csv", "row,col,straight,left,right\n0,1,1,0,0\n");
  sim::Network net(cfg, 4);
  Controllers c(net, "aim");
  for (int step = 0; step < 400; ++step) c.decision(net);
  const sim::NetworkMetrics m = net.metrics();
  ASSERT_GT(m.totals.inserted, 5);
  EXPECT_EQ(m.totals.present, 0);
  EXPECT_EQ(m.totals.exited, m.totals.inserted);
  EXPECT_EQ(m.totals.crossed, m.totals.inserted);
  EXPECT_EQ(m.intersections[0].crossed, m.totals.inserted);
  EXPECT_EQ(m.intersections[1].crossed, m.totals.inserted);
  EXPECT_EQ(m.hops_per_trip, 2.0);
  // Nothing conflicts: the time lost is the start from the insertion speed and the plans'
  // margins at two intersections, not a queue.
  EXPECT_GE(m.trip_delay_s, 0.0);
  EXPECT_LT(m.trip_delay_s, 15.0);
  EXPECT_GE(m.travel_time_s, (2 * 200.0 + 2 * 20.0) / cfg.world.v_max_mps);
}

TEST(Network, LaneChoiceHappensBeforeTheControlZone) {
  sim::ScenarioConfig cfg = grid(2, 2, "high");
  sim::Network net(cfg, 6);
  Controllers c(net, "aim");
  // (node, id) -> box coordinate where the vehicle first appeared at that intersection.
  std::map<std::pair<int, int>, double> first_d;
  const double control = cfg.layout.control_distance_m;
  std::int64_t handed = 0;
  for (int step = 0; step < 300; ++step)
    c.decision(net, [&] {
      for (int k = 0; k < net.size(); ++k) {
        const sim::Layout& layout = net.node(k).layout();
        for (const sim::Vehicle& v : net.node(k).vehicle_records()) {
          first_d.emplace(std::make_pair(k, v.id), v.d_m);
          if (!v.crossed) {
            ASSERT_EQ(v.link, layout.route(v.movement).approach_link);
          }
          if (v.in_control_zone(control)) {
            const double appeared_d = first_d[std::make_pair(k, v.id)];
            ASSERT_LT(appeared_d, -control) << "intersection " << k << " vehicle " << v.id;
          }
          if (v.trip.hop > 0 && v.d_m < 0) ++handed;
        }
      }
    });
  EXPECT_GT(handed, 1000);
}

// The acceptance run: a 4 x 4 grid at medium demand for 1000 s.
class GridFlows : public ::testing::TestWithParam<const char*> {};

TEST_P(GridFlows, NoCollisionAndTheNetworkFlows) {
  sim::Network net(grid(4, 4), 1);
  control::EpisodeOptions opt;
  opt.decision_steps = 1000;
  const control::ControlConfig cfg;
  const auto r = control::run_network_episode(
      net, [&] { return control::make_rule_controller(GetParam(), cfg); }, cfg.human, opt);
  const sim::Metrics& t = r.metrics.totals;
  EXPECT_EQ(t.collisions, 0);
  EXPECT_EQ(t.inserted, t.exited + t.removed + t.present);
  EXPECT_GE(static_cast<double>(t.exited), 0.8 * static_cast<double>(t.inserted));
  EXPECT_LE(static_cast<double>(t.backlog), 0.05 * static_cast<double>(t.arrived));
  EXPECT_GT(r.metrics.hops_per_trip, 2.0);
  EXPECT_EQ(r.metrics.intersections.size(), 16u);
}

INSTANTIATE_TEST_SUITE_P(All, GridFlows, ::testing::Values("fcfs", "aim"));

// A 4 x 4 grid with half the vehicles human-driven and aim's safety layer at every
// intersection, for 1000 s: the network's totals.
sim::Metrics aim_with_humans_on_a_grid(const std::string& demand, std::uint64_t seed) {
  sim::ScenarioConfig cfg = grid(4, 4, demand);
  cfg.world.rv_rate = 0.5;
  sim::Network net(cfg, seed);
  control::EpisodeOptions opt;
  opt.decision_steps = 1000;
  const control::ControlConfig ccfg;
  return control::run_network_episode(
             net, [&] { return control::make_rule_controller("aim", ccfg); }, ccfg.human, opt)
      .metrics.totals;
}

// A human driver held at its line for room beyond the box is waiting for that room, not for a
// controlled vehicle, so the layer must not let the controlled one go ahead of it (it did, and
// the driver set off into it when the room came: two collisions in this episode).
TEST(Network, SafetyLayerKeepsHumanDriversAndAimApartOnAGrid) {
  const sim::Metrics t = aim_with_humans_on_a_grid("medium", derive_seed(1003, 0));
  EXPECT_EQ(t.collisions, 0);
  EXPECT_GT(t.crossed, 1000);
}

// Three episodes at high demand in which aim's layer let a controlled vehicle collide with a
// human driver, each by a different gap in the layer (docs/safety.md):
//  - seeds 29 and 37: a wait-for cycle broken in a standstill left two drivers out of the
//    vehicle's requests; it was granted 11 s later, after one of them had set off, and that
//    driver met it in the box (a waiver now ends when one of its drivers sets off);
//  - seed 189: a driver in the box slowed behind its leader, held by the next intersection's
//    queue, and stayed in a zone the layer had taken it to leave at constant speed (such a
//    driver is now taken to stop behind a leader braking at the emergency rate).
class GridHighDemand : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(GridHighDemand, AimsLayerKeepsHumanDriversApart) {
  const sim::Metrics t = aim_with_humans_on_a_grid("high", GetParam());
  EXPECT_EQ(t.collisions, 0);
  EXPECT_GT(t.crossed, 1000);
}

INSTANTIATE_TEST_SUITE_P(Seeds, GridHighDemand, ::testing::Values(29u, 37u, 189u));

TEST(Network, EveryRuleControllerRunsAtEveryIntersection) {
  // Every controller moves traffic through every node, in mixed traffic; each that controls the
  // intersection does so without a collision at any node, while 'idm' (no intersection
  // control) collides here, so the count is one that can tell.
  for (const std::string& name : control::rule_controller_names()) {
    sim::ScenarioConfig cfg = grid(2, 2);
    cfg.world.rv_rate = 0.5;
    sim::Network net(cfg, 9);
    control::EpisodeOptions opt;
    opt.decision_steps = 300;
    const control::ControlConfig ccfg = light_config();
    const auto r = control::run_network_episode(
        net, [&] { return control::make_rule_controller(name, ccfg); }, ccfg.human, opt);
    std::int64_t collisions = 0;
    for (std::size_t k = 0; k < r.metrics.intersections.size(); ++k) {
      const sim::Metrics& m = r.metrics.intersections[k];
      EXPECT_GT(m.crossed, 10) << name << ", node " << k;
      if (name != "idm") {
        EXPECT_EQ(m.collisions, 0) << name << ", node " << k;
      }
      collisions += m.collisions;
    }
    EXPECT_EQ(r.metrics.totals.collisions, collisions) << name;
    if (name == "idm") {
      EXPECT_GT(collisions, 0) << name;
    }
  }
}

TEST(Network, ThreadsStepTheSameTrajectoriesBitForBit) {
  // Four rows in bands of whole rows for two threads and for three (uneven): every rule
  // controller, mixed traffic, high demand.
  for (const std::string& name : distinct_rule_controllers()) {
    sim::ScenarioConfig cfg = grid(4, 3, "high");
    cfg.world.rv_rate = 0.5;
    sim::Network serial(cfg, 11);
    Controllers c_serial(serial, name);
    std::vector<std::unique_ptr<sim::Network>> parallel;
    std::vector<std::unique_ptr<Controllers>> c_parallel;
    for (int threads : {2, 3}) {
      cfg.network.threads = threads;
      parallel.push_back(std::make_unique<sim::Network>(cfg, 11));
      c_parallel.push_back(std::make_unique<Controllers>(*parallel.back(), name));
    }
    for (int step = 0; step < 160; ++step) {
      c_serial.decision(serial);
      for (std::size_t i = 0; i < parallel.size(); ++i) {
        c_parallel[i]->decision(*parallel[i]);
        ASSERT_EQ(serial.state_hash(), parallel[i]->state_hash())
            << name << ", " << (i + 2) << " threads, step " << step;
      }
    }
    const sim::NetworkMetrics a = serial.metrics();
    for (const auto& net : parallel) EXPECT_EQ(a.items(), net->metrics().items()) << name;
    EXPECT_GT(a.totals.crossed, 30) << name;
  }
}

// Every vehicle drives on, or holds at the line.
class AllOf final : public sim::CommandSource {
 public:
  explicit AllOf(sim::Command c) : c_(c) {}
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i) sink.set(i, c_);
  }
  bool concurrent() const override { return true; }

 private:
  sim::Command c_;
};

// Two episodes the long soak found (docs/safety.md, "Under attack"): a human driver already in
// the box merged ahead into a granted vehicle's exit lane, slowed it as its leader there past
// its window, and a foe granted after it met it in their zone. The plan's latest exit now
// follows such a driver: no collision involves a controlled vehicle.
TEST(Network, AHumanDriverMergingAheadDelaysNoGrantIntoAFoe) {
  struct Case {
    const char* controller;
    double rv_rate;
    std::uint64_t seed;  // eval's world seed of (seed, episode)
  };
  for (const Case& c :
       {Case{"aim", 0.5, derive_seed(1003, 0)}, Case{"order_queue", 0.75, derive_seed(1002, 0)}}) {
    sim::ScenarioConfig cfg = grid(4, 4, "low");
    cfg.layout.layout = sim::LaneLayout::kShared;
    cfg.world.rv_rate = c.rv_rate;
    sim::Network net(cfg, c.seed);
    Controllers run(net, c.controller);
    for (int step = 0; step < 1000; ++step) run.decision(net);
    EXPECT_EQ(net.metrics().totals.collisions_controlled, 0) << c.controller;
    EXPECT_GT(net.metrics().totals.crossed, 400) << c.controller;
  }
}

// Another the soak found, every vehicle automated: a granted vehicle that merged ahead into the
// exit lane was past the end of its own slow track when the next road's queue stopped it, and
// the vehicle granted behind it left its zones late. Past that end the plan now has it brake at
// the emergency rate, as it has the current leader.
TEST(Network, AVehicleMergingAheadMayBeStoppedByTheNextRoadInEveryPlan) {
  sim::ScenarioConfig cfg = grid(4, 4, "high");
  cfg.layout.layout = sim::LaneLayout::kShared;
  sim::Network net(cfg, derive_seed(1002, 0));
  Controllers run(net, "order_earliest");
  for (int step = 0; step < 1000; ++step) run.decision(net);
  EXPECT_EQ(net.metrics().totals.collisions_controlled, 0);
  EXPECT_GT(net.metrics().totals.crossed, 1000);
}

TEST(Network, ThreadsKeepRearEndCollisionsAcrossAHandOver) {
  // The second intersection of a corridor holds everyone, the first lets everyone through,
  // and brakes are weak: the queue spills back to the first, and vehicles there hit leaders
  // already handed to the second (and the second marks those leaders from the first's check).
  sim::ScenarioConfig cfg = grid(2, 1, "high");
  cfg.idm.b_comfort_mps2 = 1.0;
  cfg.idm.emergency_decel_mps2 = 1.5;
  sim::Network serial(cfg, 3);
  cfg.network.threads = 2;
  sim::Network parallel(cfg, 3);
  AllOf go(sim::Command::free()), hold(sim::Command::hold());
  const std::vector<sim::CommandSource*> sources = {&go, &hold};
  for (int k = 0; k < 3000; ++k) {
    serial.substep(sources);
    parallel.substep(sources);
    serial.clear_events();
    parallel.clear_events();
    ASSERT_EQ(serial.state_hash(), parallel.state_hash()) << "sub-step " << k;
  }
  EXPECT_EQ(serial.metrics().items(), parallel.metrics().items());
  EXPECT_GT(serial.metrics().totals.collisions, 0);
}

TEST(Network, TurningCsvErrorsNameTheFileAndLine) {
  sim::ScenarioConfig cfg = grid(2, 2);
  cfg.network.turning =
      temp_file("bad_turning.csv", "row,col,straight,left,right\n0,0,1,0,0\n2,0,1,1,0\n");
  try {
    sim::turning_ratios(cfg, sim::DemandProfile::from_config(cfg.demand));
    FAIL() << "accepted a row outside the grid";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_turning.csv:3"), std::string::npos) << e.what();
  }
  cfg.network.turning = temp_file("neg_turning.csv", "row,col,straight,left,right\n0,0,-1,0,0\n");
  EXPECT_THROW(sim::turning_ratios(cfg, sim::DemandProfile::from_config(cfg.demand)), InputError);
  cfg.network.turning = "";
  const auto shares = sim::turning_ratios(cfg, sim::DemandProfile::from_config(cfg.demand));
  ASSERT_EQ(shares.size(), 4u);
  EXPECT_DOUBLE_EQ(shares[0].straight, 0.5);
  EXPECT_DOUBLE_EQ(shares[0].left, 0.5);
}

}  // namespace
}  // namespace sacrwb
