#include "sacrwb/sim/world.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <utility>

#include "sacrwb/core/units.h"

namespace sacrwb::sim {
namespace {

// World::state_hash of seed 11 (default scenario, every vehicle free) sampled every 10 of 5000
// sub-steps; see World.DeterministicForASeedDifferentAcrossSeeds.
constexpr std::uint64_t kSeed11Hash = 842667805700500211ULL;

const MovementId kSGS = movement_id(Approach::kSouth, Turn::kStraight);
const MovementId kWGS = movement_id(Approach::kWest, Turn::kStraight);
const MovementId kNGS = movement_id(Approach::kNorth, Turn::kStraight);

// Gives every vehicle in the control zone the same command every sub-step.
class Uniform final : public CommandSource {
 public:
  explicit Uniform(Command c) : c_(c) {}
  void command(const TrafficView& view, CommandSink& sink) override {
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i) sink.set(i, c_);
  }

 private:
  Command c_;
};

ScenarioConfig empty_scenario() {
  ScenarioConfig cfg;
  cfg.demand.profile = "none";
  return cfg;
}

void run(World& w, CommandSource& src, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / w.config().world.dt_s));
  for (int i = 0; i < n; ++i) w.substep(src);
}

TEST(World, HeldCarStopsWithinOneMetreOfTheLine) {
  World w(empty_scenario(), 1);
  const VehicleId id = w.spawn({kSGS, -30.0, 10.0});
  Uniform hold(Command::hold());
  double min_gap = 1e9;
  for (int i = 0; i < 300; ++i) {
    w.substep(hold);
    const ObservedVehicle& v = w.vehicles()[w.index_of(id)];
    min_gap = std::min(min_gap, -v.d_m);
  }
  const ObservedVehicle& v = w.vehicles()[w.index_of(id)];
  EXPECT_FALSE(v.crossed);
  EXPECT_LT(v.speed_mps, 0.1);
  EXPECT_GE(min_gap, 0.0);
  EXPECT_LE(-v.d_m, 1.0);
  EXPECT_GT(v.line_reached_s, 0.0);
  EXPECT_GT(v.stopped_at_line_s, 0.0);
}

// longest_idle_box_s: the longest stretch with a vehicle standing and the box empty; a vehicle
// in the box ends the stretch, and a longer one later replaces it.
TEST(World, IdleBoxIsTheLongestStretchOfAQueueBeforeAnEmptyBox) {
  World w(empty_scenario(), 1);
  w.spawn({kSGS, -0.6, 0.0});  // standing at its line from the start
  Uniform hold(Command::hold());
  run(w, hold, 20.0);
  EXPECT_NEAR(w.metrics().longest_idle_box_s, 20.0, 0.11);
  // A crossing vehicle fills the box for a few seconds: the stretch ends there.
  w.spawn({kWGS, 1.0, 8.0});
  class HoldSouth final : public CommandSource {
   public:
    void command(const TrafficView& view, CommandSink& sink) override {
      for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i)
        sink.set(i, view.vehicles()[i].movement == kSGS ? Command::hold() : Command::free());
    }
  } hold_south;
  run(w, hold_south, 2.0);
  EXPECT_NEAR(w.metrics().longest_idle_box_s, 20.0, 0.11);
  run(w, hold_south, 40.0);  // the box empties again: a longer stretch
  EXPECT_GT(w.metrics().longest_idle_box_s, 30.0);
  EXPECT_LT(w.metrics().longest_idle_box_s, 42.0);
}

TEST(World, FreeCarCrossesAndExits) {
  World w(empty_scenario(), 1);
  w.spawn({kSGS, -30.0, 10.0});
  Uniform go(Command::free());
  run(w, go, 30.0);
  EXPECT_EQ(w.metrics().crossed, 1);
  EXPECT_EQ(w.metrics().exited, 1);
  EXPECT_EQ(w.metrics().present, 0);
}

