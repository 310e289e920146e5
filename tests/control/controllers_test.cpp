#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/control/fcfs.h"
#include "sacrwb/control/human.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/control/signal.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::control {
namespace {

using sim::Approach;
using sim::Turn;

sim::ScenarioConfig scenario(const char* demand, const char* layout = "dedicated") {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = demand;
  cfg.layout.layout = config::parse_enum("layout", layout, sim::kLaneLayouts);
  return cfg;
}

// Two vehicles of conflicting movements both inside their intervals of the shared zone.
int simultaneous_zone_occupancy(const sim::World& w) {
  int n = 0;
  const auto& vs = w.vehicles();
  for (const auto& a : vs)
    for (const sim::ConflictZone& z : w.layout().zones(a.movement)) {
      if (!(a.d_m >= z.begin_m && a.d_m < z.end_m)) continue;
      for (int j : w.box_occupants(z.other)) {
        const auto& b = vs[j];
        if (b.d_m >= z.other_begin_m && b.d_m < z.other_end_m) ++n;
      }
    }
  return n;
}

TEST(Fcfs, NeverTwoConflictingVehiclesInASharedZone) {
  for (const char* layout : {"dedicated", "shared"})
    for (const char* demand : {"medium", "high"}) {
      sim::World w(scenario(demand, layout), 1);
      FcfsController fcfs;
      MixedTraffic src(fcfs, HumanConfig{});
      for (int i = 0; i < 10000; ++i) {
        w.substep(src);
        ASSERT_EQ(simultaneous_zone_occupancy(w), 0)
            << layout << " " << demand << " t=" << w.time_s();
      }
      EXPECT_EQ(w.metrics().collisions, 0);
      EXPECT_GT(w.metrics().crossed, 200);
    }
}

TEST(Fcfs, FirstToTheLineGoesFirst) {
  sim::ScenarioConfig cfg = scenario("none");
  sim::World w(cfg, 1);
  const auto s = w.spawn({sim::movement_id(Approach::kSouth, Turn::kStraight), -20.0, 8.0});
  w.spawn({sim::movement_id(Approach::kEast, Turn::kStraight), -28.0, 8.0});
  FcfsController fcfs;
  MixedTraffic src(fcfs, HumanConfig{});
  double s_cross = -1, e_cross = -1;
  for (int i = 0; i < 400; ++i) {
    w.substep(src);
    for (const auto& ev : w.events().crossed) (ev.id == s ? s_cross : e_cross) = ev.time_s;
    w.clear_events();
  }
  ASSERT_GT(s_cross, 0);
  ASSERT_GT(e_cross, 0);
  EXPECT_LT(s_cross, e_cross);
}

// Independent statement of the gap rule: when a human vehicle crosses, no conflicting vehicle
// is in the box short of clearing the shared zone, and no moving, non-braking foe is due at
// the zone within the critical gap.
TEST(Human, NeverEntersWithAFoeInsideItsCriticalGap) {
  const HumanConfig hc;
  for (const char* demand : {"medium", "high"}) {
    sim::World w(scenario(demand), 2);
    HumanController human(hc);
    MixedTraffic src(human, hc);
    int crossings = 0;
    for (int i = 0; i < 10000; ++i) {
      const std::vector<sim::Vehicle> before = w.vehicle_records();
      w.substep(src);
      for (const auto& ev : w.events().crossed) {
        if (ev.movement >= sim::kNumControlledMovements) continue;
        ++crossings;
        for (const sim::ConflictZone& z : w.layout().zones(ev.movement))
          for (const auto& u : before) {
            if (u.movement != z.other) continue;
            if (u.crossed) {
              EXPECT_GE(u.d_m, z.other_end_m) << "foe inside the box at t=" << ev.time_s;
            } else if (u.speed_mps >= 1.0 && u.acc_mps2 >= -hc.braking_decel_mps2) {
              const double eta = (z.other_begin_m - u.d_m) / u.speed_mps;
              EXPECT_GE(eta, hc.critical_gap_s) << "foe within the gap at t=" << ev.time_s;
            }
          }
      }
      w.clear_events();
    }
    EXPECT_GT(crossings, 250);
    EXPECT_EQ(w.metrics().collisions, 0);
  }
}

TEST(Human, StopsBeforeGoing) {
  sim::World w(scenario("none"), 1);
  const auto id = w.spawn({sim::movement_id(Approach::kNorth, Turn::kLeft), -30.0, 10.0});
  HumanController human;
  MixedTraffic src(human, HumanConfig{});
  double stopped = -1, crossed = -1;
  for (int i = 0; i < 300 && crossed < 0; ++i) {
    const int k = w.index_of(id);
    if (k >= 0 && w.vehicles()[k].stopped_at_line_s >= 0 && stopped < 0)
      stopped = w.vehicles()[k].stopped_at_line_s;
    w.substep(src);
    for (const auto& ev : w.events().crossed) crossed = ev.time_s;
    w.clear_events();
  }
  ASSERT_GT(stopped, 0);
  EXPECT_GT(crossed, stopped);
}

TEST(Human, RightBeforeLeftOnSimultaneousStops) {
  sim::World w(scenario("none"), 1);
  // South and east arrive identically; east is on the right of south, so east goes first.
  const auto s = w.spawn({sim::movement_id(Approach::kSouth, Turn::kStraight), -20.0, 6.0});
  w.spawn({sim::movement_id(Approach::kEast, Turn::kStraight), -20.0, 6.0});
  HumanController human;
  MixedTraffic src(human, HumanConfig{});
  double s_cross = -1, e_cross = -1;
  for (int i = 0; i < 400; ++i) {
    w.substep(src);
    for (const auto& ev : w.events().crossed) (ev.id == s ? s_cross : e_cross) = ev.time_s;
    w.clear_events();
  }
  ASSERT_GT(e_cross, 0);
  ASSERT_GT(s_cross, 0);
  EXPECT_LT(e_cross, s_cross);
}

// Three drivers stopped in the same sub-step (on a 4 x 4 grid at 1.25 x high demand, after a
// queue let them go together): by right-before-left and straight-before-left the west one waits
// for the south one, the south one for the east one turning left, and that one for the west
// one across the box. The rule leaves such a circle to the coin, as a four-way tie, so one goes.
TEST(Human, ACircleOfThreeSimultaneousStopsIsLeftToTheCoin) {
  for (const char* layout : {"dedicated", "shared"}) {
    sim::World w(scenario("none", layout), 1);
    for (const sim::MovementId m : {sim::movement_id(Approach::kEast, Turn::kLeft),
                                    sim::movement_id(Approach::kSouth, Turn::kStraight),
                                    sim::movement_id(Approach::kWest, Turn::kStraight)})
      w.spawn({m, -0.5, 0.0});
    HumanController human;
    MixedTraffic src(human, HumanConfig{});
    int crossed = 0;
    for (int i = 0; i < 600 && crossed < 3; ++i) {
      w.substep(src);
      crossed += static_cast<int>(w.events().crossed.size());
      w.clear_events();
    }
    EXPECT_EQ(crossed, 3) << layout << ": the three stand for ever";
    EXPECT_EQ(w.metrics().collisions, 0) << layout;
  }
}

TEST(Idm, UncontrolledTrafficCollides) {
  sim::World w(scenario("medium"), 1);
  auto idm = make_rule_controller("idm", ControlConfig{});
  EpisodeOptions opt;
  opt.decision_steps = 1000;
  const EpisodeResult r = run_episode(w, *idm, HumanConfig{}, opt);
  EXPECT_GT(r.metrics.collisions, 0);
}

// ---- Every registered rule controller ----------------------------------------------------

class RegisteredController : public ::testing::TestWithParam<std::string> {};

TEST_P(RegisteredController, IsMadeByItsNameAndActsEverySubstep) {
  const auto c = make_rule_controller(GetParam(), ControlConfig{});
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->name(), GetParam());
  EXPECT_TRUE(c->every_substep());
  const RuleControllerEntry* e = find_rule_controller(GetParam());
  ASSERT_NE(e, nullptr);
  EXPECT_GT(std::string(e->help).size(), 10u);
}

