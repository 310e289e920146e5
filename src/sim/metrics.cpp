#include "sacrwb/sim/metrics.h"

#include <algorithm>
#include <cctype>

#include "sacrwb/core/units.h"
#include "sacrwb/sim/progress.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::sim {

MovementCounts& MovementCounts::operator+=(const MovementCounts& o) {
  for (int m = 0; m < kNumMovements; ++m) {
    arrived[m] += o.arrived[m];
    crossed[m] += o.crossed[m];
  }
  return *this;
}

std::int64_t MovementCounts::total_arrived() const {
  std::int64_t n = 0;
  for (auto a : arrived) n += a;
  return n;
}

std::int64_t MovementCounts::total_crossed() const {
  std::int64_t n = 0;
  for (auto c : crossed) n += c;
  return n;
}

double MovementCounts::service() const {
  const std::int64_t a = total_arrived();
  return a ? static_cast<double>(total_crossed()) / static_cast<double>(a) : 1.0;
}

MovementId MovementCounts::worst_movement() const {
  MovementId worst = -1;
  double lowest = 2.0;
  for (MovementId m = 0; m < kNumControlledMovements; ++m) {
    if (arrived[m] == 0) continue;
    const double s = static_cast<double>(crossed[m]) / static_cast<double>(arrived[m]);
    if (s < lowest) {
      lowest = s;
      worst = m;
    }
  }
  return worst;
}

double MovementCounts::min_movement_service() const {
  const MovementId m = worst_movement();
  return m < 0 ? 1.0 : static_cast<double>(crossed[m]) / static_cast<double>(arrived[m]);
}

std::vector<std::pair<std::string, double>> Metrics::items() const {
  auto d = [](std::int64_t v) { return static_cast<double>(v); };
  return {
      {"awt_s", awt_s},
      {"delay_s", delay_s},
      {"delay_crossed_s", delay_crossed_s},
      {"delay_human_s", delay_human_s},
      {"delay_controlled_s", delay_controlled_s},
      {"aql_veh", aql_veh},
      {"collision_rate_pct", collision_rate_pct},
      {"collisions", d(collisions)},
      {"collisions_controlled", d(collisions_controlled)},
      {"collisions_human", d(collisions_human)},
      {"crossed", d(crossed)},
      {"arrived", d(arrived)},
      {"service", service},
      {"min_movement_service", min_movement_service},
      {"inserted", d(inserted)},
      {"exited", d(exited)},
      {"removed", d(removed)},
      {"present", d(present)},
      {"still_waiting", d(still_waiting)},
      {"still_waiting_mean_s", still_waiting_mean_s},
      {"long_waits", d(long_waits)},
      {"longest_wait_s", longest_wait_s},
      {"longest_idle_box_s", longest_idle_box_s},
      {"backlog", d(backlog)},
      {"throughput_vph", throughput_vph},
      {"mean_speed_mps", mean_speed_mps},
      {"pet_events", d(pet_events)},
      {"min_pet_s", min_pet_s},
      {"deadlock_breaks", d(deadlock_breaks)},
      {"stopped_in_box", d(stopped_in_box)},
      {"vehicle_seconds", vehicle_seconds},
      {"sim_s", sim_s},
  };
}

std::vector<std::pair<std::string, double>> Metrics::movement_items() const {
  std::vector<std::pair<std::string, double>> out;
  for (const char* what : {"arrived_", "crossed_"})
    for (MovementId m = 0; m < kNumMovements; ++m) {
      std::string name = movement_name(m);
      for (char& c : name)
        c = c == '-' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const auto& counts = what[0] == 'a' ? by_movement.arrived : by_movement.crossed;
      out.emplace_back(what + name, static_cast<double>(counts[m]));
    }
  return out;
}

namespace {

// Delay sums and counts of one group of vehicles.
struct DelaySum {
  double sum_s = 0;
  std::int64_t n = 0;
  void add(double s) {
    sum_s += s;
    ++n;
  }
  double mean() const { return n ? sum_s / static_cast<double>(n) : 0.0; }
};

}  // namespace