TEST(World, AccelCommandIsCappedByLeader) {
  World w(empty_scenario(), 1);
  const VehicleId lead = w.spawn({kSGS, -12.0, 0.0});
  const VehicleId follow = w.spawn({kSGS, -28.0, 5.0});
  Uniform push(Command::accel(3.0));
  // The leader is commanded too but is stopped at a short distance from the line: both
  // accelerate; the follower never closes below zero gap.
  for (int i = 0; i < 100; ++i) {
    w.substep(push);
    const int f = w.index_of(follow), l = w.index_of(lead);
    if (f < 0 || l < 0) break;
    EXPECT_GT(w.leader(f).gap_m, 0.0);
  }
  EXPECT_EQ(w.metrics().collisions, 0);
}

// S-GS and W-GS timed to meet in the box with yielding off; `controlled` says who drives each.
std::pair<VehicleId, VehicleId> spawn_forced_crossing(World& w, bool s_rl, bool w_rl) {
  const double h = w.layout().box_half_size_m();
  // S-GS runs along x = +5.25 and W-GS along y = -5.25: they meet where S-GS is h - 5.25 into
  // the box and W-GS h + 5.25. Time both to arrive together at 10 m/s.
  const double d_w = -10.0;
  const double d_s = d_w - ((h + 5.25) - (h - 5.25));
  return {w.spawn({kSGS, d_s, 10.0, s_rl}), w.spawn({kWGS, d_w, 10.0, w_rl})};
}

TEST(World, ForcedCrossingIsOneCollisionEvent) {
  ScenarioConfig cfg = empty_scenario();
  cfg.world.in_box_yielding = false;
  World w(cfg, 1);
  const auto [s, wv] = spawn_forced_crossing(w, true, true);
  Uniform go(Command::free());
  int events = 0;
  for (int i = 0; i < 100; ++i) {
    w.substep(go);
    events += static_cast<int>(w.events().collisions.size());
    if (!w.events().collisions.empty()) {
      const auto& c = w.events().collisions.front();
      EXPECT_TRUE((c.a == s && c.b == wv) || (c.a == wv && c.b == s));
      EXPECT_TRUE(c.in_box);
    }
    w.clear_events();
  }
  EXPECT_EQ(events, 1);
  EXPECT_EQ(w.metrics().collisions, 1);
  EXPECT_EQ(w.metrics().collisions_controlled, 1);
  EXPECT_EQ(w.metrics().collisions_human, 0);
  EXPECT_EQ(w.metrics().removed, 2);
  EXPECT_EQ(w.metrics().present, 0);
}

// A collision is the controller's when it drove at least one of the two vehicles.
TEST(World, CollisionsSplitByWhoDrove) {
  ScenarioConfig cfg = empty_scenario();
  cfg.world.in_box_yielding = false;
  Uniform go(Command::free());
  struct Case {
    bool s_rl, w_rl;
    std::int64_t controlled, human;
  };
  for (const Case& c : {Case{false, false, 0, 1}, Case{true, false, 1, 0}, Case{false, true, 1, 0},
                        Case{true, true, 1, 0}}) {
    World w(cfg, 1);
    spawn_forced_crossing(w, c.s_rl, c.w_rl);
    run(w, go, 10.0);
    const Metrics m = w.metrics();
    EXPECT_EQ(m.collisions, 1) << c.s_rl << c.w_rl;
    EXPECT_EQ(m.collisions_controlled, c.controlled) << c.s_rl << c.w_rl;
    EXPECT_EQ(m.collisions_human, c.human) << c.s_rl << c.w_rl;
  }
}

// Mixed traffic under heavy uncontrolled demand: both kinds collide, the split adds up, and
// both kinds' delays are measured.
TEST(World, MixedTrafficSplitsCollisionsAndDelays) {
  ScenarioConfig cfg;
  cfg.demand.profile = "high";
  cfg.world.rv_rate = 0.5;
  World w(cfg, 3);
  Uniform go(Command::free());
  run(w, go, 400.0);
  const Metrics m = w.metrics();
  EXPECT_GT(m.collisions_controlled, 0);
  EXPECT_GT(m.collisions_human, 0);
  EXPECT_EQ(m.collisions_controlled + m.collisions_human, m.collisions);
  EXPECT_GT(m.delay_human_s, 0.0);
  EXPECT_GT(m.delay_controlled_s, 0.0);
}

