// The progress rules every backend applies to a vehicle after moving it (docs/simulator.md,
// definitions table), so that events and metrics mean the same in the built-in world and in
// SUMO: control-zone entry, crossing the stop line, reaching and stopping at the line as the
// head of its lane, occupying and leaving the box.
#pragma once

#include "sacrwb/core/units.h"
#include "sacrwb/sim/config.h"
#include "sacrwb/sim/layout.h"
#include "sacrwb/sim/metrics.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::sim {

// Time to drive from the start of the route to route position `route_pos_m` at the speed
// limit: the free-flow time of the part of the route a vehicle still on it has driven.
inline double free_flow_time_s(double route_pos_m, const ScenarioConfig& sc) {
  return route_pos_m / sc.world.v_max_mps;
}

// Time to drive from the start of the route until the rear leaves the box at the speed limit:
// what delay is measured against.
inline double free_flow_time_s(const Route& r, const ScenarioConfig& sc) {
  return free_flow_time_s(r.exit_start_m + sc.layout.vehicle_length_m, sc);
}

// The scenario's numbers the progress rules read, copied out of the config so that a
// backend keeps them beside its hot state.
struct ProgressParams {
  double control_distance_m = 0, at_line_m = 0, vehicle_length_m = 0, v_max_mps = 1;
  ProgressParams() = default;
  explicit ProgressParams(const ScenarioConfig& sc)
      : control_distance_m(sc.layout.control_distance_m),
        at_line_m(sc.world.at_line_m),
        vehicle_length_m(sc.layout.vehicle_length_m),
        v_max_mps(sc.world.v_max_mps) {}
  // free_flow_time_s(r, sc) of the config these came from.
  double free_flow_time_s(const Route& r) const {
    return (r.exit_start_m + vehicle_length_m) / v_max_mps;
  }
};

// `heads_lane()` says whether v is the first vehicle on its approach link (asked only when it
// matters); sums count only `in_window`, the per-movement crossings only the window's cohort
// (MovementCounts).
template <class HeadsLane>
void record_progress(Vehicle& v, const Route& r, double t, bool in_window, const ProgressParams& p,
                     HeadsLane&& heads_lane, StepEvents& events, MetricsRecorder& m) {
  const double control_distance_m = p.control_distance_m, at_line_m = p.at_line_m;
  if (v.zone_entered_s < 0 && v.d_m >= -control_distance_m) {
    v.zone_entered_s = t;
    events.entered_zone.push_back({t, v.id, v.movement});
  }
  if (!v.crossed) {
    if (v.d_m >= 0) {
      v.crossed = true;
      v.crossed_s = t;
      events.crossed.push_back({t, v.id, v.movement});
      if (in_window) {
        ++m.crossed;
        m.waiting_sum_s += v.waiting_s;
      }
      if (v.scheduled_s >= m.window_start_s) ++m.by_movement.crossed[v.movement];
    } else if (v.d_m >= -at_line_m && heads_lane()) {
      if (v.line_reached_s < 0) v.line_reached_s = t;
      if (v.stopped_at_line_s < 0 && v.speed_mps < units::kStoppedSpeed_mps)
        v.stopped_at_line_s = t;
    }
  }
  v.in_box = v.d_m > 0 && v.d_m - v.length_m < r.box_length_m;
  if (v.crossed && !v.left_box && v.d_m - v.length_m >= r.box_length_m) {
    v.left_box = true;
    events.left_box.push_back({t, v.id, v.movement});
    if (in_window) {
      const double delay_s = (t - v.scheduled_s) - p.free_flow_time_s(r);
      ++m.left_box;
      m.delay_sum_s += delay_s;
      ++(v.controlled ? m.left_box_controlled : m.left_box_human);
      (v.controlled ? m.delay_sum_controlled_s : m.delay_sum_human_s) += delay_s;
    }
  }
}

}  // namespace sacrwb::sim
