#include "sacrwb/control/controller.h"

#include "sacrwb/control/aim.h"
#include "sacrwb/control/fcfs.h"
#include "sacrwb/control/human.h"
#include "sacrwb/control/idm_controller.h"
#include "sacrwb/control/signal.h"
#include "sacrwb/core/error.h"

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

std::vector<std::string> rule_controller_names() {
  return {"idm", "human", "fcfs", "signal", "aim"};
}

std::unique_ptr<Controller> make_rule_controller(const std::string& name,
                                                 const ControlConfig& cfg) {
  if (name == "idm") return std::make_unique<IdmController>();
  if (name == "human") return std::make_unique<HumanController>(cfg.human);
  if (name == "fcfs") return std::make_unique<FcfsController>();
  if (name == "signal") return std::make_unique<SignalController>(cfg.signal);
  if (name == "aim") return std::make_unique<AimController>(cfg.aim);
  throw ConfigError(
      "", "",
      "--controller: unknown controller '" + name + "'; allowed: idm, human, fcfs, signal, aim");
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
