// The safety layer (control/zone_guard.h): scripted scenes of controlled and human-driven
// vehicles, the wait-for cycle breaker, and a property test over many seeded mixed scenes that
// no controlled vehicle is inside a conflict zone without its reservation, and that no
// collision involves a controlled vehicle.
#include "sacrwb/control/zone_guard.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/human.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/error.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::control {
namespace {

using sim::Approach;
using sim::Turn;

const sim::MovementId kSouthStraight = sim::movement_id(Approach::kSouth, Turn::kStraight);
const sim::MovementId kWestStraight = sim::movement_id(Approach::kWest, Turn::kStraight);

// No demand; vehicles placed by hand. rv_rate below 1 makes the runner drive the placed human
// drivers (controlled = false) by the 'human' model.
sim::ScenarioConfig empty_scenario() {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "none";
  cfg.world.rv_rate = 0.5;
  return cfg;
}

// A controller that drives every vehicle it controls at full throttle, behind the layer: the
// most aggressive proposal a learned policy can make.
class FullThrottle final : public Controller {
 public:
  explicit FullThrottle(const HumanConfig& human = {}) : guard_({}, GuardConfig{}, human) {}
  std::string name() const override { return "full-throttle"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i)
      sink.set(i, sim::Command::accel(view.config().idm.a_max_mps2));
  }
  ZoneGuard* guard() override { return &guard_; }

 private:
  ZoneGuard guard_;
};

// Runs a controller in mixed traffic and checks, every sub-step, that each controlled vehicle
// entering one of its conflict zones holds a reservation whose window for that zone is open.
struct SceneResult {
  int collisions_controlled = 0;
  int crossed = 0;
  int entries = 0;
  int entries_outside_grant = 0;  // no reservation, or outside its window for the zone
};

SceneResult run_scene(sim::World& w, Controller& c, const HumanConfig& human, int substeps) {
  SceneResult r;
  MixedTraffic src(c, human);
  const int per_decision = w.config().world.substeps_per_decision();
  const double dt = w.config().world.dt_s;
  std::map<sim::VehicleId, double> prev_d;
  for (int k = 0; k < substeps; ++k) {
    src.set_decision_due(k % per_decision == 0);
    w.substep(src);
    std::map<sim::VehicleId, double> now_d;
    for (const sim::ObservedVehicle& v : w.vehicles()) {
      now_d[v.id] = v.d_m;
      const auto before = prev_d.find(v.id);
      if (!v.controlled || before == prev_d.end()) continue;
      for (const sim::ConflictZone& z : w.layout().zones(v.movement)) {
        if (!(before->second < z.begin_m && v.d_m >= z.begin_m)) continue;
        ++r.entries;
        const auto g = c.guard()->granted().find(v.id);
        bool inside = false;
        if (g != c.guard()->granted().end())
          for (const ZoneGuard::Window& win : g->second.windows)
            if (win.other == z.other)
              inside = w.time_s() >= win.t_in_s - dt && w.time_s() <= win.t_out_s + dt;
        if (!inside) ++r.entries_outside_grant;
      }
    }
    prev_d.swap(now_d);
  }
  const sim::Metrics m = w.metrics();
  r.collisions_controlled = static_cast<int>(m.collisions_controlled);
  r.crossed = static_cast<int>(m.crossed);
  return r;
}

// South and West straight at 8 m/s, placed so that at full throttle they reach the middle of
// their shared zone together.
void spawn_conflicting_pair(sim::World& w) {
  const sim::ConflictZone& z = *w.layout().zone(kSouthStraight, kWestStraight);
  const double west_ahead_m = 0.5 * (z.other_begin_m + z.other_end_m) - 0.5 * (z.begin_m + z.end_m);
  w.spawn({kSouthStraight, -28.0, 8.0});
  w.spawn({kWestStraight, -28.0 + west_ahead_m, 8.0});
}

