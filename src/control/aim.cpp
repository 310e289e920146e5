#include "sacrwb/control/aim.h"

#include <algorithm>
#include <cmath>

#include "sacrwb/sim/kinematics.h"

namespace sacrwb::control {

void AimConfig::visit(config::Visitor& v) {
  v.real("buffer_s", buffer_s, 0.0, 10.0,
         "Safety buffer added on both sides of every reserved window, s.");
  v.real("max_plan_s", max_plan_s, 5.0, 300.0,
         "A plan that does not clear its zones within this time is not requested, s.");
  v.real("request_interval_s", request_interval_s, 0.05, 10.0,
         "An ungranted lane head asks on entering the control zone and again whenever the "
         "clock crosses a multiple of this (at most once per sub-step), s.");
  v.real("slot_buffer_s", slot_buffer_s, 0.0, 10.0,
         "'aim_slots' only: added to buffer_s on both sides of every reserved window, s.");
  v.real("approach_blend", approach_blend, 0.0, 1.0,
         "Ungranted controlled vehicles drive this share of the way from the hold at the line to "
         "full acceleration (the safety layer still stops them unless granted); 0: the hold.");
}

void AimController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  const double t = view.time_s();
  const double dt = view.config().world.dt_s;
  // The clock's grid, like the decision steps: at 1 s every decision step, as before the key.
  const bool ask_due = std::fmod(t + 0.5 * dt, cfg_.request_interval_s) < dt;
  // Granted vehicles are driven on their reservation by the guard, which runs after this.
  auto decide = [&](int head) {
    const sim::ObservedVehicle& v = view.vehicles()[head];
    if (!v.controlled) return false;  // human drivers hold no reservations (the sink drops theirs)
    if (guard_.is_granted(v.id)) {
      if (slots_ && ask_due) guard_.improve_slot(view, head);
      return true;
    }
    const bool just_entered = v.zone_entered_s >= 0 && t - v.zone_entered_s < dt;
    if (!ask_due && !just_entered) return false;
    return slots_ ? guard_.request_slot(view, head) : guard_.request(view, head);
  };
  // An order of passage (ZoneGuard::Ordering): its heads ask first, in its order; the others
  // then as they come.
  std::vector<sim::VehicleId> asked;
  const double control = view.config().layout.control_distance_m;
  for (sim::VehicleId id : guard_.ordering().first) {
    const int i = view.index_of(id);
    if (i < 0) continue;
    const sim::ObservedVehicle& v = view.vehicles()[i];
    if (!v.in_control_zone(control) || v.movement >= sim::kNumControlledMovements ||
        view.lane_head(view.layout().route(v.movement).approach_link) != i ||
        !(v.command.reserved || rules::exit_room(view, i)))
      continue;
    decide(i);
    asked.push_back(id);
  }
  rules::for_each_lane(view, sink, [&](int head) {
    const sim::VehicleId id = view.vehicles()[head].id;
    if (std::find(asked.begin(), asked.end(), id) != asked.end()) return guard_.is_granted(id);
    return decide(head);
  });
  if (cfg_.approach_blend > 0.0) blend_approach(view, sink);
}

void AimController::blend_approach(const sim::TrafficView& view, sim::CommandSink& sink) const {
  const sim::ScenarioConfig& c = view.config();
  const sim::IdmModel idm(sim::idm_params(c));
  const double full = c.idm.a_max_mps2;
  const double control = c.layout.control_distance_m;
  sim::CommandSink mine = sink.with(sim::CommandSink::Accept::kControlled);
  const auto& vehicles = view.vehicles();
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i) {
    const sim::ObservedVehicle& v = vehicles[i];
    if (!v.controlled || !v.in_control_zone(control) || v.d_m >= 0.0 ||
        v.movement >= sim::kNumControlledMovements || guard_.is_granted(v.id))
      continue;
    const double hold = sim::hold_accel_mps2(idm, v.speed_mps, v.d_m);
    mine.set(i, sim::Command::accel(hold + cfg_.approach_blend * (full - hold)));
  }
}

std::vector<std::pair<std::string, double>> AimController::episode_metrics() const {
  const ZoneGuard::Counts& c = guard_.counts();
  const double grants = std::max<double>(1.0, static_cast<double>(c.grants));
  return {{"guard_holds", static_cast<double>(c.holds)},
          {"guard_withdrawn", static_cast<double>(c.withdrawn)},
          {"guard_cycle_breaks", static_cast<double>(c.cycle_breaks)},
          {"guard_requests", static_cast<double>(c.requests)},
          {"guard_grants", static_cast<double>(c.grants)},
          {"guard_slots", static_cast<double>(c.slots)},
          {"guard_slot_upgrades", static_cast<double>(c.slot_upgrades)},
          // Means over the episode's grants (averaged, not summed, over a network's nodes).
          {"guard_grant_speed_mean_mps", c.granted_speed_mps / grants},
          {"guard_grant_span_mean_s", c.granted_span_s / grants}};
}

}  // namespace sacrwb::control
