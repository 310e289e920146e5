#include "sacrwb/control/idm_controller.h"

namespace sacrwb::control {

void IdmController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  const auto& vehicles = view.vehicles();
  const double control = view.config().layout.control_distance_m;
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i)
    if (vehicles[i].in_control_zone(control)) sink.set(i, sim::Command::free());
}

}  // namespace sacrwb::control