// Every registered controller but those that coordinate nothing: 'idm' collides on purpose
// (Idm.UncontrolledTrafficCollides).
std::vector<std::string> coordinating_controllers() {
  std::vector<std::string> out;
  for (const std::string& name : rule_controller_names())
    if (name != "idm") out.push_back(name);
  return out;
}

class CoordinatingController : public ::testing::TestWithParam<std::string> {};

TEST_P(CoordinatingController, SafeAndFlowingOnLowAndMedium) {
  for (const char* demand : {"low", "medium"})
    for (std::uint64_t seed : {1, 2, 3}) {
      sim::World w(scenario(demand), seed);
      auto c = make_rule_controller(GetParam(), ControlConfig{});
      EpisodeOptions opt;
      opt.decision_steps = 1000;
      const EpisodeResult r = run_episode(w, *c, HumanConfig{}, opt);
      const double demand_vph = std::string(demand) == "low" ? 600.0 : 1200.0;
      const double min_share = std::string(demand) == "low" ? 0.9 : 0.75;
      EXPECT_EQ(r.metrics.collisions, 0) << demand << seed;
      EXPECT_GE(r.metrics.throughput_vph, min_share * demand_vph) << demand << seed;
      EXPECT_EQ(r.metrics.inserted, r.metrics.exited + r.metrics.removed + r.metrics.present);
    }
}

