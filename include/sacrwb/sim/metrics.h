// Metrics recorded by the world, identical for every controller and backend (definitions in
// docs/simulator.md). The recorder accumulates; Metrics is the summary.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sacrwb::sim {

// Post-encroachment time below this counts as a near miss, s.
inline constexpr double kPetThreshold_s = 1.5;

struct MetricsRecorder {
  double window_start_s = 0;  // warm-up: sums below ignore earlier events
  // Totals since the start (conservation: inserted = exited + removed + present).
  std::int64_t inserted = 0, exited = 0, removed = 0;
  // Windowed sums.
  std::int64_t crossed = 0;
  double waiting_sum_s = 0;  // waiting time of the vehicles that crossed
  std::int64_t left_box = 0;
  double delay_sum_s = 0;
  std::int64_t collisions = 0;
  std::int64_t stopped_in_box = 0;  // training-mode removals
  std::int64_t deadlock_breaks = 0;
  std::int64_t pet_events = 0;  // conflicting pairs with PET < kPetThreshold_s
  double min_pet_s = -1;        // -1: no pair passed through a shared zone
  double queued_integral = 0;   // sum over sub-steps of queued vehicles x dt
  double vehicle_seconds = 0;   // simulated vehicle-seconds
  double speed_integral = 0;    // sum of speed x dt (window)
  double window_vehicle_seconds = 0;
  double window_s = 0;  // simulated seconds inside the window
};

struct Metrics {
  double awt_s = 0;    // mean waiting time of crossed vehicles
  double delay_s = 0;  // mean time loss up to leaving the box
  double aql_veh = 0;  // mean queued vehicles per controlled approach lane
  double collision_rate_pct = 0;
  std::int64_t collisions = 0;
  std::int64_t crossed = 0;
  std::int64_t inserted = 0, exited = 0, removed = 0, present = 0;
  std::int64_t still_waiting = 0;  // present, not crossed, waited > 0
  double still_waiting_mean_s = 0;
  std::int64_t backlog = 0;   // scheduled but not yet inserted
  double throughput_vph = 0;  // crossings per hour of the window
  double mean_speed_mps = 0;
  std::int64_t pet_events = 0;
  double min_pet_s = -1;
  std::int64_t deadlock_breaks = 0;
  std::int64_t stopped_in_box = 0;
  double vehicle_seconds = 0;
  double sim_s = 0;

  // (key, value) pairs in a fixed order: the JSON/table keys of `simulate` and `eval`.
  std::vector<std::pair<std::string, double>> items() const;
};

struct Vehicle;

// The summary every backend reports from its recorder and its live vehicles.
Metrics summarize(const MetricsRecorder& r, const std::vector<Vehicle>& vehicles,
                  int controlled_lanes, std::int64_t backlog, double time_s);

}  // namespace sacrwb::sim