TEST(ZoneGuard, TwoControlledVehiclesAtFullThrottleCrossOneAfterTheOther) {
  sim::World w(empty_scenario(), 1);
  spawn_conflicting_pair(w);
  FullThrottle c;
  const SceneResult r = run_scene(w, c, HumanConfig{}, 300);
  EXPECT_EQ(r.collisions_controlled, 0);
  EXPECT_EQ(r.crossed, 2);
  EXPECT_EQ(r.entries_outside_grant, 0);
  EXPECT_GE(c.guard()->counts().holds, 1) << "the scripted pair is no real conflict";
}

TEST(ZoneGuard, WithoutTheLayerTheScriptedPairCollides) {
  sim::World w(empty_scenario(), 1);
  spawn_conflicting_pair(w);
  sim::HeldCommands held;
  sim::CommandSink sink = w.command_sink();
  for (int i = 0; i < 2; ++i) sink.set(i, sim::Command::accel(3.0));
  for (int k = 0; k < 300; ++k) w.substep(held);
  EXPECT_GE(w.metrics().collisions, 1);
}

// A controlled and a human-driven vehicle of conflicting movements arrive together: the human
// driver must stop at its line, the controlled one may go first only if the human rule keeps
// the driver waiting; in every variant nobody collides and both cross.
TEST(ZoneGuard, ControlledAndHumanArrivingTogetherBothCrossSafely) {
  for (const double human_start_m : {-29.0, -25.0, -20.0, -12.0})
    for (const double speed : {6.0, 10.0}) {
      sim::World w(empty_scenario(), 1);
      w.spawn({kSouthStraight, -29.0, speed});
      w.spawn({kWestStraight, human_start_m, speed, false});
      FullThrottle c;
      const SceneResult r = run_scene(w, c, HumanConfig{}, 600);
      SCOPED_TRACE("human from " + std::to_string(human_start_m) + " at " + std::to_string(speed));
      EXPECT_EQ(w.metrics().collisions, 0);
      EXPECT_EQ(r.crossed, 2);
      EXPECT_EQ(r.entries_outside_grant, 0);
    }
}

// A human driver stands at its line with nothing in its way while a controlled vehicle
// approaches at speed: the driver may go before the controlled vehicle is within its critical
// gap, so the layer holds the controlled vehicle until the driver is through.
TEST(ZoneGuard, HumanAtTheLineGoesFirstWhileAControlledVehicleApproaches) {
  sim::World w(empty_scenario(), 1);
  const sim::VehicleId human = w.spawn({kWestStraight, -0.5, 0.0, false});
  const sim::VehicleId ego = w.spawn({kSouthStraight, -29.0, 10.0});
  FullThrottle c;
  MixedTraffic src(c, HumanConfig{});
  double human_crossed_s = -1, ego_crossed_s = -1;
  for (int k = 0; k < 600; ++k) {
    w.substep(src);
    for (const sim::VehicleEvent& e : w.events().crossed) {
      if (e.id == human) human_crossed_s = e.time_s;
      if (e.id == ego) ego_crossed_s = e.time_s;
    }
  }
  EXPECT_EQ(w.metrics().collisions, 0);
  ASSERT_GE(human_crossed_s, 0);
  ASSERT_GE(ego_crossed_s, 0);
  EXPECT_LT(human_crossed_s, ego_crossed_s);
  EXPECT_GE(c.guard()->counts().holds, 1);
}

