// The one safety layer between controllers and the vehicles they drive: who may occupy which
// conflict zone when (docs/safety.md). It runs last in every simulation sub-step, after every
// controller and the 'human' model have written their commands, so no controlled vehicle's
// passage bypasses it:
//  - Controlled vehicles hold reservations: the time windows their planned trajectory spends in
//    each conflict zone. Windows of conflicting controlled movements never overlap (widened by
//    a buffer; movements merging into one exit lane also keep IDM's desired headway).
//  - Human drivers hold none. A controlled vehicle may pass its last point of stopping before
//    the line only if no human driver may enter one of its zones before it clears it, under
//    the human rule (control/human.h) with the most aggressive parameters the drivers'
//    distribution allows; any tie only the seeded coin would break counts as "the human may
//    go". Otherwise it is braked to a stop before the line.
//  - A reservation granted early (an intersection manager asking ahead) is re-checked against
//    the human drivers every sub-step until the vehicle commits, and withdrawn if it fails.
//  - Wait-for cycles at the line (a controlled vehicle held for a human driver who is waiting
//    for it, by a tie the coin broke) are detected from what is observable and broken: once
//    the human has stood at its line longer than any driver's reaction time while its rule,
//    with the controlled vehicle ignored, would let even the most cautious driver go.
// The layer's whole state is a copyable struct (snapshot/restore).
// Units: m, s, m/s, m/s^2.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/human.h"

namespace sacrwb::control {

class ZoneGuard final : public sim::CommandSource {
 public:
  // Set by the controller that drives behind the layer ('aim': its own section).
  struct Reservations {
    double buffer_s = 0.0;     // added on both sides of every reserved window
    double max_plan_s = 60.0;  // a plan that does not clear its zones within this is not granted
    // Timed slots (request_slot): a vehicle on one reaches its line slowly and is then slowed
    // by whatever is ahead on its exit lane for longer, so plans follow a granted leader's own
    // slow track instead of its current speed, and no request may merge into an exit lane
    // ahead of a vehicle granted before it (whose plan did not count on it).
    bool slots = false;
  };
  struct Window {
    sim::MovementId other;   // the zone shared with this movement
    double t_in_s, t_out_s;  // front enters / leaves its interval of the zone
  };
  // One sample per sub-step of a planned trajectory, from now.
  struct Sample {
    double t_s, d_m, v_mps, a_mps2;
  };
  struct Reservation {
    sim::MovementId movement;
    std::vector<Window> windows;
    bool committed = false;  // past its last point of stopping: never withdrawn
    // A timed slot: up to its line the vehicle keeps to this speed (slowing at kSlotDecel),
    // which brings it to the line at the slot's time; < 0: none, it drives on.
    double cruise_mps = -1.0;
    std::vector<Sample> slow;  // the plan's slow track (followed by later plans, see simulate)
  };
  struct Plan {
    std::vector<Sample> fast, slow;  // free road; behind the leader and merging grants
    std::vector<Window> windows;     // entry on the fast track, exit on the slow one
    bool empty() const { return windows.empty() && fast.empty(); }
  };
  struct Counts {
    std::int64_t grants = 0, withdrawn = 0, holds = 0, cycle_breaks = 0, forced = 0;
    std::int64_t requests = 0;       // request() calls, granted or not
    std::int64_t slots = 0;          // grants of a timed slot (request_slot)
    std::int64_t slot_upgrades = 0;  // timed slots moved earlier (improve_slot)
    double granted_speed_mps = 0.0;  // summed over request() grants: speed when granted
    double granted_span_s = 0.0;     // summed over them: first zone entry to last zone exit
  };
  // An order of passage (an ordering rule or manager sets it, typically every decision step):
  // the ungranted lane heads in `first` ask before the others, in that order; a head in
  // `deferred` gets no grant and is braked to a stop before its line while it can still stop
  // (one that can no longer stop is handled as without an order). Empty: as without one.
  struct Ordering {
    std::vector<sim::VehicleId> first;
    std::vector<sim::VehicleId> deferred;
  };
  struct State {
    std::map<sim::VehicleId, Reservation> granted;  // ordered: deterministic iteration
    Ordering ordering;
    // Controlled vehicle -> the human drivers found waiting for it (ignored by its requests).
    std::map<sim::VehicleId, std::vector<sim::VehicleId>> waited_for;
    // Controlled vehicle -> human drivers that blocked its last request.
    std::map<sim::VehicleId, std::vector<sim::VehicleId>> blocked_by;
    std::vector<sim::VehicleId> braked;  // distinct vehicles braked since take_braked()
    Counts counts;
  };

