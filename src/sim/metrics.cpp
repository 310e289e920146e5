#include "sacrwb/sim/metrics.h"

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

}  // namespace sacrwb::sim