std::string param_name(const ::testing::TestParamInfo<std::string>& p) { return p.param; }

INSTANTIATE_TEST_SUITE_P(All, RegisteredController, ::testing::ValuesIn(rule_controller_names()),
                         param_name);
INSTANTIATE_TEST_SUITE_P(All, CoordinatingController,
                         ::testing::ValuesIn(coordinating_controllers()), param_name);

TEST(RuleControllers, ConfigSectionsAreThoseOfControlConfig) {
  ControlConfig cc;
  std::set<std::string> sections;
  for (const config::KeyDoc& k : config::describe(config::visitor_of(cc)))
    sections.insert(k.key.substr(0, k.key.find('.')));
  std::set<std::string> named;
  for (const RuleControllerEntry& e : rule_controllers())
    for (const std::string& section : e.sections()) {
      EXPECT_TRUE(sections.count(section)) << e.name << " reads " << section;
      named.insert(section);
    }
  EXPECT_EQ(named, sections) << "a section of ControlConfig that no controller reads";
}

TEST(RuleControllers, NamesAreUnique) {
  const auto names = rule_controller_names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  EXPECT_EQ(rule_controller_list(", ").substr(0, 16), "idm, human, fcfs");
}

TEST(MixedTraffic, UncontrolledVehiclesBehaveAsHuman) {
  sim::ScenarioConfig cfg = scenario("medium");
  cfg.world.rv_rate = 0.5;
  sim::World w(cfg, 1);
  auto idm = make_rule_controller("idm", ControlConfig{});
  MixedTraffic src(*idm, HumanConfig{});
  int held_human = 0, held_controlled = 0;
  for (int i = 0; i < 3000; ++i) {
    w.substep(src);
    for (const auto& v : w.vehicles())
      if (v.in_control_zone(30.0) && v.command.kind == sim::Command::Kind::kHold)
        (v.controlled ? held_controlled : held_human)++;
  }
  EXPECT_GT(held_human, 0);
  EXPECT_EQ(held_controlled, 0);
}

TEST(Signal, NeverShowsConflictingGreens) {
  for (const char* layout : {"dedicated", "shared"}) {
    sim::LayoutConfig lc;
    lc.layout = config::parse_enum("layout", layout, sim::kLaneLayouts);
    const sim::Layout l(lc);
    SignalController signal(SignalConfig{});
    int greens = 0;
    for (double t = 0; t < 2 * signal.cycle_s(); t += 0.1) {
      for (sim::MovementId a = 0; a < sim::kNumControlledMovements; ++a) {
        if (signal.light(a, t) == SignalController::Light::kRed) continue;
        ++greens;
        for (sim::MovementId b = a + 1; b < sim::kNumControlledMovements; ++b)
          if (signal.light(b, t) != SignalController::Light::kRed) {
            EXPECT_FALSE(l.conflicts(a, b)) << layout << " t=" << t << " " << sim::movement_name(a)
                                            << " with " << sim::movement_name(b);
          }
      }
    }
    EXPECT_GT(greens, 0);
  }
}

