#include "sacrwb/sim/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "sacrwb/core/units.h"

namespace sacrwb::sim {
namespace {

// World::state_hash of seed 11 (default scenario, every vehicle free) sampled every 10 of 5000
// sub-steps; see World.DeterministicForASeedDifferentAcrossSeeds.
constexpr std::uint64_t kSeed11Hash = 842667805700500211ULL;

const MovementId kSGS = movement_id(Approach::kSouth, Turn::kStraight);
const MovementId kWGS = movement_id(Approach::kWest, Turn::kStraight);
const MovementId kNGS = movement_id(Approach::kNorth, Turn::kStraight);
const MovementId kEGS = movement_id(Approach::kEast, Turn::kStraight);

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

TEST(World, ForcedCrossingIsOneCollisionEvent) {
  ScenarioConfig cfg = empty_scenario();
  cfg.world.in_box_yielding = false;
  World w(cfg, 1);
  const double h = w.layout().box_half_size_m();
  // S-GS runs along x = +5.25 and W-GS along y = -5.25: they meet where S-GS is h - 5.25 into
  // the box and W-GS h + 5.25. Time both to arrive together at 10 m/s.
  const double d_w = -10.0;
  const double d_s = d_w - ((h + 5.25) - (h - 5.25));
  const VehicleId s = w.spawn({kSGS, d_s, 10.0});
  const VehicleId wv = w.spawn({kWGS, d_w, 10.0});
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
  EXPECT_EQ(w.metrics().removed, 2);
  EXPECT_EQ(w.metrics().present, 0);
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