// Human drivers' traits: identical drivers all have the configured gap and no reaction time;
// heterogeneous ones stay inside the bounds, spread over them, and the bounds are what the
// layer uses.
TEST(ZoneGuard, HeterogeneousDriversStayInsideTheBoundsTheLayerUses) {
  HumanConfig identical;
  EXPECT_DOUBLE_EQ(identical.traits(0.3).critical_gap_s, identical.critical_gap_s);
  EXPECT_DOUBLE_EQ(identical.traits(0.3).reaction_s, 0.0);
  HumanConfig het;
  het.drivers = DriverMix::kHeterogeneous;
  double lo = 1e9, hi = -1e9, sum = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const DriverTraits t = het.traits((i + 0.5) / n);
    EXPECT_GE(t.critical_gap_s, het.most_aggressive().critical_gap_s);
    EXPECT_LE(t.critical_gap_s, het.most_cautious().critical_gap_s);
    EXPECT_GE(t.reaction_s, het.most_aggressive().reaction_s);
    EXPECT_LE(t.reaction_s, het.most_cautious().reaction_s);
    lo = std::min(lo, t.critical_gap_s);
    hi = std::max(hi, t.critical_gap_s);
    sum += t.critical_gap_s;
  }
  EXPECT_LT(lo, het.critical_gap_min_s + 0.3);
  EXPECT_GT(hi, het.critical_gap_max_s - 0.3);
  EXPECT_NEAR(sum / n, 0.5 * (het.critical_gap_min_s + het.critical_gap_max_s), 0.05);
  HumanConfig bad = het;
  bad.critical_gap_min_s = 5.0;
  EXPECT_THROW(bad.validate(), ConfigError);
}

// A wait-for cycle at the line: when all four approaches stop at their lines in the same
// sub-step, right-before-left is cyclic and only the seeded coin decides. The layer assumes a
// human driver may go and holds the controlled vehicle, while a driver whose coin says "after
// you" waits for it. The layer must see this and let the controlled vehicle go, in bounded time.
TEST(ZoneGuard, AWaitForCycleAtTheLineIsBroken) {
  const sim::ScenarioConfig sc = empty_scenario();
  int cycles = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    sim::World w(sc, seed);
    const sim::VehicleId ego = w.spawn({kSouthStraight, -0.5, 0.0});
    for (const Approach a : {Approach::kWest, Approach::kNorth, Approach::kEast})
      w.spawn({sim::movement_id(a, Turn::kStraight), -0.5, 0.0, false});
    FullThrottle c;
    MixedTraffic src(c, HumanConfig{});
    double ego_crossed_s = -1;
    int crossed = 0;
    for (int k = 0; k < 600 && crossed < 4; ++k) {
      w.substep(src);
      for (const sim::VehicleEvent& e : w.events().crossed) {
        ++crossed;
        if (e.id == ego) ego_crossed_s = e.time_s;
      }
      w.clear_events();
    }
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(w.metrics().collisions, 0);
    EXPECT_EQ(crossed, 4) << "a vehicle never went";
    ASSERT_GE(ego_crossed_s, 0) << "the controlled vehicle never went";
    if (c.guard()->counts().cycle_breaks > 0) {
      ++cycles;
      EXPECT_LT(ego_crossed_s, 20.0);  // bounded: the drivers ahead, the wait, a start
    }
  }
  EXPECT_GE(cycles, 3) << "no seed put the coin on the controlled vehicle's side";
}

// Holds every controlled vehicle at its line: it never reaches its last point of stopping, so
// the layer grants it nothing and its table changes only by what the layer forgets.
class HoldAll final : public Controller {
 public:
  explicit HoldAll(const HumanConfig& human) : guard_({}, GuardConfig{}, human) {}
  std::string name() const override { return "hold-all"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i)
      sink.set(i, sim::Command::hold());
  }
  ZoneGuard* guard() override { return &guard_; }

 private:
  ZoneGuard guard_;
};

// A waiver (the drivers a broken wait-for cycle found waiting for a controlled vehicle, left
// out of its requests) holds while its driver stands held at the line and ends the sub-step
// the driver sets off: a request after that must see the driver (on a grid, one granted 11 s
// after the cycle break met a waived driver already in the box). Heterogeneous drivers stand
// for their reaction time (identical ones have none).
TEST(ZoneGuard, AWaiverEndsWhenItsDriverSetsOff) {
  sim::World w(empty_scenario(), 1);
  const sim::VehicleId driver = w.spawn({kWestStraight, -0.5, 0.0, false});
  HumanConfig human;
  human.drivers = DriverMix::kHeterogeneous;
  HoldAll c(human);
  MixedTraffic src(c, human);
  for (int k = 0; k < 3; ++k) w.substep(src);  // the driver stops at its line first
  const sim::VehicleId ego = w.spawn({kSouthStraight, -0.5, 0.0});
  ZoneGuard::State s = c.guard()->snapshot();
  s.waited_for[ego] = {driver};
  c.guard()->restore(s);
  int held = 0;
  bool set_off = false;
  for (int k = 0; k < 100 && !set_off; ++k) {
    w.substep(src);
    const sim::ObservedVehicle& h = w.vehicles()[w.index_of(driver)];
    set_off = h.command.kind != sim::Command::Kind::kHold;
    const bool waived = c.guard()->snapshot().waited_for.count(ego) > 0;
    EXPECT_EQ(waived, !set_off) << "sub-step " << k;
    held += set_off ? 0 : 1;
  }
  EXPECT_TRUE(set_off) << "the driver, first at its line, never went";
  EXPECT_GE(held, 3) << "the driver set off before its shortest reaction time";
}

