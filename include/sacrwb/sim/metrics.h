// Metrics recorded by the world, identical for every controller and backend (definitions in
// docs/simulator.md). The recorder accumulates; Metrics is the summary.
// Units: s, m/s, vehicles, vehicles per hour.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/sim/config.h"
#include "sacrwb/sim/layout.h"

namespace sacrwb::sim {

// Post-encroachment time below this counts as a near miss, s.
inline constexpr double kPetThreshold_s = 1.5;
// A vehicle not yet over the stop line this long after its scheduled arrival counts as a long
// wait, s: two minutes is several times the worst mean delay of any working controller at the
// presets' demands, so a vehicle past it is starved rather than queued (`eval` warns).
inline constexpr double kLongWait_s = 120.0;

// Arrivals and crossings per movement of the window's vehicles: those whose scheduled arrival
// is at or after the window start. Counting one cohort in both makes crossed <= arrived per
// movement, so service is a fraction that a gridlock or a starved movement cannot raise.
// Pooling several episodes is `+=`, then the ratios.
struct MovementCounts {
  std::array<std::int64_t, kNumMovements> arrived{}, crossed{};

  MovementCounts& operator+=(const MovementCounts& o);
  std::int64_t total_arrived() const;
  std::int64_t total_crossed() const;
  // Crossed / arrived over every movement (1 when nothing arrived).
  double service() const;
  // The smallest crossed / arrived over the controlled movements with at least one arrival
  // (1 when none arrived), and the movement that has it (-1 when none arrived).
  double min_movement_service() const;
  MovementId worst_movement() const;
};

struct MetricsRecorder {
  double window_start_s = 0;  // warm-up: sums below ignore earlier events
  // Added to every sub-step (first, so that they share a cache line).
  double vehicle_seconds = 0;  // simulated vehicle-seconds
  double window_s = 0;         // simulated seconds inside the window
  double queued_integral = 0;  // sum over sub-steps of queued vehicles x dt
  double speed_integral = 0;   // sum of speed x dt (window)
  double window_vehicle_seconds = 0;
  // Totals since the start (conservation: inserted = exited + removed + present).
  std::int64_t inserted = 0, exited = 0, removed = 0;
  // In a network (sim/network.h) a node also counts, inside inserted and exited, the vehicles
  // handed over from and to its neighbours.
  std::int64_t transfers_in = 0, transfers_out = 0;
  // Windowed sums.
  std::int64_t crossed = 0;
  double waiting_sum_s = 0;  // waiting time of the vehicles that crossed
  std::int64_t left_box = 0;
  double delay_sum_s = 0;
  // The same two split by who drove the vehicle (Vehicle::controlled).
  std::int64_t left_box_controlled = 0, left_box_human = 0;
  double delay_sum_controlled_s = 0, delay_sum_human_s = 0;
  std::int64_t collisions = 0;
  std::int64_t collisions_controlled = 0;  // at least one vehicle with controlled = true involved
  std::int64_t collisions_human = 0;       // two human drivers
  std::int64_t stopped_in_box = 0;         // training-mode removals
  std::int64_t deadlock_breaks = 0;
  std::int64_t pet_events = 0;  // conflicting pairs with PET < kPetThreshold_s
  double min_pet_s = -1;        // -1: no pair passed through a shared zone
  // Sub-steps with vehicles queued and nobody in the box: the current stretch and the longest.
  double idle_box_s = 0, longest_idle_box_s = 0;
  MovementCounts by_movement;  // the window's cohort (see MovementCounts)

  // Counts a scheduled arrival of movement m at scheduled_s (one that will enter, or entered,
  // before the stop line).
  void record_arrival(MovementId m, double scheduled_s) {
    if (scheduled_s >= window_start_s) ++by_movement.arrived[m];
  }
  // Counts a collision at time t by whether each of the two was driven by the controller.
  void record_collision(double t, bool a_controlled, bool b_controlled) {
    if (t <= window_start_s) return;
    ++collisions;
    ++(a_controlled || b_controlled ? collisions_controlled : collisions_human);
  }
};

struct Metrics {
  double awt_s = 0;    // mean waiting time of crossed vehicles
  double delay_s = 0;  // mean time loss, vehicles still waiting included (docs/simulator.md)
  double delay_crossed_s = 0;     // mean time loss up to leaving the box, of those that left it
  double delay_human_s = 0;       // delay_s of the human-driven vehicles in the network
  double delay_controlled_s = 0;  // delay_s of the controlled vehicles in the network
  double aql_veh = 0;             // mean queued vehicles per controlled approach lane
  double collision_rate_pct = 0;
  std::int64_t collisions = 0;
  std::int64_t collisions_controlled = 0, collisions_human = 0;
  std::int64_t crossed = 0;
  std::int64_t arrived = 0;         // the window's arrivals (MovementCounts)
  double service = 1;               // by_movement.service()
  double min_movement_service = 1;  // by_movement.min_movement_service()
  std::int64_t inserted = 0, exited = 0, removed = 0, present = 0;
  std::int64_t still_waiting = 0;  // present, not crossed, waited > 0
  double still_waiting_mean_s = 0;
  std::int64_t long_waits = 0;  // present or backlogged, not crossed, kLongWait_s after arrival
  double longest_wait_s = 0;    // longest time since arrival of a vehicle not yet crossed
  // Longest stretch with vehicles queued and the box empty, s (a gridlock of the controller).
  double longest_idle_box_s = 0;
  std::int64_t backlog = 0;   // scheduled but not yet inserted
  double throughput_vph = 0;  // crossings per hour of the window
  double mean_speed_mps = 0;
  std::int64_t pet_events = 0;
  double min_pet_s = -1;
  std::int64_t deadlock_breaks = 0;
  std::int64_t stopped_in_box = 0;
  double vehicle_seconds = 0;
  double sim_s = 0;
  MovementCounts by_movement;

  // (key, value) pairs in a fixed order: the JSON/table keys of `simulate` and `eval`.
  std::vector<std::pair<std::string, double>> items() const;
  // by_movement as arrived_<movement>, crossed_<movement> pairs (movement names in lower case,
  // e.g. arrived_s_gl), in movement order: the per-movement keys of `simulate --format json`.
  std::vector<std::pair<std::string, double>> movement_items() const;
};

struct Vehicle;

// What a backend holds at the time of the summary besides its recorder.
struct LiveTraffic {
  const std::vector<Vehicle>& vehicles;
  const std::vector<double>& backlog_scheduled_s;  // scheduled arrivals not yet inserted
  int controlled_lanes = 0;
  double time_s = 0;
};

// The summary every backend reports from its recorder and its live vehicles.
Metrics summarize(const MetricsRecorder& r, const LiveTraffic& live, const ScenarioConfig& sc);

}  // namespace sacrwb::sim
