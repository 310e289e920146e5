#include "sacrwb/sim/kinematics.h"

#include <algorithm>

namespace sacrwb::sim {

IdmParams idm_params(const ScenarioConfig& cfg) {
  return {cfg.idm.a_max_mps2, cfg.idm.time_headway_s, cfg.idm.b_comfort_mps2, cfg.idm.s0_m,
          cfg.world.v_max_mps};
}

void record_window(MetricsRecorder& m, double time_s, double dt_s, std::size_t vehicles,
                   const WindowSums& sums) {
  m.vehicle_seconds += static_cast<double>(vehicles) * dt_s;
  if (time_s <= m.window_start_s) return;
  m.window_s += dt_s;
  m.queued_integral += sums.queued * dt_s;
  m.speed_integral += sums.speed_sum_mps * dt_s;
  m.window_vehicle_seconds += static_cast<double>(vehicles) * dt_s;
  // Nobody is let through while vehicles stand: a layer that refuses everyone shows here.
  if (sums.queued > 0 && sums.in_box == 0) {
    m.idle_box_s += dt_s;
    m.longest_idle_box_s = std::max(m.longest_idle_box_s, m.idle_box_s);
  } else {
    m.idle_box_s = 0;
  }
}

}  // namespace sacrwb::sim
