// The controller contract: every baseline and every learned policy turns a read-only traffic
// view into commands for the vehicles in the control zone. Rule controllers decide go/hold
// every sub-step; learned ones act at decision steps. The rule controllers are registered by
// name in one table (src/control/registry.cpp); docs/adding-a-controller.md shows how to add one.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/core/config.h"
#include "sacrwb/sim/backend.h"

namespace sacrwb::control {

class ZoneGuard;

// Human drivers: all alike (today's model and the paper's tables), or each with its own
// critical gap and reaction time drawn from bounded distributions.
enum class DriverMix : std::uint8_t { kIdentical, kHeterogeneous };
inline constexpr config::EnumNames<DriverMix, 2> kDriverMixes{
    {{DriverMix::kIdentical, "identical"}, {DriverMix::kHeterogeneous, "heterogeneous"}}};

// One driver's parameters of the human rule.
struct DriverTraits {
  double critical_gap_s;  // a moving foe due at the shared zone sooner blocks entry
  double reaction_s;      // time stopped at the line before it may go
};

// Gap-acceptance parameters of the 'human' controller. Heterogeneous drivers draw each trait
// from a symmetric triangular distribution on [min, max] (mode at the midpoint: the mean of
// the default critical gap range is the identical drivers' 3.0 s).
struct HumanConfig {
  double critical_gap_s = 3.0;      // identical drivers' critical gap
  double braking_decel_mps2 = 0.5;  // a foe decelerating harder is taken to be stopping
  DriverMix drivers = DriverMix::kIdentical;
  double critical_gap_min_s = 2.0, critical_gap_max_s = 4.0;  // heterogeneous
  double reaction_min_s = 0.5, reaction_max_s = 1.5;          // heterogeneous; identical: 0

  void visit(config::Visitor& v);
  void validate() const;
  // The traits that make a driver enter soonest (smallest gap and reaction time) and latest.
  DriverTraits most_aggressive() const;
  DriverTraits most_cautious() const;
  // The traits of the driver whose seeded coin is `tiebreak` (a hash of the coin gives the
  // draws, so they add none to a backend's random stream).
  DriverTraits traits(double tiebreak) const;
};

// Fixed-time signal: four phases (N/S straight, N/S left, E/W straight, E/W left). Default
// green from a sweep at medium demand, seeds 1-3 (mean delay): 9-18 s give 44-53 s, while
// 6, 8 and 12 s give 67-105 s; 10 s (a 60 s cycle) sits inside the good range.
struct SignalConfig {
  double green_s = 10.0;
  double yellow_s = 3.0;
  double all_red_s = 2.0;

  void visit(config::Visitor& v);
};

// Reservation-based FCFS (Dresner & Stone). Default buffer from a sweep over 0, 0.1, 0.25 and
// 0.5 s, both layouts, both IDM presets, low to high demand, >= 30,000 crossed per cell
// (scripts/aim_buffer_sweep.sh, results/aim_buffer/table.md): every buffer has 0 collisions,
// and delay grows with it (high demand, paper's scenario: 3.7 s at 0, 42.1 s at 0.5). The
// plans replay the simulator's own integration, so on the built-in simulator none is needed.
struct AimConfig {
  double buffer_s = 0.0;     // added on both sides of every reserved window, s
  double max_plan_s = 60.0;  // longest plan that may be requested
  // An ungranted lane head asks on entering the control zone and then whenever the clock
  // crosses a multiple of this, s. Default from a sweep over 0.1-2 s, both layouts, rv_rate 1
  // and 0.5, low to 1.5 x high demand, >= 30,000 crossed per cell on tuning seeds 2001-2003
  // (scripts/aim_cadence_sweep.sh, results/aim_cadence/table.md): 0.5 s is within the best
  // interval's delay plus its 95 % half-width in all 20 cells, 1 s (the decision step, used
  // before) in 13; docs/aim.md has why asking more often can be worse.
  double request_interval_s = 0.5;
  // 'aim_slots' only: added to buffer_s, s. A vehicle on a slot crosses its line slowly and is
  // slowed for longer by traffic ahead on its exit lane, which its plan sees only as far as
  // granted vehicles' own plans go: without it, one collision in 30,716 crossings on the shared
  // layout at rv 0.75, medium demand (docs/aim.md).
  double slot_buffer_s = 0.1;
  // Controlled vehicles in the control zone without a grant drive this share of the way from
  // the hold at the line to full acceleration, as the learned manager's constant blend does
  // (manager.fixed_action a is the share (a + 1) / 2); the safety layer still stops them before
  // the line unless granted. 0: the hold (docs/aim.md).
  double approach_blend = 0.0;

  void visit(config::Visitor& v);
};

// The safety layer around human drivers (control/zone_guard.h), shared by every controller that
// drives behind it. Its buffer covers what a human driver's predicted occupancy cannot: a
// driver inside the box slows down behind a leader or yields to a foe. Default from a sweep at
// high demand (configs/mixed.toml cells, 3 seeds x 8 episodes): 0.25 and 0.5 s both had no
// collision; 0.5 s is the wider margin, and 1 s cost the shielded SAC-RWB 3 % throughput at
// rv_rate 0.25 (1397 against 1435 veh/h).
struct GuardConfig {
  double human_buffer_s = 0.5;

