#include "sacrwb/control/controller.h"

namespace sacrwb::control {

void HumanConfig::visit(config::Visitor& v) {
  v.real("critical_gap_s", critical_gap_s, 0.0, 20.0,
         "Gap acceptance: a moving foe due at the shared conflict zone within this time "
         "blocks entry, s.");
  v.real("braking_decel_mps2", braking_decel_mps2, 0.0, 10.0,
         "A foe decelerating harder than this is taken to be stopping at its line, m/s^2.");
}

void ControlConfig::visit(config::Visitor& v) {
  v.section("human", human, "The 'human' controller (gap acceptance at an all-way yield).");
  v.section("signal", signal, "The 'signal' controller (fixed-time, protected lefts).");
  v.section("aim", aim, "The 'aim' controller (reservation-based FCFS, Dresner & Stone).");
}

namespace rules {

bool zone_blocked(const sim::TrafficView& view, const sim::ConflictZone& z) {
  const auto& vehicles = view.vehicles();
  for (int idx : view.box_occupants(z.other))
    if (vehicles[idx].d_m < z.other_end_m) return true;
  return false;
}

}  // namespace rules
}  // namespace sacrwb::control
