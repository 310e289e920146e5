#include "sacrwb/control/aim.h"

#include <algorithm>

namespace sacrwb::control {

void AimConfig::visit(config::Visitor& v) {
  v.real("buffer_s", buffer_s, 0.0, 10.0,
         "Safety buffer added on both sides of every reserved window, s.");
  v.real("max_plan_s", max_plan_s, 5.0, 300.0,
         "A plan that does not clear its zones within this time is not requested, s.");
}

void AimController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  const double t = view.time_s();
  const double dt = view.config().world.dt_s;
  const bool decision_due = rules::decision_due(view);
  // Granted vehicles are driven on their reservation by the guard, which runs after this.
  rules::for_each_lane(view, sink, [&](int head) {
    const sim::ObservedVehicle& v = view.vehicles()[head];
    if (!v.rl) return false;  // human drivers hold no reservations (the sink drops theirs)
    if (guard_.is_granted(v.id)) return true;
    const bool just_entered = v.zone_entered_s >= 0 && t - v.zone_entered_s < dt;
    if (!decision_due && !just_entered) return false;
    return guard_.request(view, head);
  });
}

std::vector<std::pair<std::string, double>> AimController::episode_metrics() const {
  const ZoneGuard::Counts& c = guard_.counts();
  return {{"guard_holds", static_cast<double>(c.holds)},
          {"guard_withdrawn", static_cast<double>(c.withdrawn)},
          {"guard_cycle_breaks", static_cast<double>(c.cycle_breaks)}};
}

}  // namespace sacrwb::control
