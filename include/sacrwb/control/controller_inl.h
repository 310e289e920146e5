// Template definitions for controller.h.
#pragma once

namespace sacrwb::control::rules {

template <class Decide>
void for_each_lane(const sim::TrafficView& view, sim::CommandSink& sink, Decide&& decide) {
  const auto& vehicles = view.vehicles();
  const double control = view.config().layout.control_distance_m;
  const sim::Layout& layout = view.layout();
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i) {
    const sim::ObservedVehicle& v = vehicles[i];
    if (!v.in_control_zone(control)) continue;
    if (v.movement >= sim::kNumControlledMovements) {
      sink.set(i, sim::Command::free());
      continue;
    }
    const bool head = view.lane_head(layout.route(v.movement).approach_link) == i;
    sink.set(i, head && decide(i) ? sim::Command::free() : sim::Command::hold());
  }
}

}  // namespace sacrwb::control::rules
