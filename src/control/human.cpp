#include "sacrwb/control/human.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "sacrwb/core/units.h"
#include "sacrwb/sim/stopping.h"

namespace sacrwb::control {
namespace {

using human_rule::kFoeMinToLine_m;
using human_rule::kMovingSpeed_mps;
using human_rule::kTie_s;

// True when approach `other` is on the right of a driver coming from `ego` (right-hand
// traffic: the next approach counterclockwise, i.e. the previous one in compass order).
bool on_right_of(sim::Approach other, sim::Approach ego) {
  return static_cast<int>(other) == (static_cast<int>(ego) + 3) % sim::kNumApproaches;
}

// Right-before-left, then straight before left, for two drivers who stopped together: 1 = the
// one on movement `foe` first, 0 = the one on `ego` first, -1 = the rule does not decide.
int rule_order(sim::MovementId foe, sim::MovementId ego) {
  const sim::Movement mu = sim::movement_of(foe), me = sim::movement_of(ego);
  if (on_right_of(mu.approach, me.approach)) return 1;
  if (on_right_of(me.approach, mu.approach)) return 0;
  if (mu.turn != me.turn) return mu.turn == sim::Turn::kStraight ? 1 : 0;
  return -1;
}

bool conflict(const sim::Layout& layout, sim::MovementId a, sim::MovementId b) {
  for (const sim::ConflictZone& z : layout.zones(a))
    if (z.other == b) return true;
  return false;
}

// The lane heads that stopped in the same sub-step as one of them (a fixed array: the rule
// asks this for every plan sample of the safety layer, so no allocation).
struct Tie {
  std::array<sim::MovementId, sim::kNumMovements> movement{};
  int size = 0;
};

// True when rule_order over the conflicting pairs of a tie goes round: each of them yields to
// another.
bool is_cyclic(const sim::Layout& layout, const Tie& tie) {
  if (tie.size < 3) return false;
  for (int a = 0; a < tie.size; ++a) {
    bool yields = false;
    for (int b = 0; b < tie.size && !yields; ++b)
      yields = a != b && conflict(layout, tie.movement[a], tie.movement[b]) &&
               rule_order(tie.movement[b], tie.movement[a]) == 1;
    if (!yields) return false;
  }
  return true;
}
}  // namespace

HumanController::HumanController(const HumanConfig& cfg) : cfg_(cfg) { cfg_.validate(); }

void HumanController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  const double t = view.time_s();
  rules::for_each_lane(view, sink, [&](int head) {
    const sim::ObservedVehicle& v = view.vehicles()[head];
    if (v.stopped_at_line_s < 0) return false;
    const DriverTraits traits = this->traits(view, head);
    if (t - v.stopped_at_line_s < traits.reaction_s - kTie_s) return false;
    return may_enter(view, head, Judgement{traits});
  });
}

bool HumanController::within_critical_gap(const sim::ObservedVehicle& u, const sim::ConflictZone& z,
                                          double b_comfort_mps2, double critical_gap_s) const {
  if (u.crossed || u.speed_mps < kMovingSpeed_mps) return false;
  const bool cannot_stop =
      sim::cannot_stop_before_line(u.speed_mps, -u.d_m, b_comfort_mps2, kFoeMinToLine_m);
  const bool braking = u.acc_mps2 < -cfg_.braking_decel_mps2;
  if (braking && !cannot_stop) return false;
  const double eta = (z.other_begin_m - u.d_m) / u.speed_mps;
  return eta < critical_gap_s;
}

int HumanController::priority_without_coin(const sim::TrafficView& view, int foe, int ego_index) {
  const sim::ObservedVehicle& u = view.vehicles()[foe];
  const sim::ObservedVehicle& ego = view.vehicles()[ego_index];
  if (u.stopped_at_line_s < ego.stopped_at_line_s - kTie_s) return 1;
  if (u.stopped_at_line_s > ego.stopped_at_line_s + kTie_s) return 0;
  // The lane heads that stopped with these two. Right-before-left (then straight before left)
  // orders each pair of them; when the order of the conflicting pairs goes round in a circle
  // (all four approaches, or three where a pair across the box conflicts) nobody would go by
  // it, and a seeded coin decides every pair of the tie.
  Tie tie;
  for (int link : view.layout().controlled_approach_links()) {
    const int h = view.lane_head(link);
    if (h >= 0 && tie.size < static_cast<int>(tie.movement.size()) &&
        std::fabs(view.vehicles()[h].stopped_at_line_s - ego.stopped_at_line_s) <= kTie_s)
      tie.movement[tie.size++] = view.vehicles()[h].movement;
  }
  if (tie.size >= sim::kNumApproaches || is_cyclic(view.layout(), tie)) return -1;
  return rule_order(view.vehicles()[foe].movement, ego.movement);
}

bool HumanController::has_priority(const sim::TrafficView& view, int foe, int ego_index) {
  const int p = priority_without_coin(view, foe, ego_index);
  if (p >= 0) return p == 1;
  return view.tiebreak(foe) < view.tiebreak(ego_index);
}

bool HumanController::may_enter(const sim::TrafficView& view, int ego_index) const {
  return may_enter(view, ego_index, Judgement{traits(view, ego_index)});
}

bool HumanController::may_enter(const sim::TrafficView& view, int ego_index,
                                const Judgement& j) const {
  const sim::ObservedVehicle& ego = view.vehicles()[ego_index];
  const sim::Layout& layout = view.layout();
  const double b = view.config().idm.b_comfort_mps2;
  for (const sim::ConflictZone& z : layout.zones(ego.movement)) {
    if (rules::zone_blocked(view, z, j.ignore)) return false;
    const int h = view.lane_head(layout.route(z.other).approach_link);
    if (h < 0) continue;
    const sim::ObservedVehicle& u = view.vehicles()[h];
    if (u.movement != z.other || u.id == j.ignore) continue;
    if (u.stopped_at_line_s >= 0) {
      const int p = priority_without_coin(view, h, ego_index);
      const bool foe_first = p >= 0 ? p == 1
                             : j.coin_tie == Judgement::CoinTie::kFoeFirst
                                 ? true
                                 : view.tiebreak(h) < view.tiebreak(ego_index);
      if (foe_first) return false;
    } else if (within_critical_gap(u, z, b, j.traits.critical_gap_s)) {
      return false;
    }
  }
  return true;
}

}  // namespace sacrwb::control
