#include "sacrwb/control/fcfs.h"

namespace sacrwb::control {
namespace {

// Vehicle a reached its line before vehicle b; equal timestamps go by the seeded coin.
bool earlier(const sim::TrafficView& view, int a, int b) {
  const double ta = view.vehicles()[a].line_reached_s, tb = view.vehicles()[b].line_reached_s;
  return ta < tb || (ta == tb && view.tiebreak(a) < view.tiebreak(b));
}

}  // namespace

void FcfsController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  rules::for_each_lane(view, sink, [&](int head) {
    return view.vehicles()[head].line_reached_s >= 0 && may_enter(view, head);
  });
}

bool FcfsController::may_enter(const sim::TrafficView& view, int ego_index) const {
  const sim::ObservedVehicle& ego = view.vehicles()[ego_index];
  const sim::Layout& layout = view.layout();
  for (const sim::ConflictZone& z : layout.zones(ego.movement)) {
    // Vehicles inside the box entered earlier: they must have cleared the shared zone.
    if (rules::zone_blocked(view, z)) return false;
    const int h = view.lane_head(layout.route(z.other).approach_link);
    if (h < 0) continue;
    const sim::ObservedVehicle& u = view.vehicles()[h];
    if (u.movement == z.other && u.line_reached_s >= 0 && earlier(view, h, ego_index)) return false;
  }
  return true;
}

}  // namespace sacrwb::control
