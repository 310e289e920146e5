#include "sacrwb/sim/metrics.h"

#include "sacrwb/core/units.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::sim {

std::vector<std::pair<std::string, double>> Metrics::items() const {
  auto d = [](std::int64_t v) { return static_cast<double>(v); };
  return {
      {"awt_s", awt_s},
      {"delay_s", delay_s},
      {"aql_veh", aql_veh},
      {"collision_rate_pct", collision_rate_pct},
      {"collisions", d(collisions)},
      {"crossed", d(crossed)},
      {"inserted", d(inserted)},
      {"exited", d(exited)},
      {"removed", d(removed)},
      {"present", d(present)},
      {"still_waiting", d(still_waiting)},
      {"still_waiting_mean_s", still_waiting_mean_s},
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

Metrics summarize(const MetricsRecorder& r, const std::vector<Vehicle>& vehicles,
                  int controlled_lanes, std::int64_t backlog, double time_s) {
  Metrics m;
  m.crossed = r.crossed;
  m.awt_s = r.crossed ? r.waiting_sum_s / r.crossed : 0.0;
  m.delay_s = r.left_box ? r.delay_sum_s / r.left_box : 0.0;
  const double lanes = static_cast<double>(controlled_lanes);
  m.aql_veh = r.window_s > 0 ? r.queued_integral / r.window_s / lanes : 0.0;
  m.collisions = r.collisions;
  m.collision_rate_pct = r.crossed ? 100.0 * r.collisions / r.crossed : 0.0;
  m.inserted = r.inserted;
  m.exited = r.exited;
  m.removed = r.removed;
  m.present = static_cast<std::int64_t>(vehicles.size());
  double wait_sum = 0;
  for (const auto& v : vehicles)
    if (!v.crossed && v.waiting_s > 0) {
      ++m.still_waiting;
      wait_sum += v.waiting_s;
    }
  m.still_waiting_mean_s = m.still_waiting ? wait_sum / m.still_waiting : 0.0;
  m.backlog = backlog;
  m.throughput_vph = r.window_s > 0 ? r.crossed / r.window_s * units::kSecondsPerHour : 0.0;
  m.mean_speed_mps =
      r.window_vehicle_seconds > 0 ? r.speed_integral / r.window_vehicle_seconds : 0.0;
  m.pet_events = r.pet_events;
  m.min_pet_s = r.min_pet_s;
  m.deadlock_breaks = r.deadlock_breaks;
  m.stopped_in_box = r.stopped_in_box;
  m.vehicle_seconds = r.vehicle_seconds;
  m.sim_s = time_s;
  return m;
}

}  // namespace sacrwb::sim