TEST(Signal, HoldsOnRedAndRunsSafely) {
  sim::World w(scenario("medium"), 4);
  SignalController signal(SignalConfig{});
  MixedTraffic src(signal, HumanConfig{});
  for (int i = 0; i < 10000; ++i) {
    const std::vector<sim::Vehicle> before = w.vehicle_records();
    const double t = w.time_s();
    w.substep(src);
    // Nobody crosses on red unless it was already committed at the change (cannot stop).
    for (const auto& ev : w.events().crossed) {
      if (ev.movement >= sim::kNumControlledMovements) continue;
      for (const auto& v : before)
        if (v.id == ev.id && signal.light(ev.movement, t) == SignalController::Light::kRed) {
          EXPECT_GT(v.speed_mps * v.speed_mps / (2.0 * std::max(-v.d_m, 0.01)), 5.0)
              << "crossed on red at t=" << t;
        }
    }
    w.clear_events();
  }
  EXPECT_EQ(w.metrics().collisions, 0);
  EXPECT_GE(w.metrics().throughput_vph, 0.75 * 1200);
}

TEST(RuleControllers, UnknownNameListsAllowed) {
  try {
    make_rule_controller("nope", ControlConfig{});
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("allowed: " + rule_controller_list(", ")),
              std::string::npos)
        << e.what();
  }
}

// ---- allway_stop: the one-file example of docs/adding-a-controller.md --------------------

TEST(AllwayStop, FirstToStopGoesFirst) {
  // Each order once: the vehicle nearer its line stops first and must cross first.
  for (const bool south_first : {true, false}) {
    sim::World w(scenario("none"), 1);
    const auto s = w.spawn(
        {sim::movement_id(Approach::kSouth, Turn::kStraight), south_first ? -20.0 : -28.0, 8.0});
    const auto e = w.spawn(
        {sim::movement_id(Approach::kEast, Turn::kStraight), south_first ? -28.0 : -20.0, 8.0});
    auto stop = make_rule_controller("allway_stop", ControlConfig{});
    MixedTraffic src(*stop, HumanConfig{});
    std::map<sim::VehicleId, double> stopped, crossed;
    for (int i = 0; i < 400; ++i) {
      for (const sim::VehicleId id : {s, e}) {
        const int k = w.index_of(id);
        if (k >= 0 && w.vehicles()[k].stopped_at_line_s >= 0)
          stopped.try_emplace(id, w.vehicles()[k].stopped_at_line_s);
      }
      w.substep(src);
      for (const auto& ev : w.events().crossed) crossed[ev.id] = ev.time_s;
      w.clear_events();
    }
    ASSERT_EQ(crossed.size(), 2u) << south_first;
    ASSERT_EQ(stopped.size(), 2u) << "both stop before crossing";
    const sim::VehicleId first = south_first ? s : e, second = south_first ? e : s;
    EXPECT_LT(stopped[first], stopped[second]);
    EXPECT_LT(crossed[first], crossed[second]);
    EXPECT_GT(crossed[first], stopped[first]);
  }
}

TEST(AllwayStop, NeverTwoConflictingVehiclesInASharedZone) {
  for (const char* layout : {"dedicated", "shared"})
    for (const char* demand : {"medium", "high"}) {
      sim::World w(scenario(demand, layout), 1);
      auto stop = make_rule_controller("allway_stop", ControlConfig{});
      MixedTraffic src(*stop, HumanConfig{});
      int crossed_without_stopping = 0;
      for (int i = 0; i < 10000; ++i) {
        const std::vector<sim::Vehicle> before = w.vehicle_records();
        w.substep(src);
        ASSERT_EQ(simultaneous_zone_occupancy(w), 0)
            << layout << " " << demand << " t=" << w.time_s();
        for (const auto& ev : w.events().crossed)
          for (const auto& v : before)
            if (v.id == ev.id && ev.movement < sim::kNumControlledMovements &&
                v.stopped_at_line_s < 0)
              ++crossed_without_stopping;
        w.clear_events();
      }
      EXPECT_EQ(crossed_without_stopping, 0) << layout << " " << demand;
      EXPECT_EQ(w.metrics().collisions, 0) << layout << " " << demand;
      EXPECT_GT(w.metrics().crossed, 150) << layout << " " << demand;
    }
}

