// Template definitions for controller.h.
#pragma once

namespace sacrwb::control::rules {

inline bool exit_room(const sim::TrafficView& view, int index) {
  const sim::ScenarioConfig& sc = view.config();
  const double room_m =
      view.layout().vehicle_length_m() + sc.idm.s0_m + sc.idm.time_headway_s * sc.world.v_max_mps;
  return view.exit_space_m(index) >= room_m;
}

template <class Decide>
void for_each_lane(const sim::TrafficView& view, sim::CommandSink& sink, Decide&& decide) {
  const auto& vehicles = view.vehicles();
  const double control = view.config().layout.control_distance_m;
  const sim::Layout& layout = view.layout();
  // A vehicle goes only when the road beyond the box has room for it (exit_room); a granted
  // one already had it.
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i) {
    const sim::ObservedVehicle& v = vehicles[i];
    if (!v.in_control_zone(control)) continue;
    if (v.movement >= sim::kNumControlledMovements) {
      sink.set(i, sim::Command::free());
      continue;
    }
    const bool head = view.lane_head(layout.route(v.movement).approach_link) == i;
    const bool go = head && (v.command.reserved || exit_room(view, i)) && decide(i);
    sink.set(i, go ? sim::Command::free() : sim::Command::hold());
  }
}

}  // namespace sacrwb::control::rules
