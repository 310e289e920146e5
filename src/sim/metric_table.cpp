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
      {"awt_s", "AWT", "s", E::kMean, I::kPooled, 2},
      {"delay_s", "delay", "s", E::kMean, I::kPooled, 2},
      {"delay_crossed_s", "delay of the vehicles through", "s", E::kMean, I::kPooled, 2},
      {"delay_human_s", "delay of human drivers", "s", E::kMean, I::kPooled, 1},
      {"delay_controlled_s", "delay of controlled vehicles", "s", E::kMean, I::kPooled, 1},
      {"aql_veh", "AQL", "veh/lane", E::kMean, I::kPooled, 3},
      {"collision_rate_pct", "collision rate", "%", E::kMean, I::kPooled, 3},
      {"collisions", "collisions", "", E::kMean, I::kPooled, 1},
      {"collisions_controlled", "collisions with a controlled vehicle", "", E::kMean, I::kPooled,
       1},
      {"collisions_human", "collisions of two human drivers", "", E::kMean, I::kPooled, 1},
      {"crossed", "vehicles crossed", "", E::kMean, I::kPooled, 0},
      {"arrived", "arrivals", "", E::kMean, I::kPooled, 0},
      {"service", "crossed / arrived", "", E::kPooledRatio, I::kPooled, 3, service},
      {"min_movement_service", "least crossed / arrived of a movement", "", E::kPooledRatio,
       I::kPooled, 3, min_movement_service},
      {"inserted", "vehicles inserted", "", E::kMean, I::kPooled, 0},
      {"exited", "vehicles exited", "", E::kMean, I::kPooled, 0},
      {"removed", "vehicles removed", "", E::kMean, I::kPooled, 0},
      {"present", "vehicles present at the end", "", E::kMean, I::kPooled, 0},
      {"still_waiting", "vehicles still waiting", "", E::kMean, I::kPooled, 0},
      {"still_waiting_mean_s", "wait so far of those still waiting", "s", E::kMean, I::kPooled, 1},
      {"long_waits", "long waits", "", E::kMean, I::kPooled, 0},
      {"longest_wait_s", "longest wait", "s", E::kMean, I::kPooled, 0},
      {"longest_idle_box_s", "longest empty box with vehicles queued", "s", E::kMax, I::kPooled, 0},
      {"backlog", "insertion backlog", "", E::kMean, I::kPooled, 0},
      {"throughput_vph", "throughput", "veh/h", E::kMean, I::kPooled, 0},
      {"mean_speed_mps", "mean speed", "m/s", E::kMean, I::kPooled, 2},
      {"pet_events", "PET events", "", E::kMean, I::kPooled, 0},
      {"min_pet_s", "least PET", "s", E::kMean, I::kPooled, 2},
      {"deadlock_breaks", "deadlock breaks", "", E::kMean, I::kPooled, 0},
      {"stopped_in_box", "stops in the box", "", E::kMean, I::kPooled, 0},
      {"vehicle_seconds", "vehicle-seconds", "s", E::kMean, I::kPooled, 0},
      {"sim_s", "simulated time", "s", E::kMean, I::kPooled, 0},
      // sim::NetworkMetrics (docs/simulator.md, "Networks").
      {"travel_time_s", "travel time", "s", E::kMean, I::kPooled, 1},
      {"trip_delay_s", "trip delay", "s", E::kMean, I::kPooled, 1},
      {"stops_per_vehicle", "stops per vehicle", "", E::kMean, I::kPooled, 2},
      {"hops_per_trip", "intersections per trip", "", E::kMean, I::kPooled, 2},
      {"crossings", "crossings", "", E::kMean, I::kPooled, 0},
      // Controllers' own figures (Controller::episode_metrics; docs/safety.md, "What `eval`
      // reports").
      {"shield_rate", "shielded decisions / decisions", "", E::kMean, I::kMean, 3},
      {"guard_requests", "layer requests", "", E::kMean, I::kSum, 0},
      {"guard_grants", "layer grants", "", E::kMean, I::kSum, 0},
      {"guard_slots", "timed slots granted", "", E::kMean, I::kSum, 0},
      {"guard_slot_upgrades", "slot upgrades", "", E::kMean, I::kSum, 0},
      {"guard_holds", "holds", "", E::kMean, I::kSum, 0},
      {"guard_withdrawn", "grants withdrawn", "", E::kMean, I::kSum, 0},
      {"guard_cycle_breaks", "waiting cycles broken", "", E::kMean, I::kSum, 0},
      {"guard_grant_speed_mean_mps", "speed at grant", "m/s", E::kMean, I::kMean, 2},
      {"guard_grant_span_mean_s", "granted span", "s", E::kMean, I::kMean, 2},
      {"lookahead_decisions", "lookahead decisions", "", E::kMean, I::kSum, 0},
      {"lookahead_reordered", "decisions reordered", "", E::kMean, I::kSum, 0},
      {"lookahead_candidates_mean", "candidates per decision", "", E::kMean, I::kMean, 2},
      {"lookahead_blended", "decisions with the other approach", "", E::kMean, I::kSum, 0},
      {"oracle_judged", "decisions judged by the oracle", "", E::kMean, I::kSum, 0},
      {"oracle_branches", "oracle branches", "", E::kMean, I::kSum, 0},
  };
  return table;
}

const MetricInfo* find_metric(std::string_view key) {
  for (const MetricInfo& m : metric_table())
    if (m.key == key) return &m;
  return nullptr;
}

std::string axis_label(std::string_view key) {
  const MetricInfo& m = metric_info(key);
  return std::string(m.label) + (m.unit.empty() ? "" : " (" + std::string(m.unit) + ")");
}

std::string interval_column(std::string_view key) {
  const MetricInfo& m = metric_info(key);
  const std::string_view stem = m.unit.empty() ? key : key.substr(0, key.rfind('_'));
  return std::string(stem) + "_ci95";
}

const MetricInfo& metric_info(std::string_view key) {
  if (const MetricInfo* m = find_metric(key)) return *m;
  throw Error("metric '" + std::string(key) +
              "' has no row in the metric table (include/sacrwb/sim/metric_table.h)");
}

}  // namespace sacrwb::sim
