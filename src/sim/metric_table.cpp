#include "sacrwb/sim/metric_table.h"

#include <string>

#include "sacrwb/core/error.h"
#include "sacrwb/sim/metrics.h"

namespace sacrwb::sim {

namespace {

double service(const MovementCounts& c) { return c.service(); }
double min_movement_service(const MovementCounts& c) { return c.min_movement_service(); }

}  // namespace

const std::vector<MetricInfo>& metric_table() {
  using E = OverEpisodes;
  using I = OverIntersections;
  static const std::vector<MetricInfo> table = {
      // sim::Metrics (docs/simulator.md, "Metrics").
      {"awt_s", "s", E::kMean, I::kPooled, 2},
      {"delay_s", "s", E::kMean, I::kPooled, 2},
      {"delay_crossed_s", "s", E::kMean, I::kPooled, 2},
      {"delay_human_s", "s", E::kMean, I::kPooled, 1},
      {"delay_controlled_s", "s", E::kMean, I::kPooled, 1},
      {"aql_veh", "veh", E::kMean, I::kPooled, 3},
      {"collision_rate_pct", "%", E::kMean, I::kPooled, 3},
      {"collisions", "", E::kMean, I::kPooled, 1},
      {"collisions_controlled", "", E::kMean, I::kPooled, 1},
      {"collisions_human", "", E::kMean, I::kPooled, 1},
      {"crossed", "", E::kMean, I::kPooled, 0},
      {"arrived", "", E::kMean, I::kPooled, 0},
      {"service", "", E::kPooledRatio, I::kPooled, 3, service},
      {"min_movement_service", "", E::kPooledRatio, I::kPooled, 3, min_movement_service},
      {"inserted", "", E::kMean, I::kPooled, 0},
      {"exited", "", E::kMean, I::kPooled, 0},
      {"removed", "", E::kMean, I::kPooled, 0},
      {"present", "", E::kMean, I::kPooled, 0},
      {"still_waiting", "", E::kMean, I::kPooled, 0},
      {"still_waiting_mean_s", "s", E::kMean, I::kPooled, 1},
      {"long_waits", "", E::kMean, I::kPooled, 0},
      {"longest_wait_s", "s", E::kMean, I::kPooled, 0},
      {"backlog", "", E::kMean, I::kPooled, 0},
      {"throughput_vph", "veh/h", E::kMean, I::kPooled, 0},
      {"mean_speed_mps", "m/s", E::kMean, I::kPooled, 2},
      {"pet_events", "", E::kMean, I::kPooled, 0},
      {"min_pet_s", "s", E::kMean, I::kPooled, 2},
      {"deadlock_breaks", "", E::kMean, I::kPooled, 0},
      {"stopped_in_box", "", E::kMean, I::kPooled, 0},
      {"vehicle_seconds", "s", E::kMean, I::kPooled, 0},
      {"sim_s", "s", E::kMean, I::kPooled, 0},
      // sim::NetworkMetrics (docs/simulator.md, "Networks").
      {"travel_time_s", "s", E::kMean, I::kPooled, 1},
      {"trip_delay_s", "s", E::kMean, I::kPooled, 1},
      {"stops_per_vehicle", "", E::kMean, I::kPooled, 2},
      {"hops_per_trip", "", E::kMean, I::kPooled, 2},
      {"crossings", "", E::kMean, I::kPooled, 0},
      // Controllers' own figures (Controller::episode_metrics; docs/safety.md, "What `eval`
      // reports").
      {"shield_rate", "", E::kMean, I::kMean, 3},
      {"guard_requests", "", E::kMean, I::kSum, 0},
      {"guard_grants", "", E::kMean, I::kSum, 0},
      {"guard_slots", "", E::kMean, I::kSum, 0},
      {"guard_slot_upgrades", "", E::kMean, I::kSum, 0},
      {"guard_holds", "", E::kMean, I::kSum, 0},
      {"guard_withdrawn", "", E::kMean, I::kSum, 0},
      {"guard_cycle_breaks", "", E::kMean, I::kSum, 0},
      {"guard_grant_speed_mean_mps", "m/s", E::kMean, I::kMean, 2},
      {"guard_grant_span_mean_s", "s", E::kMean, I::kMean, 2},
      {"lookahead_decisions", "", E::kMean, I::kSum, 0},
      {"lookahead_reordered", "", E::kMean, I::kSum, 0},
      {"lookahead_candidates_mean", "", E::kMean, I::kMean, 2},
  };
  return table;
}

const MetricInfo* find_metric(std::string_view key) {
  for (const MetricInfo& m : metric_table())
    if (m.key == key) return &m;
  return nullptr;
}

const MetricInfo& metric_info(std::string_view key) {
  if (const MetricInfo* m = find_metric(key)) return *m;
  throw Error("metric '" + std::string(key) +
              "' has no row in the metric table (include/sacrwb/sim/metric_table.h)");
}

}  // namespace sacrwb::sim