// The how-to shows the example as it is compiled: its first code block is the whole source
// file, its second an excerpt of the registry.
TEST(AllwayStop, IsShownVerbatimInTheHowTo) {
  const auto read = [](const std::string& path) {
    std::ifstream in(std::string(SACRWB_SOURCE_DIR) + "/" + path);
    EXPECT_TRUE(in) << path;
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string doc = read("docs/adding-a-controller.md");
  // The code block after `marker`, or "" when there is none.
  const auto block_after = [&doc](const std::string& marker) {
    const std::string open = marker + "\n```cpp\n";
    const std::size_t begin = doc.find(open);
    if (begin == std::string::npos) return std::string();
    const std::size_t code = begin + open.size();
    const std::size_t end = doc.find("```\n", code);
    return end == std::string::npos ? std::string() : doc.substr(code, end - code);
  };
  const std::string whole = block_after("<!-- src/control/allway_stop.cpp, verbatim -->");
  EXPECT_EQ(whole, read("src/control/allway_stop.cpp"))
      << "docs/adding-a-controller.md and src/control/allway_stop.cpp differ";
  const std::string entry = block_after("<!-- src/control/registry.cpp, excerpt -->");
  ASSERT_FALSE(entry.empty()) << "the how-to shows the registry entry";
  EXPECT_NE(read("src/control/registry.cpp").find(entry), std::string::npos)
      << "the registry entry in docs/adding-a-controller.md is not in src/control/registry.cpp";
}

}  // namespace
}  // namespace sacrwb::control

namespace sacrwb::control {
namespace {

// Records when each vehicle's front is inside each of its zone intervals.
struct Occupancy {
  std::map<std::pair<sim::VehicleId, sim::MovementId>, std::pair<double, double>> span;
  void record(const sim::World& w) {
    for (const auto& v : w.vehicles())
      for (const auto& z : w.layout().zones(v.movement))
        if (v.d_m >= z.begin_m && v.d_m < z.end_m) {
          auto [it, fresh] = span.try_emplace({v.id, z.other}, w.time_s(), w.time_s());
          if (!fresh) it->second.second = w.time_s();
        }
  }
};

TEST(Aim, TableNeverHoldsOverlappingReservations) {
  const sim::Layout layout{sim::LayoutConfig{}};
  AimConfig cfg;
  AimController aim(cfg);
  Rng rng(5, 0);
  int granted = 0;
  for (int id = 0; id < 3000; ++id) {
    const sim::MovementId m = static_cast<sim::MovementId>(rng.next_u64() % 8);
    const double start = rng.uniform(0, 300);
    std::vector<AimController::Window> w;
    for (const auto& z : layout.zones(m)) {
      const double t_in = start + rng.uniform(0, 3);
      w.push_back({z.other, t_in, t_in + rng.uniform(0.2, 3)});
    }
    granted += aim.try_grant(id, m, w) ? 1 : 0;
  }
  EXPECT_GT(granted, 100);
  for (const auto& [ia, a] : aim.granted())
    for (const auto& [ib, b] : aim.granted()) {
      if (ia >= ib || !layout.conflicts(a.movement, b.movement)) continue;
      for (const auto& wa : a.windows)
        for (const auto& wb : b.windows)
          if (wa.other == b.movement && wb.other == a.movement) {
            EXPECT_TRUE(wa.t_out_s + cfg.buffer_s <= wb.t_in_s ||
                        wb.t_out_s + cfg.buffer_s <= wa.t_in_s)
                << ia << " and " << ib;
          }
    }
}

// What AIM's vehicles did in one 1000 s episode (seed 3): vehicles that crossed without a grant,
// zone occupancies outside the reserved window (one sub-step of slack each side; the first is
// described), and collisions.
struct ReservationKeeping {
  int entered_without = 0, outside = 0;
  std::string first_outside;
  std::int64_t collisions = 0;
};

ReservationKeeping run_reservations(const char* layout, const char* demand, const AimConfig& cfg) {
  sim::World w(scenario(demand, layout), 3);
  AimController aim(cfg);
  MixedTraffic src(aim, HumanConfig{});
  Occupancy occ;
  std::map<sim::VehicleId, AimController::Reservation> all_grants;
  ReservationKeeping out;
  for (int i = 0; i < 10000; ++i) {
    w.substep(src);
    for (const auto& [id, r] : aim.granted()) all_grants.try_emplace(id, r);
    for (const auto& ev : w.events().crossed)
      if (ev.movement < sim::kNumControlledMovements && !all_grants.count(ev.id))
        ++out.entered_without;
    occ.record(w);
    w.clear_events();
  }
  for (const auto& [key, span] : occ.span) {
    const auto it = all_grants.find(key.first);
    if (it == all_grants.end()) continue;
    for (const auto& win : it->second.windows)
      if (win.other == key.second &&
          (span.first < win.t_in_s - 0.15 || span.second > win.t_out_s + 0.15)) {
        if (out.outside++ > 0) continue;
        std::ostringstream m;
        m << "vehicle " << key.first << " zone with " << sim::movement_name(key.second)
          << " occupied [" << span.first << ", " << span.second << "] reserved [" << win.t_in_s
          << ", " << win.t_out_s << "]";
        out.first_outside = m.str();
      }
  }
  out.collisions = w.metrics().collisions;
  return out;
}

TEST(Aim, ReservationsNeverOverlapAndVehiclesKeepToThem) {
  for (const char* demand : {"medium", "high"}) {
    const ReservationKeeping r = run_reservations("dedicated", demand, AimConfig{});
    EXPECT_EQ(r.entered_without, 0) << demand;
    EXPECT_EQ(r.outside, 0) << demand << ": " << r.first_outside;
    EXPECT_EQ(r.collisions, 0) << demand;
  }
}

// Without a buffer nothing absorbs a vehicle that is later than its windows. On the shared
// layout a vehicle of a movement that merges into the same exit lane becomes the leader once it
// is on that lane, and its IDM interaction slowed the follower by up to half a second behind
// its windows (collisions at buffer 0 and 0.1): plans now drive behind such granted vehicles.
TEST(Aim, WithoutABufferVehiclesKeepToTheirReservationsWhereMovementsMerge) {
  AimConfig cfg;
  cfg.buffer_s = 0.0;
  for (const char* demand : {"medium", "high"}) {
    const ReservationKeeping r = run_reservations("shared", demand, cfg);
    EXPECT_EQ(r.entered_without, 0) << demand;
    EXPECT_EQ(r.outside, 0) << demand << ": " << r.first_outside;
    EXPECT_EQ(r.collisions, 0) << demand;
  }
}

// Counts the requests 'aim' makes in each sub-step, and whether a controlled lane head entered
// the control zone in it.
class RequestCounter final : public Controller {
 public:
  explicit RequestCounter(const AimConfig& cfg) : aim_(cfg) {}
  std::string name() const override { return "aim"; }
  ZoneGuard* guard() override { return aim_.guard(); }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    const std::int64_t before = aim_.guard()->counts().requests;
    aim_.command(view, sink);
    if (aim_.guard()->counts().requests == before) return;
    const double dt = view.config().world.dt_s;
    bool entered = false;
    for (const auto& v : view.vehicles())
      entered = entered ||
                (v.controlled && v.zone_entered_s >= 0 && view.time_s() - v.zone_entered_s < dt);
    (entered ? asked_at_entry : asked_off_entry).push_back(view.time_s());
  }
  std::vector<double> asked_at_entry, asked_off_entry;  // times of sub-steps with requests

