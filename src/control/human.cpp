#include "sacrwb/control/human.h"

#include <algorithm>
#include <cmath>

#include "sacrwb/core/units.h"
#include "sacrwb/sim/stopping.h"

namespace sacrwb::control {
namespace {

constexpr double kTie_s = 1e-6;           // stop times closer than this are simultaneous
constexpr double kMovingSpeed_mps = 1.0;  // slower foes are stopping or creeping to the line
// A foe nearer than this to its line is taken to be this far when asking whether it can still
// stop (sim/stopping.h): the deceleration stays finite. 'signal' floors its own vehicles at
// 0.01 m. The two floors were written separately, with no stated reason to differ; each is kept
// so that results stay as they were.
constexpr double kFoeMinToLine_m = 0.1;

// True when approach `other` is on the right of a driver coming from `ego` (right-hand
// traffic: the next approach counterclockwise, i.e. the previous one in compass order).
bool on_right_of(sim::Approach other, sim::Approach ego) {
  return static_cast<int>(other) == (static_cast<int>(ego) + 3) % sim::kNumApproaches;
}

}  // namespace

void HumanController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  rules::for_each_lane(view, sink, [&](int head) {
    return view.vehicles()[head].stopped_at_line_s >= 0 && may_enter(view, head);
  });
}

bool HumanController::within_critical_gap(const sim::ObservedVehicle& u, const sim::ConflictZone& z,
                                          double b_comfort_mps2) const {
  if (u.crossed || u.speed_mps < kMovingSpeed_mps) return false;
  const bool cannot_stop =
      sim::cannot_stop_before_line(u.speed_mps, -u.d_m, b_comfort_mps2, kFoeMinToLine_m);
  const bool braking = u.acc_mps2 < -cfg_.braking_decel_mps2;
  if (braking && !cannot_stop) return false;
  const double eta = (z.other_begin_m - u.d_m) / u.speed_mps;
  return eta < cfg_.critical_gap_s;
}

bool HumanController::has_priority(const sim::TrafficView& view, int foe, int ego_index) {
  const sim::ObservedVehicle& u = view.vehicles()[foe];
  const sim::ObservedVehicle& ego = view.vehicles()[ego_index];
  if (u.stopped_at_line_s < ego.stopped_at_line_s - kTie_s) return true;
  if (u.stopped_at_line_s > ego.stopped_at_line_s + kTie_s) return false;
  const sim::Movement mu = sim::movement_of(u.movement), me = sim::movement_of(ego.movement);
  // Right-before-left is cyclic when all four approaches tie; a seeded coin decides then.
  int tied_approaches = 0;
  for (int link : view.layout().controlled_approach_links()) {
    const int h = view.lane_head(link);
    if (h >= 0 && std::fabs(view.vehicles()[h].stopped_at_line_s - ego.stopped_at_line_s) <= kTie_s)
      ++tied_approaches;
  }
  if (tied_approaches < sim::kNumApproaches) {
    if (on_right_of(mu.approach, me.approach)) return true;
    if (on_right_of(me.approach, mu.approach)) return false;
    if (mu.turn != me.turn) return mu.turn == sim::Turn::kStraight;
  }
  return view.tiebreak(foe) < view.tiebreak(ego_index);
}

bool HumanController::may_enter(const sim::TrafficView& view, int ego_index) const {
  const sim::ObservedVehicle& ego = view.vehicles()[ego_index];
  const sim::Layout& layout = view.layout();
  const double b = view.config().idm.b_comfort_mps2;
  for (const sim::ConflictZone& z : layout.zones(ego.movement)) {
    if (rules::zone_blocked(view, z)) return false;
    const int h = view.lane_head(layout.route(z.other).approach_link);
    if (h < 0) continue;
    const sim::ObservedVehicle& u = view.vehicles()[h];
    if (u.movement != z.other) continue;
    if (u.stopped_at_line_s >= 0) {
      if (has_priority(view, h, ego_index)) return false;
    } else if (within_critical_gap(u, z, b)) {
      return false;
    }
  }
  return true;
}

}  // namespace sacrwb::control
