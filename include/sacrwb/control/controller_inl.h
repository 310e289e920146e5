// Template definitions for controller.h.
#pragma once

namespace sacrwb::control::rules {

template <class Decide>
void for_each_lane(const sim::TrafficView& view, sim::CommandSink& sink, Decide&& decide) {
  const auto& vehicles = view.vehicles();
  const double control = view.config().layout.control_distance_m;
  const sim::Layout& layout = view.layout();
  // A vehicle goes only when the road beyond the box has room for it at IDM's spacing at the
  // speed limit, so it can leave the box without braking for the queue ahead (in a network the
  // next intersection's queue may reach back); a granted one already had it.
  const sim::ScenarioConfig& sc = view.config();
  const double room_m =
      layout.vehicle_length_m() + sc.idm.s0_m + sc.idm.time_headway_s * sc.world.v_max_mps;
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i) {
    const sim::ObservedVehicle& v = vehicles[i];
    if (!v.in_control_zone(control)) continue;
    if (v.movement >= sim::kNumControlledMovements) {
      sink.set(i, sim::Command::free());
      continue;
    }
    const bool head = view.lane_head(layout.route(v.movement).approach_link) == i;
    const bool go = head && (v.command.reserved || view.exit_space_m(i) >= room_m) && decide(i);
    sink.set(i, go ? sim::Command::free() : sim::Command::hold());
  }
}

}  // namespace sacrwb::control::rules