 private:
  AimController aim_;
};

// A rejected lane head asks again only where the clock crosses a multiple of the interval: at
// 1 s the decision steps, as before the key existed.
TEST(Aim, AsksAgainOnlyOnTheRequestIntervalsGrid) {
  std::int64_t previous = -1;
  for (const double interval : {1.0, 0.5, 0.3}) {
    sim::World w(scenario("high"), 7);
    AimConfig cfg;
    cfg.request_interval_s = interval;
    RequestCounter c(cfg);
    const auto r = run_episode(w, c, HumanConfig{}, EpisodeOptions{300, "", {}});
    EXPECT_EQ(r.metrics.collisions, 0) << interval;
    ASSERT_GT(c.asked_off_entry.size(), 50u) << interval;
    for (double t : c.asked_off_entry) {
      const double k = std::round(t / interval);
      ASSERT_NEAR(t, k * interval, 1e-6) << interval;
    }
    // Asking more often asks more.
    const auto n = static_cast<std::int64_t>(c.asked_off_entry.size());
    EXPECT_GT(n, previous) << interval;
    previous = n;
  }
}

// 'aim_slots' over one episode: grants of a later slot, and zone crossings of granted vehicles
// outside their windows (strictly: the plans replay the simulator's integration).
struct SlotKeeping {
  std::int64_t slots = 0, outside = 0, collisions = 0, crossed = 0;
  std::string first_outside;
};

SlotKeeping run_slots(const char* layout, const char* demand, double scale, double rv_rate,
                      std::uint64_t seed) {
  sim::ScenarioConfig sc = scenario(demand, layout);
  sc.demand.scale = scale;
  sc.world.rv_rate = rv_rate;
  sim::World w(sc, seed);
  AimController aim(AimConfig{}, GuardConfig{}, HumanConfig{}, true);
  EXPECT_EQ(aim.name(), "aim_slots");
  MixedTraffic src(aim, HumanConfig{});
  std::map<sim::VehicleId, double> last_d;
  SlotKeeping out;
  for (int i = 0; i < 6000; ++i) {
    w.substep(src);
    for (const auto& [id, r] : aim.granted()) {
      const int k = w.index_of(id);
      if (k < 0) continue;
      const sim::Vehicle& v = w.vehicle_records()[k];
      const auto [it, fresh] = last_d.try_emplace(id, v.d_m);
      const auto& zones = w.layout().zones(v.movement);
      for (std::size_t z = 0; !fresh && z < zones.size(); ++z) {
        const bool in = it->second < zones[z].begin_m && v.d_m >= zones[z].begin_m;
        const bool left = it->second < zones[z].end_m && v.d_m >= zones[z].end_m;
        const auto& win = r.windows[z];
        if ((in && w.time_s() < win.t_in_s - 1e-9) || (left && w.time_s() > win.t_out_s + 1e-9)) {
          if (out.outside++ > 0) continue;
          std::ostringstream m;
          m << "vehicle " << id << (in ? " entered" : " left") << " its zone with "
            << sim::movement_name(win.other) << " at " << w.time_s() << " s, window [" << win.t_in_s
            << ", " << win.t_out_s << "]";
          out.first_outside = m.str();
        }
      }
      it->second = v.d_m;
    }
    w.clear_events();
  }
  out.slots = aim.guard()->counts().slots;
  out.collisions = w.metrics().collisions_controlled;
  out.crossed = w.metrics().crossed;
  return out;
}

// A vehicle kept to a later slot slows early and crosses within its windows; nothing collides,
// on either layout, at and beyond high demand, with and without human drivers.
TEST(AimSlots, VehiclesOnLaterSlotsCrossWithinTheirWindows) {
  struct Cell {
    const char* layout;
    const char* demand;
    double scale, rv_rate;
  };
  for (const Cell& c : {Cell{"dedicated", "high", 1.5, 1.0}, Cell{"shared", "high", 1.0, 1.0},
                        Cell{"shared", "medium", 1.0, 0.5}, Cell{"dedicated", "high", 1.0, 0.75}})
    for (const std::uint64_t seed : {1, 2}) {
      const SlotKeeping r = run_slots(c.layout, c.demand, c.scale, c.rv_rate, seed);
      const std::string cell = std::string(c.layout) + " " + c.demand + " x" +
                               std::to_string(c.scale) + " rv " + std::to_string(c.rv_rate) +
                               " seed " + std::to_string(seed);
      EXPECT_GT(r.slots, 4) << cell;
      EXPECT_GT(r.crossed, 150) << cell;
      EXPECT_EQ(r.outside, 0) << cell << ": " << r.first_outside;
      EXPECT_EQ(r.collisions, 0) << cell;
    }
}

// 'aim' (or 'aim_slots') behind an order of passage set every sub-step.
class Ordered final : public Controller {
 public:
  using Order = std::function<ZoneGuard::Ordering(const sim::TrafficView&)>;
  Ordered(bool slots, Order order)
      : aim_(AimConfig{}, GuardConfig{}, HumanConfig{}, slots), order_(std::move(order)) {}
  std::string name() const override { return aim_.name(); }
  ZoneGuard* guard() override { return aim_.guard(); }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    aim_.guard()->set_ordering(order_(view));
    aim_.command(view, sink);
  }