TEST(World, ConservationEverySubstep) {
  for (const char* demand : {"medium", "high"}) {
    ScenarioConfig cfg;
    cfg.demand.profile = demand;
    World w(cfg, 3);
    Uniform go(Command::free());  // uncontrolled: collisions and removals happen
    std::int64_t inserted_events = 0, exits = 0, removals = 0;
    for (int i = 0; i < 6000; ++i) {
      w.substep(go);
      inserted_events += static_cast<std::int64_t>(w.events().inserted.size());
      exits += static_cast<std::int64_t>(w.events().exited.size());
      removals += static_cast<std::int64_t>(w.events().removed.size());
      w.clear_events();
      const Metrics m = w.metrics();
      ASSERT_EQ(m.present, static_cast<std::int64_t>(w.vehicles().size()));
      ASSERT_EQ(m.inserted, m.exited + m.removed + m.present) << "step " << i;
      ASSERT_EQ(m.inserted, inserted_events);
      ASSERT_EQ(m.exited, exits);
      ASSERT_EQ(m.removed, removals);
    }
    EXPECT_GT(w.metrics().removed, 0) << demand;
    EXPECT_GT(w.metrics().exited, 100) << demand;
  }
}

TEST(World, DeterministicForASeedDifferentAcrossSeeds) {
  auto hash_of = [](std::uint64_t seed, Metrics* out) {
    ScenarioConfig cfg;
    World w(cfg, seed);
    Uniform go(Command::free());
    std::uint64_t h = 0;
    for (int i = 0; i < 5000; ++i) {
      w.substep(go);
      if (i % 10 == 0) h = h * 31 + w.state_hash();
    }
    *out = w.metrics();
    return h;
  };
  Metrics a, b, c;
  const auto ha = hash_of(11, &a), hb = hash_of(11, &b), hc = hash_of(12, &c);
  EXPECT_EQ(ha, hb);
  EXPECT_EQ(a.items(), b.items());
  EXPECT_NE(ha, hc);
  EXPECT_NE(a.items(), c.items());
  // The state of seed 11 after 5000 sub-steps, fixed: a change to the simulator's rules, its
  // random streams or its arithmetic changes this value (and then every result file).
  EXPECT_EQ(ha, kSeed11Hash) << "new hash " << ha;
}

TEST(World, SnapshotRestoreEqualsUninterruptedRun) {
  ScenarioConfig cfg;
  cfg.demand.profile = "high";
  World w(cfg, 5);
  Uniform go(Command::free());
  run(w, go, 200.0);
  const World::Snapshot snap = w.snapshot();
  run(w, go, 300.0);
  const std::uint64_t h1 = w.state_hash();
  const auto m1 = w.metrics().items();
  w.restore(snap);
  run(w, go, 300.0);
  EXPECT_EQ(w.state_hash(), h1);
  EXPECT_EQ(w.metrics().items(), m1);
}

// A true in-box deadlock: N-GS waits for S-GL, S-GL for W-GL, W-GL for N-GS, each standing
// at the point where it yields to the next while still inside the zone the previous needs.
std::vector<VehicleId> spawn_deadlock(World& w) {
  const MovementId cycle[3] = {movement_id(Approach::kNorth, Turn::kStraight),
                               movement_id(Approach::kSouth, Turn::kLeft),
                               movement_id(Approach::kWest, Turn::kLeft)};
  std::vector<VehicleId> ids;
  for (int i = 0; i < 3; ++i) {
    const MovementId m = cycle[i], next = cycle[(i + 1) % 3], prev = cycle[(i + 2) % 3];
    const ConflictZone* ahead = w.layout().zone(m, next);
    const ConflictZone* behind = w.layout().zone(m, prev);
    EXPECT_NE(ahead, nullptr);
    EXPECT_NE(behind, nullptr);
    const double d = ahead->begin_m - units::kYieldJamGap_m;  // IDM standstill point
    EXPECT_GE(d, behind->begin_m);
    EXPECT_LT(d, behind->end_m);
    ids.push_back(w.spawn({m, d, 0.0, true, 0.0}));
  }
  return ids;
}