  void visit(config::Visitor& v);
  void validate() const;
};

// The ordering rules ('order_*', control/ordering.h) and the lookahead manager's candidates.
struct OrderingConfig {
  // A head that entered the control zone this long ago is never made to wait, so no order
  // starves a lane, s.
  double max_defer_wait_s = 20.0;
  std::int64_t max_groups = 12;  // groups of compatible movements (control/groups.h)

  void visit(config::Visitor& v);
};

// The lookahead manager ('lookahead', control/lookahead.h).
struct LookaheadConfig {
  // Defaults from a sweep on tuning seeds 2001-2003 (docs/ordering.md): at shared-layout high
  // demand a 10 s horizon with 1 s commitment gave 73.7 s delay, 20 s with 2 s 43.3 s, and
  // longer horizons or commitments no less.
  double horizon_s = 20.0;   // each candidate is rolled out this far, s
  std::int64_t futures = 2;  // sampled futures, the same for every candidate
  // Comma-separated rules scored each decision step (control/ordering.h: kOrderRules).
  std::string candidates = "today,earliest,queue,group,platoon,gap,later";
  std::int64_t max_later = 4;  // 'later': at most this many heads tried, nearest first
  double commit_s = 2.0;       // a candidate orders the rollout this long, then the base rule, s
  double reach_m = 1000.0;     // vehicles this close before their line (or past it) count, m
  // Arrival rates start from this prior, weighted as prior_s of observation.
  double prior_vph = 150.0;
  double prior_s = 120.0;
  bool slots = true;  // base rule: 'aim_slots' (true) or 'aim'
  // While a human driver is in view, the best order is scored once more with ungranted
  // controlled vehicles approaching at this aim.approach_blend (docs/ordering.md), and the
  // approach that scores less is applied; equal to aim.approach_blend: no such candidate.
  double approach_blend = 0.5;

  void visit(config::Visitor& v);
  void validate() const;
  std::vector<std::string> candidate_names() const;
};

struct ControlConfig {
  HumanConfig human;
  GuardConfig guard;
  SignalConfig signal;
  AimConfig aim;
  OrderingConfig ordering;
  LookaheadConfig lookahead;
  void visit(config::Visitor& v);
};

class Controller : public sim::CommandSource {
 public:
  virtual std::string name() const = 0;
  // True: command() runs every sub-step; false: once per decision step (learned policies).
  virtual bool every_substep() const { return true; }
  // Per-episode figures of the controller itself (a shield's intervention rate), next to the
  // backend's metrics in `eval`; counted from the last begin_episode(). Each key needs its row
  // in the metric table (sim/metric_table.h), which says how a grid's nodes combine it.
  virtual void begin_episode() {}
  virtual std::vector<std::pair<std::string, double>> episode_metrics() const { return {}; }
  // The safety layer this controller drives behind (control/zone_guard.h), run last in every
  // sub-step by the runner; nullptr: none.
  virtual ZoneGuard* guard() { return nullptr; }
  // A rule controller keeps its own intersection's state only (its safety layer included);
  // learned controllers, which share a policy, say otherwise.
  bool concurrent() const override { return true; }
};

// ---- Registry of rule controllers --------------------------------------------------------

// One registered rule controller: the name `--controller` takes, how to make it, the sections
// of ControlConfig it reads, and one line for help texts.
struct RuleControllerEntry {
  const char* name;
  std::unique_ptr<Controller> (*make)(const ControlConfig& cfg);
  const char* config_sections;  // "human", "aim guard", ... (space-separated); "" when none
  const char* help;
  // config_sections split at the spaces.
  std::vector<std::string> sections() const;
};

// Every rule controller, in the order help texts and error messages list them.
const std::vector<RuleControllerEntry>& rule_controllers();
// The entry called `name`, or nullptr.
const RuleControllerEntry* find_rule_controller(const std::string& name);
std::vector<std::string> rule_controller_names();
// The names joined by `separator`: "idm, human, ..." for errors, "idm | human | ..." for help.
std::string rule_controller_list(const std::string& separator);
// Throws ConfigError naming the allowed controllers when `name` is not registered.
std::unique_ptr<Controller> make_rule_controller(const std::string& name, const ControlConfig& cfg);

// Helpers shared by the rule controllers.
namespace rules {

// Hold every vehicle in the control zone that is not at the head of its lane; right turns
// (uncontrolled, conflict-free) drive freely. Calls decide(head_index) for the head vehicle
// of each approach lane in the zone and applies its answer (true = go).
template <class Decide>
void for_each_lane(const sim::TrafficView& view, sim::CommandSink& sink, Decide&& decide);

// True when the road beyond the box has room for vehicle `index` at IDM's spacing at the speed
// limit (its length, the jam distance and T x v_max), so it can leave the box without braking
// for the queue ahead: in a network the next intersection's queue may reach back. Every rule
// controller lets a lane head go only then; always true off a network.
bool exit_room(const sim::TrafficView& view, int index);

// True in the first sub-step of a decision interval: when a controller that runs every
// sub-step but decides once per interval ('aim's requests, the learned manager) decides.
bool decision_due(const sim::TrafficView& view);

// True while a foe vehicle of a conflicting movement occupies its side of the zone shared
// with movement m, or is inside the box and has not yet cleared it.
// `ignore`: a vehicle to leave out (kNoVehicle: none).
bool zone_blocked(const sim::TrafficView& view, const sim::ConflictZone& z,
                  sim::VehicleId ignore = sim::kNoVehicle);

}  // namespace rules

}  // namespace sacrwb::control

#include "sacrwb/control/controller_inl.h"