 private:
  AimController aim_;
  Order order_;
};

// The controlled lane heads in the order the vehicles are stored (today's order of asking).
std::vector<sim::VehicleId> heads_as_stored(const sim::TrafficView& view) {
  std::vector<sim::VehicleId> out;
  for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i) {
    const sim::ObservedVehicle& v = view.vehicles()[i];
    if (v.controlled && v.movement < sim::kNumControlledMovements &&
        view.lane_head(view.layout().route(v.movement).approach_link) == i)
      out.push_back(v.id);
  }
  return out;
}

// With today's order the layer and 'aim' do exactly what they do without one; another order
// changes the run.
TEST(Ordering, TodaysOrderChangesNothingBitForBit) {
  for (const char* layout : {"dedicated", "shared"})
    for (const bool slots : {false, true}) {
      auto run = [&](const Ordered::Order& order, std::vector<std::uint64_t>& hashes) {
        sim::World w(scenario("high", layout), 5);
        std::unique_ptr<Controller> c;
        if (order)
          c = std::make_unique<Ordered>(slots, order);
        else
          c = std::make_unique<AimController>(AimConfig{}, GuardConfig{}, HumanConfig{}, slots);
        MixedTraffic src(*c, HumanConfig{});
        for (int k = 0; k < 3000; ++k) {
          w.substep(src);
          hashes.push_back(w.state_hash());
          w.clear_events();
        }
      };
      std::vector<std::uint64_t> plain, today, reversed;
      run({}, plain);
      run(
          [](const sim::TrafficView& v) {
            return ZoneGuard::Ordering{heads_as_stored(v), {}};
          },
          today);
      run(
          [](const sim::TrafficView& v) {
            auto heads = heads_as_stored(v);
            std::reverse(heads.begin(), heads.end());
            return ZoneGuard::Ordering{heads, {}};
          },
          reversed);
      EXPECT_EQ(plain, today) << layout << (slots ? " aim_slots" : " aim");
      EXPECT_NE(plain, reversed) << layout << (slots ? " aim_slots" : " aim");
    }
}