TEST(World, InBoxDeadlockIsBrokenAndCounted) {
  World w(empty_scenario(), 1);
  const auto ids = spawn_deadlock(w);
  Uniform go(Command::free());
  run(w, go, 9.0);
  EXPECT_EQ(w.metrics().deadlock_breaks, 0);
  for (VehicleId id : ids) {
    const Vehicle& v = w.vehicle_records()[w.index_of(id)];
    EXPECT_TRUE(v.yielding);
    EXPECT_LT(v.speed_mps, 0.1);
  }
  run(w, go, 60.0);
  const Metrics m = w.metrics();
  EXPECT_GE(m.deadlock_breaks, 1);
  EXPECT_LE(m.deadlock_breaks, 3);
  // Nobody is stuck any more: every vehicle has left (a forced release may end in a collision,
  // which is counted like any other).
  EXPECT_EQ(m.present, 0);
  EXPECT_EQ(m.exited + m.removed, 3);
}

TEST(World, TrainingModeRemovesVehiclesStoppedInTheBox) {
  ScenarioConfig cfg = empty_scenario();
  cfg.world.mode = WorldMode::kTraining;
  World w(cfg, 1);
  spawn_deadlock(w);
  Uniform go(Command::free());
  w.substep(go);
  ASSERT_EQ(w.events().removed.size(), 3u);
  for (const auto& r : w.events().removed) EXPECT_EQ(r.reason, RemovalReason::kStoppedInBox);
  EXPECT_EQ(w.metrics().stopped_in_box, 3);
  EXPECT_EQ(w.metrics().collisions, 0);
}

TEST(World, BacklogDelayCountsFromScheduledArrival) {
  ScenarioConfig cfg;
  cfg.demand.profile = "high";
  cfg.demand.scale = 4.0;  // 1200 veh/h per lane: more than a lane with s0 = 10 m can take in
  World w(cfg, 2);
  Uniform hold(Command::hold());
  run(w, hold, 300.0);
  const Metrics m = w.metrics();
  EXPECT_GT(m.backlog, 0);
  EXPECT_GT(m.still_waiting, 0);
  EXPECT_EQ(m.crossed, 0);
  // Nobody left the box, yet everybody is delayed: the held vehicles and the backlog count.
  EXPECT_EQ(m.delay_crossed_s, 0.0);
  EXPECT_GT(m.delay_s, 60.0);
  EXPECT_EQ(m.arrived, m.present + m.backlog);
  EXPECT_EQ(m.service, 0.0);
  EXPECT_EQ(m.min_movement_service, 0.0);
  // Backlogged vehicles waited about as long as the run: the longest wait is near 300 s.
  EXPECT_GT(m.long_waits, 0);
  EXPECT_GT(m.longest_wait_s, 250.0);
  EXPECT_LE(m.longest_wait_s, 300.0 + 1e-6);
}

// Per movement, every arrival of the window is crossed, before the line, in the backlog or
// removed before crossing; with no warm-up every crossing is a crossing of the cohort.
TEST(World, PerMovementArrivalsAreConservedEverySubstep) {
  ScenarioConfig cfg;
  cfg.demand.profile = "high";
  World w(cfg, 3);
  Uniform go(Command::free());  // uncontrolled: some are removed in collisions
  std::array<std::int64_t, kNumMovements> removed_before_line{};
  for (int i = 0; i < 6000; ++i) {
    w.substep(go);
    for (const auto& r : w.events().removed)
      if (!r.crossed) ++removed_before_line[r.movement];
    w.clear_events();
    if (i % 50 != 0) continue;
    const Metrics m = w.metrics();
    std::array<std::int64_t, kNumMovements> waiting{};
    for (const auto& v : w.vehicle_records())
      if (!v.crossed) ++waiting[v.movement];
    for (const auto& q : w.snapshot().backlog)
      for (const auto& p : q) ++waiting[p.movement];
    std::int64_t crossed = 0;
    for (MovementId mv = 0; mv < kNumMovements; ++mv) {
      ASSERT_EQ(m.by_movement.arrived[mv],
                m.by_movement.crossed[mv] + waiting[mv] + removed_before_line[mv])
          << movement_name(mv) << " at step " << i;
      crossed += m.by_movement.crossed[mv];
    }
    ASSERT_EQ(crossed, m.crossed) << "step " << i;
    ASSERT_EQ(m.arrived, m.by_movement.total_arrived());
  }
  const Metrics m = w.metrics();
  std::int64_t lost = 0;
  for (auto n : removed_before_line) lost += n;
  EXPECT_GT(m.removed, 0);  // collisions happened (in the box: lost stays 0 here)
  EXPECT_EQ(lost, 0);
  EXPECT_GT(m.arrived, 300);
  EXPECT_LT(m.service, 1.0);
}

