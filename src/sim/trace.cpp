#include "sacrwb/sim/trace.h"

namespace sacrwb::sim {

TraceWriter::TraceWriter(const std::string& path) : out_(path) {
  out_.header({"time_s", "id", "movement", "pos_m", "d_m", "x_m", "y_m", "heading_rad", "speed_mps",
               "acc_mps2", "controlled"});
}

void TraceWriter::write(const TrafficView& view) {
  const double control = view.config().layout.control_distance_m;
  for (const ObservedVehicle& v : view.vehicles()) {
    const Pose p = view.layout().pose(v.movement, v.pos_m);
    out_ << view.time_s() << static_cast<long long>(v.id) << movement_name(v.movement) << v.pos_m
         << v.d_m << p.p.x << p.p.y << p.heading_rad() << v.speed_mps << v.acc_mps2
         << static_cast<long long>(v.controlled && v.in_control_zone(control));
    out_.end_row();
  }
}

}  // namespace sacrwb::sim