// A deferred head gets no grant and stops before its line; once no longer deferred it goes.
TEST(Ordering, ADeferredHeadStopsBeforeItsLine) {
  for (const bool slots : {false, true}) {
    sim::World w(scenario("medium"), 3);
    const sim::MovementId ns = sim::movement_id(Approach::kNorth, Turn::kStraight);
    const sim::MovementId nl = sim::movement_id(Approach::kNorth, Turn::kLeft);
    constexpr double kDeferUntil_s = 200.0;
    Ordered c(slots, [&](const sim::TrafficView& v) {
      ZoneGuard::Ordering o;
      if (v.time_s() < kDeferUntil_s)
        for (sim::VehicleId id : heads_as_stored(v)) {
          const sim::MovementId m = v.vehicles()[v.index_of(id)].movement;
          if (m == ns || m == nl) o.deferred.push_back(id);
        }
      return o;
    });
    MixedTraffic src(c, HumanConfig{});
    int north_crossed_deferred = 0, north_crossed_after = 0, others = 0;
    for (int k = 0; k < 6000; ++k) {
      w.substep(src);
      for (const auto& ev : w.events().crossed) {
        const bool north = ev.movement == ns || ev.movement == nl;
        if (north && w.time_s() < kDeferUntil_s) ++north_crossed_deferred;
        if (north && w.time_s() >= kDeferUntil_s + 5.0) ++north_crossed_after;
        if (!north) ++others;
      }
      if (w.time_s() < kDeferUntil_s) {
        for (const auto& [id, r] : c.guard()->granted())
          ASSERT_TRUE(r.movement != ns && r.movement != nl) << id << " granted while deferred";
      }
      w.clear_events();
    }
    EXPECT_EQ(north_crossed_deferred, 0);
    EXPECT_GT(north_crossed_after, 10);
    EXPECT_GT(others, 100);
    EXPECT_EQ(w.metrics().collisions, 0);
  }
}

}  // namespace
// On the shared layout two movements merge into one exit lane; with the paper's 10 m jam gap a
// follower that entered right after the leader's merge window braked inside the box, behind
// its own windows, and was hit by a crossing vehicle (found by `sacrwb compare`).
TEST(Aim, NoCollisionsWhereMovementsMergeIntoOneExitLane) {
  for (const std::uint64_t seed : {1, 2, 3, 4}) {
    sim::World w(scenario("medium", "shared"), seed);
    AimController aim;
    const auto r = run_episode(w, aim, HumanConfig{}, EpisodeOptions{600, "", {}});
    EXPECT_GT(r.metrics.crossed, 150) << seed;
    EXPECT_EQ(r.metrics.collisions, 0) << seed;
  }
}

}  // namespace sacrwb::control