// A rear-end collision before the line: both vehicles arrived and neither is ever served.
TEST(World, VehiclesRemovedBeforeTheLineStayUnserved) {
  World w(empty_scenario(), 1);
  const double v_max = w.config().world.v_max_mps;
  w.spawn({kSGS, -20.0, 0.0});
  w.spawn({kSGS, -26.0, v_max});  // 1.5 m behind its leader's rear at the speed limit
  Uniform hold(Command::hold());
  std::int64_t removed_before_line = 0;
  for (int i = 0; i < 50; ++i) {
    w.substep(hold);
    for (const auto& r : w.events().removed) removed_before_line += !r.crossed;
    w.clear_events();
  }
  const Metrics m = w.metrics();
  EXPECT_EQ(m.collisions, 1);
  EXPECT_EQ(removed_before_line, 2);
  EXPECT_EQ(m.by_movement.arrived[kSGS], 2);
  EXPECT_EQ(m.by_movement.crossed[kSGS], 0);
  EXPECT_EQ(m.min_movement_service, 0.0);
}

// With a warm-up, arrivals and crossings count the same cohort (scheduled at or after the
// window start): no movement can cross more than arrived, while `crossed` also counts the
// warm-up's vehicles that cross in the window.
TEST(World, WarmupCohortNeverCrossesMoreThanArrived) {
  ScenarioConfig cfg;
  cfg.demand.profile = "high";
  cfg.world.warmup_s = 120.0;
  World w(cfg, 8);
  Uniform go(Command::free());
  run(w, go, 120.0);
  EXPECT_EQ(w.metrics().arrived, 0);
  run(w, go, 300.0);
  const Metrics m = w.metrics();
  EXPECT_GT(m.arrived, 100);
  for (MovementId mv = 0; mv < kNumMovements; ++mv)
    EXPECT_LE(m.by_movement.crossed[mv], m.by_movement.arrived[mv]) << movement_name(mv);
  EXPECT_LT(m.by_movement.total_crossed(), m.crossed);
  EXPECT_LE(m.service, 1.0);
}

// Gives every vehicle of one movement a hold and every other vehicle nothing: that movement
// is starved while the others flow.
class Starve final : public CommandSource {
 public:
  explicit Starve(MovementId m) : m_(m) {}
  void command(const TrafficView& view, CommandSink& sink) override {
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i)
      sink.set(i, view.vehicles()[i].movement == m_ ? Command::hold() : Command::free());
  }

 private:
  MovementId m_;
};

TEST(World, StarvedMovementShowsInServiceAndWaitingInclusiveDelay) {
  World w(empty_scenario(), 1);
  Starve starve(kSGS);
  // Three S-GS and three N-GS vehicles (parallel movements, no conflict), 25 m apart.
  for (int k = 0; k < 3; ++k) {
    w.spawn({kSGS, -40.0 - 25.0 * k, 10.0});
    w.spawn({kNGS, -40.0 - 25.0 * k, 10.0});
  }
  run(w, starve, 130.0);
  const Metrics m = w.metrics();
  EXPECT_EQ(m.by_movement.arrived[kSGS], 3);
  EXPECT_EQ(m.by_movement.crossed[kSGS], 0);
  EXPECT_EQ(m.by_movement.arrived[kNGS], 3);
  EXPECT_EQ(m.by_movement.crossed[kNGS], 3);
  EXPECT_EQ(m.arrived, 6);
  EXPECT_DOUBLE_EQ(m.service, 0.5);
  EXPECT_EQ(m.min_movement_service, 0.0);
  EXPECT_EQ(m.by_movement.worst_movement(), kSGS);
  // The crossed ones were barely delayed; the held ones have waited nearly the whole run.
  EXPECT_LT(m.delay_crossed_s, 5.0);
  EXPECT_GT(m.delay_s, m.delay_crossed_s + 50.0);
  EXPECT_DOUBLE_EQ(m.delay_controlled_s, m.delay_s);  // every spawned vehicle is controlled
  EXPECT_EQ(m.delay_human_s, 0.0);
  EXPECT_EQ(m.long_waits, 3);
  EXPECT_NEAR(m.longest_wait_s, 130.0, 0.05);
}

