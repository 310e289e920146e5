#include "sacrwb/control/signal.h"

#include <cmath>

#include "sacrwb/sim/stopping.h"

namespace sacrwb::control {
namespace {

// On yellow, a vehicle nearer than this to its line is taken to be this far when asking whether
// it can still stop (sim/stopping.h), so the deceleration it would need stays finite. Small, so
// that only a vehicle that has all but stopped counts as able to stop at its line: with the
// default comfortable deceleration (5 m/s^2) one at its line goes on yellow from about
// 0.3 m/s. 'human' floors foes at 0.1 m for a reason of its own (control/human.h).
constexpr double kMinToLine_m = 0.01;

}  // namespace

void SignalConfig::visit(config::Visitor& v) {
  v.real("green_s", green_s, 1.0, 300.0, "Green time of each of the four phases, s.");
  v.real("yellow_s", yellow_s, 0.0, 10.0, "Yellow time after each green, s.");
  v.real("all_red_s", all_red_s, 0.0, 20.0, "All-red clearance after each yellow, s.");
}

int SignalController::phase_of(sim::MovementId m) {
  const sim::Movement mv = sim::movement_of(m);
  const bool north_south =
      mv.approach == sim::Approach::kNorth || mv.approach == sim::Approach::kSouth;
  return (north_south ? 0 : 2) + (mv.turn == sim::Turn::kLeft ? 1 : 0);
}

SignalController::Light SignalController::light(sim::MovementId m, double t) const {
  const double phase_len = cfg_.green_s + cfg_.yellow_s + cfg_.all_red_s;
  const double in_cycle = std::fmod(t, cycle_s());
  const int phase = static_cast<int>(in_cycle / phase_len);
  if (phase != phase_of(m)) return Light::kRed;
  const double in_phase = in_cycle - phase * phase_len;
  if (in_phase < cfg_.green_s) return Light::kGreen;
  if (in_phase < cfg_.green_s + cfg_.yellow_s) return Light::kYellow;
  return Light::kRed;
}

void SignalController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  const double t = view.time_s();
  const double b = view.config().idm.b_comfort_mps2;
  rules::for_each_lane(view, sink, [&](int head) {
    const sim::ObservedVehicle& v = view.vehicles()[head];
    const Light l = light(v.movement, t);
    if (l == Light::kRed) return false;
    if (l == Light::kYellow) {
      // Go only when stopping before the line would need more than comfortable braking.
      if (!sim::cannot_stop_before_line(v.speed_mps, -v.d_m, b, kMinToLine_m)) return false;
    }
    for (const sim::ConflictZone& z : view.layout().zones(v.movement))
      if (rules::zone_blocked(view, z)) return false;
    return true;
  });
}

}  // namespace sacrwb::control
