// The point of no return before a stop line: whether a vehicle can still stop there braking at
// a given constant deceleration. One rule for the controllers that hold vehicles at the line
// ('human', 'signal') and for the safety layer (control/zone_guard.h). Units: m, s, m/s, m/s^2.
#pragma once

#include <algorithm>

namespace sacrwb::sim {

// Distance to stop from speed_mps braking at a constant decel_mps2 (> 0), m.
inline double stopping_distance_m(double speed_mps, double decel_mps2) {
  return speed_mps * speed_mps / (2.0 * decel_mps2);
}

// Constant deceleration that stops a vehicle at speed_mps within distance_m, m/s^2 (>= 0).
// The distance is floored at min_distance_m, so a vehicle at (or nearly at) its mark asks for
// a large but finite deceleration; each caller names its floor.
inline double stopping_decel_mps2(double speed_mps, double distance_m, double min_distance_m) {
  return speed_mps * speed_mps / (2.0 * std::max(distance_m, min_distance_m));
}

// True when a vehicle to_line_m before its stop line can no longer stop there at decel_mps2:
// stopping would take a harder deceleration. min_to_line_m floors the distance as in
// stopping_decel_mps2.
inline bool cannot_stop_before_line(double speed_mps, double to_line_m, double decel_mps2,
                                    double min_to_line_m) {
  return stopping_decel_mps2(speed_mps, to_line_m, min_to_line_m) > decel_mps2;
}

}  // namespace sacrwb::sim