  ZoneGuard(const Reservations& reservations, const GuardConfig& cfg, const HumanConfig& human);

  // Runs last in a sub-step: withdraws, grants, holds and breaks cycles (see above). Writes
  // only commands of controlled vehicles.
  void apply(const sim::TrafficView& view, sim::CommandSink& sink);
  // The same, as a command source (the environment's last word in training).
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override { apply(view, sink); }

  // Asks for a reservation for the controlled vehicle at `index` driving on from now; grants
  // it when it fits every controlled reservation and no human driver may take a zone first.
  bool request(const sim::TrafficView& view, int index);
  // A timed slot: when the request does not fit now, grants the fastest cruise speed below
  // the vehicle's own (kSlotSpeedStep apart, down to kSlotMinSpeed) whose plan fits; the
  // vehicle then slows early to reach its line later, at speed, instead of stopping there.
  bool request_slot(const sim::TrafficView& view, int index);
  // A vehicle on a timed slot that can still stop asks for an earlier one (now, or a faster
  // cruise); keeps its slot when none fits.
  bool improve_slot(const sim::TrafficView& view, int index);
  // An intersection manager asking ahead: requests a reservation for every controlled lane
  // head in the control zone that holds none, those of the order's `first` list first.
  // Returns how many were granted.
  int ask_ahead(const sim::TrafficView& view);

  // The order of passage until the next call (see Ordering).
  void set_ordering(Ordering ordering) { s_.ordering = std::move(ordering); }
  const Ordering& ordering() const { return s_.ordering; }
  bool is_deferred(sim::VehicleId id) const;
  // The controlled lane heads in the control zone that hold no reservation, those of the
  // order's `first` list first (in its order), then the others in approach-link order.
  std::vector<int> heads_in_order(const sim::TrafficView& view) const;

  // The planned trajectory of vehicle `index` and its windows (empty when longer than
  // max_plan_s); cruise_mps >= 0: on a timed slot at that speed.
  Plan plan(const sim::TrafficView& view, int index, double cruise_mps = -1.0) const;
  // True when the windows (widened by the buffer) overlap no reservation of a foe.
  bool fits(sim::MovementId m, const std::vector<Window>& windows) const;
  // Grants without checking humans (tests, the controlled-only table).
  bool try_grant(sim::VehicleId id, sim::MovementId m, std::vector<Window> windows);
  // The human drivers that may enter a zone of vehicle `index` before it clears it on `p`;
  // empty when there are none.
  std::vector<sim::VehicleId> humans_in_the_way(const sim::TrafficView& view, int index,
                                                const Plan& p) const;

  const std::map<sim::VehicleId, Reservation>& granted() const { return s_.granted; }
  bool is_granted(sim::VehicleId id) const { return s_.granted.count(id) > 0; }
  const Counts& counts() const { return s_.counts; }
  // How many distinct controlled vehicles the layer braked since the last call (a shield's
  // interventions over a decision interval).
  std::int64_t take_braked();
  // The vehicles braked since the last take_braked().
  const std::vector<sim::VehicleId>& braked() const { return s_.braked; }
  void reset_counts() { s_.counts = {}; }

  // Forgets every reservation (a new episode: vehicle ids start again).
  void reset() { s_ = State{}; }
  State snapshot() const { return s_; }
  void restore(const State& s) { s_ = s; }

 private:
  std::vector<Sample> simulate(const sim::TrafficView& view, int index, bool behind_leader,
                               double cruise_mps) const;
  // Grants `p` to vehicle `index` (cruise_mps as in Reservation), counting it.
  void grant(const sim::TrafficView& view, int index, Plan p, double cruise_mps);
  // Grants the fastest timed slot with a cruise speed of at least floor_mps that fits.
  bool grant_fastest_slot(const sim::TrafficView& view, int index, double floor_mps);
  void set_merge_headways(const sim::TrafficView& view);
  void forget_finished(const sim::TrafficView& view);
  void break_cycles(const sim::TrafficView& view);

  Reservations res_;
  GuardConfig cfg_;
  HumanConfig human_;
  HumanController rule_;  // the human rule, for the cycle breaker's "would it go" question
  std::array<std::array<double, sim::kNumMovements>, sim::kNumMovements> merge_headway_s_{};
  bool merge_headway_set_ = false;
  State s_;
};

}  // namespace sacrwb::control