// Property: over many seeded mixed scenes (rv rate, demand, layout, drivers), no controlled
// vehicle is inside a conflict zone without a reservation, and no collision involves one.
TEST(ZoneGuard, NoControlledVehicleOutsideItsReservationInRandomMixedScenes) {
  const char* demands[] = {"medium", "high"};
  const char* layouts[] = {"dedicated", "shared"};
  int crossed = 0;
  for (int scene = 0; scene < 16; ++scene) {
    sim::ScenarioConfig sc;
    sc.demand.profile = demands[scene % 2];
    sc.layout.layout = config::parse_enum("layout", layouts[(scene / 2) % 2], sim::kLaneLayouts);
    sc.world.rv_rate = 0.25 * (1 + scene % 3);
    HumanConfig human;
    if (scene % 4 >= 2) human.drivers = DriverMix::kHeterogeneous;
    sim::World w(sc, 100 + scene);
    AimController aim(AimConfig{}, GuardConfig{}, human);
    const SceneResult r = run_scene(w, aim, human, 6000);
    SCOPED_TRACE("scene " + std::to_string(scene));
    EXPECT_EQ(r.collisions_controlled, 0);
    EXPECT_EQ(r.entries_outside_grant, 0);
    crossed += r.crossed;

    FullThrottle greedy(human);
    sim::World w2(sc, 200 + scene);
    const SceneResult g = run_scene(w2, greedy, human, 6000);
    EXPECT_EQ(g.collisions_controlled, 0) << "full throttle";
    EXPECT_EQ(g.entries_outside_grant, 0) << "full throttle";
  }
  EXPECT_GT(crossed, 2500);
}

// 3000-step mixed episodes show no slow gridlock: the last 1000 s serve as many vehicles as
// the first (the shared layout at a low rv rate is saturated, not stuck), and where demand is
// below capacity every movement is served and nobody waits for minutes.
TEST(ZoneGuard, LongMixedEpisodesShowNoSlowGridlock) {
  for (const char* layout : {"dedicated", "shared"})
    for (const double rv : {0.25, 0.75}) {
      sim::ScenarioConfig sc;
      sc.demand.profile = "medium";
      sc.layout.layout = config::parse_enum("layout", layout, sim::kLaneLayouts);
      sc.world.rv_rate = rv;
      sim::World w(sc, 7);
      AimController aim;
      std::int64_t crossed[4] = {0, 0, 0, 0};
      for (int third = 1; third <= 3; ++third) {
        run_episode(w, aim, HumanConfig{}, EpisodeOptions{1000, "", {}});
        crossed[third] = w.metrics().crossed;
      }
      const sim::Metrics m = w.metrics();
      SCOPED_TRACE(std::string(layout) + " rv " + std::to_string(rv));
      EXPECT_EQ(m.collisions, 0);
      EXPECT_GE(crossed[3] - crossed[2], 0.8 * (crossed[1] - crossed[0]));
      if (std::string(layout) == "dedicated") {
        EXPECT_GE(m.min_movement_service, 0.9);
        EXPECT_LT(m.longest_wait_s, 120.0);
      }
    }
}