Metrics summarize(const MetricsRecorder& r, const LiveTraffic& live, const ScenarioConfig& sc) {
  const double time_s = live.time_s;
  Metrics m;
  m.crossed = r.crossed;
  m.awt_s = r.crossed ? r.waiting_sum_s / r.crossed : 0.0;
  m.delay_crossed_s = r.left_box ? r.delay_sum_s / r.left_box : 0.0;
  // Waiting-inclusive delay: the vehicles that left the box in the window, then, at an end
  // inside the window, the delay so far of those still before or in the box and of the
  // backlog. Backlogged vehicles have no driver type yet: they count in delay_s only.
  DelaySum all{r.delay_sum_s, r.left_box};
  DelaySum controlled{r.delay_sum_controlled_s, r.left_box_controlled};
  DelaySum human{r.delay_sum_human_s, r.left_box_human};
  const bool end_in_window = time_s > r.window_start_s;
  double wait_sum = 0;
  for (const auto& v : live.vehicles) {
    if (!v.crossed && v.waiting_s > 0) {
      ++m.still_waiting;
      wait_sum += v.waiting_s;
    }
    if (!v.crossed) {
      const double since_arrival_s = time_s - v.scheduled_s;
      m.longest_wait_s = std::max(m.longest_wait_s, since_arrival_s);
      if (since_arrival_s > kLongWait_s) ++m.long_waits;
    }
    if (end_in_window && !v.left_box) {
      const double so_far_s = std::max(0.0, time_s - v.scheduled_s - free_flow_time_s(v.pos_m, sc));
      all.add(so_far_s);
      (v.controlled ? controlled : human).add(so_far_s);
    }
  }
  for (double scheduled_s : live.backlog_scheduled_s) {
    const double since_arrival_s = std::max(0.0, time_s - scheduled_s);
    m.longest_wait_s = std::max(m.longest_wait_s, since_arrival_s);
    if (since_arrival_s > kLongWait_s) ++m.long_waits;
    if (end_in_window) all.add(since_arrival_s);
  }
  m.delay_s = all.mean();
  m.delay_controlled_s = controlled.mean();
  m.delay_human_s = human.mean();
  const double lanes = static_cast<double>(live.controlled_lanes);
  m.aql_veh = r.window_s > 0 ? r.queued_integral / r.window_s / lanes : 0.0;
  m.collisions = r.collisions;
  m.collisions_controlled = r.collisions_controlled;
  m.collisions_human = r.collisions_human;
  m.collision_rate_pct = r.crossed ? 100.0 * r.collisions / r.crossed : 0.0;
  m.by_movement = r.by_movement;
  m.arrived = r.by_movement.total_arrived();
  m.service = r.by_movement.service();
  m.min_movement_service = r.by_movement.min_movement_service();
  m.inserted = r.inserted;
  m.exited = r.exited;
  m.removed = r.removed;
  m.present = static_cast<std::int64_t>(live.vehicles.size());
  m.still_waiting_mean_s = m.still_waiting ? wait_sum / m.still_waiting : 0.0;
  m.backlog = static_cast<std::int64_t>(live.backlog_scheduled_s.size());
  m.throughput_vph = r.window_s > 0 ? r.crossed / r.window_s * units::kSecondsPerHour : 0.0;
  m.mean_speed_mps =
      r.window_vehicle_seconds > 0 ? r.speed_integral / r.window_vehicle_seconds : 0.0;
  m.pet_events = r.pet_events;
  m.min_pet_s = r.min_pet_s;
  m.longest_idle_box_s = r.longest_idle_box_s;
  m.deadlock_breaks = r.deadlock_breaks;
  m.stopped_in_box = r.stopped_in_box;
  m.vehicle_seconds = r.vehicle_seconds;
  m.sim_s = time_s;
  return m;
}

}  // namespace sacrwb::sim