TEST(World, FreeFlowIsFullyServedAndItsDelaysAgree) {
  World w(empty_scenario(), 1);
  Uniform go(Command::free());
  // A vehicle every 4 s on each of two parallel movements, at the speed limit.
  const double v_max = w.config().world.v_max_mps;
  for (int k = 0; k < 20; ++k) {
    w.spawn({kSGS, -80.0, v_max});
    w.spawn({kNGS, -80.0, v_max});
    run(w, go, 4.0);
  }
  run(w, go, 40.0);
  const Metrics m = w.metrics();
  EXPECT_EQ(m.arrived, 40);
  EXPECT_EQ(m.crossed, 40);
  EXPECT_EQ(m.service, 1.0);
  EXPECT_EQ(m.min_movement_service, 1.0);
  EXPECT_EQ(m.present, 0);
  EXPECT_EQ(m.long_waits, 0);
  EXPECT_DOUBLE_EQ(m.delay_s, m.delay_crossed_s);  // everybody left the box
}

// Before any arrival there is nothing to serve: service and the movement minimum are 1.
TEST(World, NoArrivalsMeansFullService) {
  World w(empty_scenario(), 1);
  Uniform go(Command::free());
  w.spawn({kSGS, 5.0, 10.0});  // placed past the line: never arrives at it
  run(w, go, 5.0);
  const Metrics m = w.metrics();
  EXPECT_EQ(m.arrived, 0);
  EXPECT_EQ(m.by_movement.total_crossed(), 0);
  EXPECT_EQ(m.service, 1.0);
  EXPECT_EQ(m.min_movement_service, 1.0);
  EXPECT_EQ(m.by_movement.worst_movement(), -1);
}

// Pooling sums the counts, then takes the ratio: one bad episode of one vehicle does not
// weigh as much as a good episode of many.
TEST(MovementCounts, PoolingSumsCountsNotRatios) {
  MovementCounts a, b;
  a.arrived[kSGS] = 1;  // starved: 0 of 1
  b.arrived[kSGS] = 9;
  b.crossed[kSGS] = 9;
  b.arrived[kWGS] = 4;
  b.crossed[kWGS] = 3;
  EXPECT_EQ(a.min_movement_service(), 0.0);
  EXPECT_DOUBLE_EQ(b.min_movement_service(), 0.75);
  MovementCounts pooled = a;
  pooled += b;
  EXPECT_DOUBLE_EQ(pooled.min_movement_service(), 0.75);  // W-GS 3/4 below S-GS 9/10
  EXPECT_EQ(pooled.worst_movement(), kWGS);
  EXPECT_DOUBLE_EQ(pooled.service(), 12.0 / 14.0);
  // Uncontrolled movements (right turns) count in service, not in the movement minimum.
  const MovementId right = movement_id(Approach::kSouth, Turn::kRight);
  ASSERT_GE(right, kNumControlledMovements);
  pooled.arrived[right] = 6;
  EXPECT_DOUBLE_EQ(pooled.service(), 12.0 / 20.0);
  EXPECT_DOUBLE_EQ(pooled.min_movement_service(), 0.75);
}

TEST(World, WarmupExcludesEarlyEvents) {
  ScenarioConfig cfg;
  cfg.world.warmup_s = 100.0;
  World w(cfg, 4);
  Uniform go(Command::free());
  run(w, go, 100.0);
  EXPECT_EQ(w.metrics().crossed, 0);
  run(w, go, 100.0);
  EXPECT_GT(w.metrics().crossed, 0);
  EXPECT_NEAR(w.recorder().window_s, 100.0, 0.05);
}

}  // namespace
}  // namespace sacrwb::sim