// A plan replays the simulator's own integration (sim/kinematics.h): a controlled vehicle alone,
// driven free, follows its planned track to the bit, sub-step by sub-step, until it has left its
// last conflict zone.
TEST(ZoneGuard, APlanIsTheWorldsOwnTrajectoryBitForBit) {
  sim::World w(empty_scenario(), 1);
  const sim::VehicleId id = w.spawn({kSouthStraight, -25.0, 3.0});
  const ZoneGuard guard({}, GuardConfig{}, HumanConfig{});
  const ZoneGuard::Plan p = guard.plan(w, w.index_of(id));
  ASSERT_GT(p.fast.size(), 30u);
  ASSERT_EQ(p.slow.size(), p.fast.size());  // no leader: both tracks drive free
  sim::HeldCommands free_drive;
  for (std::size_t k = 1; k < p.fast.size(); ++k) {
    w.substep(free_drive);
    const sim::ObservedVehicle& v = w.vehicles()[w.index_of(id)];
    for (const auto* track : {&p.fast, &p.slow}) {
      const ZoneGuard::Sample& s = (*track)[k];
      EXPECT_EQ(w.time_s(), s.t_s) << "sub-step " << k;
      EXPECT_EQ(v.d_m, s.d_m) << "sub-step " << k;
      EXPECT_EQ(v.speed_mps, s.v_mps) << "sub-step " << k;
      EXPECT_EQ(v.acc_mps2, s.a_mps2) << "sub-step " << k;
    }
  }
  EXPECT_TRUE(w.vehicles()[w.index_of(id)].crossed);
}

// A human driver already in the box, bound for the exit lane of a controlled vehicle's
// movement, becomes its leader there: the plan's latest exit follows it (on a grid one such
// driver slowed a granted vehicle past its window into a foe granted after it), while its
// earliest entry, on a free road, stays.
TEST(ZoneGuard, AHumanDriverMergingAheadDelaysThePlansLatestExit) {
  sim::ScenarioConfig cfg = empty_scenario();
  cfg.layout.layout = sim::LaneLayout::kShared;
  const sim::MovementId south_left = sim::movement_id(Approach::kSouth, Turn::kLeft);
  const sim::MovementId east_straight = sim::movement_id(Approach::kEast, Turn::kStraight);
  sim::World alone(cfg, 1), merging(cfg, 1);
  const sim::VehicleId ego = alone.spawn({south_left, -23.0, 9.0});
  ASSERT_EQ(merging.spawn({south_left, -23.0, 9.0}), ego);
  merging.spawn({east_straight, 15.0, 5.0, false, 0.0});  // in the box, bound for the west exit
  const ZoneGuard guard({}, GuardConfig{}, HumanConfig{});
  const ZoneGuard::Plan free_exit = guard.plan(alone, alone.index_of(ego));
  const ZoneGuard::Plan behind = guard.plan(merging, merging.index_of(ego));
  ASSERT_EQ(free_exit.windows.size(), behind.windows.size());
  bool later = false;
  for (std::size_t k = 0; k < behind.windows.size(); ++k) {
    EXPECT_EQ(behind.windows[k].t_in_s, free_exit.windows[k].t_in_s) << k;
    EXPECT_GE(behind.windows[k].t_out_s, free_exit.windows[k].t_out_s) << k;
    later = later || behind.windows[k].t_out_s > free_exit.windows[k].t_out_s + 0.2;
  }
  EXPECT_TRUE(later);
}

TEST(ZoneGuard, SnapshotRestoresTheTable) {
  sim::World w(empty_scenario(), 1);
  w.spawn({kSouthStraight, -20.0, 10.0});
  AimController aim;
  MixedTraffic src(aim, HumanConfig{});
  for (int k = 0; k < 5; ++k) w.substep(src);
  ASSERT_EQ(aim.granted().size(), 1u);
  const ZoneGuard::State snap = aim.guard()->snapshot();
  aim.guard()->reset();
  EXPECT_TRUE(aim.granted().empty());
  aim.guard()->restore(snap);
  EXPECT_EQ(aim.granted().size(), 1u);
}

}  // namespace
}  // namespace sacrwb::control
