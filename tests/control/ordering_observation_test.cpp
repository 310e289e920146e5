// The learned ordering policy's observation (control/ordering_observation.h) of a hand-built
// scene, value by value.
#include "sacrwb/control/ordering_observation.h"

#include <gtest/gtest.h>

#include <vector>

#include "sacrwb/control/aim.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::control {
namespace {

sim::ObservedVehicle place(const sim::Layout& layout, sim::VehicleId id, sim::MovementId m,
                           double d_m, double speed_mps, bool controlled) {
  sim::ObservedVehicle v;
  v.id = id;
  v.movement = m;
  v.controlled = controlled;
  const sim::Route& route = layout.route(m);
  v.in_box = d_m >= 0;
  v.crossed = d_m >= 0;
  v.link = v.in_box ? route.box_link : route.approach_link;
  v.link_start_m = v.in_box ? route.box_entry_m : 0.0;
  v.pos_m = route.box_entry_m + d_m;
  v.d_m = d_m;
  v.speed_mps = speed_mps;
  return v;
}

TEST(OrderingObservation, AHandBuiltSceneValueByValue) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "none";
  sim::World world(cfg, 1);
  sim::World::Snapshot at = world.snapshot();
  at.time_s = 10.0;
  world.restore(at);
  const sim::Layout& layout = world.layout();
  const sim::MovementId south_straight =
      sim::movement_id(sim::Approach::kSouth, sim::Turn::kStraight);
  const sim::MovementId west_left = sim::movement_id(sim::Approach::kWest, sim::Turn::kLeft);
  const sim::MovementId north_straight =
      sim::movement_id(sim::Approach::kNorth, sim::Turn::kStraight);
  const sim::MovementId east_straight =
      sim::movement_id(sim::Approach::kEast, sim::Turn::kStraight);

  // 0: automated, 20 m before its line at 8 m/s, in the control zone for 1 s: it asks.
  sim::ObservedVehicle asking = place(layout, 0, south_straight, -20.0, 8.0, true);
  asking.zone_entered_s = 9.0;
  // 1: a human driver standing at its line for 6 s.
  sim::ObservedVehicle human = place(layout, 1, west_left, -1.0, 0.0, false);
  human.stopped_for_s = 6.0;
  human.zone_entered_s = 2.0;
  // 2: automated, granted, 3 m into the box at 10 m/s.
  sim::ObservedVehicle passing = place(layout, 2, north_straight, 3.0, 10.0, true);
  // 3: automated, 200 m before its line: beyond the reach of 100 m, not observed.
  sim::ObservedVehicle far = place(layout, 3, east_straight, -200.0, 12.0, true);
  for (const sim::ObservedVehicle& v : {asking, human, passing, far}) world.adopt(v, 0.5);

  const ControlConfig cc;
  AimController aim(cc.aim, cc.guard, cc.human, true);
  ZoneGuard& guard = *aim.guard();
  ASSERT_TRUE(
      guard.try_grant(2, north_straight, {{layout.zones(north_straight)[0].other, 9.5, 10.5}}));
  const OrderingRules rules(layout, cc.ordering);
  const std::vector<OrderCandidate> candidates = {
      {OrderRule::kToday, -1}, {OrderRule::kEarliest, -1}, {OrderRule::kLater, 0}};

  const OrderingObservation o = observe_ordering(world, guard, rules, candidates, 100.0);
  using O = OrderingObservation;
  ASSERT_EQ(o.ids, (std::vector<sim::VehicleId>{0, 1, 2}));
  ASSERT_EQ(o.vehicles.size(), 3u * O::kNumFeatures);
  // Northbound from the south; eastbound from the west, turning left to the north.
  const std::vector<float> expected[3] = {
      {1, 0, 1, 0, 1, -20.0f / 30, 8.0f / 15, 0, 0, 0, 1, 0, 0},
      {0, 1, 0, 0, 1, -1.0f / 30, 0, 6.0f / 30, 0, 0, 0, 0, 0},
      // Its window began 0.5 s ago and ends 0.5 s from now.
      {1, 0, -1, 0, -1, 3.0f / 30, 10.0f / 15, 0, 1, 1, 0, 0, 0.5f / 30},
  };
  for (int r = 0; r < 3; ++r)
    for (int f = 0; f < O::kNumFeatures; ++f)
      EXPECT_NEAR(o.feature(r, static_cast<O::Feature>(f)), expected[r][f], 1e-6)
          << "row " << r << " feature " << f;

  ASSERT_EQ(o.candidates, 3);
  ASSERT_EQ(o.rules.size(), 3u * O::kNumRules);
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < O::kNumRules; ++k)
      EXPECT_EQ(o.rules[c * O::kNumRules + k], k == static_cast<int>(candidates[c].rule) ? 1 : 0)
          << "candidate " << c << " rule " << k;
  // today: nothing; earliest: the one asking head asks first; later(0): it waits.
  const float flags[3][3][O::kNumFlags] = {
      {{0, 0}, {0, 0}, {0, 0}}, {{0, 1}, {0, 0}, {0, 0}}, {{1, 0}, {0, 0}, {0, 0}}};
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      for (int f = 0; f < O::kNumFlags; ++f)
        EXPECT_EQ(o.flag(c, r, static_cast<O::Flag>(f)), flags[c][r][f])
            << "candidate " << c << " row " << r << " flag " << f;
}

}  // namespace
}  // namespace sacrwb::control
