// The kinematics every backend and every plan shares (docs/simulator.md, "Kinematics"): the
// ballistic sub-step the built-in world integrates and the safety layer replays, IDM's
// parameters from a scenario, the hold toward the stop line, the record of a vehicle's motion
// (acceleration, standstills, waiting), training mode's stop in the box, the queued-vehicle
// rule of the AQL metric and the integrals over the metrics window. One definition each, so a
// plan replays the world bit for bit and every backend measures alike. Units: m, s, m/s, m/s^2.
#pragma once

#include <algorithm>
#include <cstddef>

#include "sacrwb/core/units.h"
#include "sacrwb/sim/config.h"
#include "sacrwb/sim/idm.h"
#include "sacrwb/sim/metrics.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::sim {

// IDM's parameters of a scenario: its [idm] section, the free-road speed the speed limit.
IdmParams idm_params(const ScenarioConfig& cfg);

// Speed and distance after one sub-step at constant acceleration.
struct BallisticStep {
  double speed_mps;
  double dist_m;
};

// One sub-step of dt_s at acc_mps2 from speed_mps, the speed capped at v_max_mps. A vehicle
// whose speed would cross zero stops where it would (v^2 / 2|a|) and stays: no reversing.
inline BallisticStep ballistic_step(double speed_mps, double acc_mps2, double dt_s,
                                    double v_max_mps) {
  const double v1 = speed_mps + acc_mps2 * dt_s;
  if (v1 <= 0.0) return {0.0, acc_mps2 < 0 ? speed_mps * speed_mps / (-2.0 * acc_mps2) : 0.0};
  const double capped = std::min(v1, v_max_mps);
  return {capped, 0.5 * (speed_mps + capped) * dt_s};
}

// The hold at the line (Command::kHold): IDM toward a standing obstacle at the stop line with
// the hold's small jam gap, braking at no more than b. d_m is the box coordinate (< 0 before).
inline double hold_accel_mps2(const IdmModel& idm, double speed_mps, double d_m) {
  return std::max(-idm.p.b_comfort_mps2, idm.accel(speed_mps, -d_m, 0.0, units::kHoldJamGap_m));
}

// Records v's new speed after a sub-step: the acceleration applied and its integral since the
// last decision, a standstill begun or continued, waiting before the line. Returns true when v
// stands (below units::kStoppedSpeed_mps). The position is the caller's.
inline bool record_motion(Vehicle& v, double speed_mps, double dt_s) {
  v.acc_mps2 = (speed_mps - v.speed_mps) / dt_s;
  v.acc_integral += v.acc_mps2 * dt_s;
  v.speed_mps = speed_mps;
  if (speed_mps < units::kStoppedSpeed_mps) {
    if (v.stopped_for_s == 0.0) ++v.stops;
    v.stopped_for_s += dt_s;
    if (!v.crossed) v.waiting_s += dt_s;
    return true;
  }
  v.stopped_for_s = 0.0;
  return false;
}

// The queue of the AQL metric: a vehicle of a controlled movement standing before its line.
inline bool is_queued(const ObservedVehicle& v) {
  return !v.crossed && v.movement < kNumControlledMovements &&
         v.speed_mps < units::kStoppedSpeed_mps;
}

// Training mode's conflict (paper section IV): a vehicle standing inside the box is removed.
inline bool stands_in_box(const ObservedVehicle& v) {
  return v.in_box && v.speed_mps < units::kStoppedSpeed_mps;
}

// One sub-step's sums over the vehicles a backend counts, for record_window.
struct WindowSums {
  double speed_sum_mps = 0;
  int queued = 0;
  int in_box = 0;
  void add(const ObservedVehicle& v) {
    speed_sum_mps += v.speed_mps;
    queued += is_queued(v) ? 1 : 0;
    in_box += v.in_box ? 1 : 0;
  }
};

// Adds one sub-step of dt_s ending at time_s with `vehicles` present to the recorder's time
// integrals: vehicle-seconds always; inside the window (after the warm-up) its length, the
// queue and speed integrals, the window's vehicle-seconds and the stretch of an empty box with
// vehicles queued.
void record_window(MetricsRecorder& m, double time_s, double dt_s, std::size_t vehicles,
                   const WindowSums& sums);

}  // namespace sacrwb::sim
