// The metric table (sim/metric_table.h): every metric the world, a grid and a controller report
// has one row, and the controllers' figures aggregate over a grid's intersections as `eval`
// has always aggregated them: counts summed, rates and means averaged.
#include "sacrwb/sim/metric_table.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/core/error.h"
#include "sacrwb/sim/metrics.h"
#include "sacrwb/sim/network.h"

namespace sacrwb::sim {
namespace {

TEST(MetricTable, EveryKeyHasOneRow) {
  std::set<std::string> keys;
  for (const MetricInfo& m : metric_table())
    EXPECT_TRUE(keys.insert(std::string(m.key)).second) << m.key << " twice";
  std::vector<std::string> reported;
  for (const auto& [k, v] : NetworkMetrics{}.items()) reported.push_back(k);  // totals too
  const control::ControlConfig cfg;
  for (const std::string& name : control::rule_controller_names())
    for (const auto& [k, v] : control::make_rule_controller(name, cfg)->episode_metrics())
      reported.push_back(k);
  for (const std::string& k : reported) EXPECT_NE(find_metric(k), nullptr) << k;
  // The world's own metrics come first, in the order the world reports them.
  const auto items = NetworkMetrics{}.items();
  for (std::size_t i = 0; i < items.size(); ++i) EXPECT_EQ(metric_table()[i].key, items[i].first);
}

TEST(MetricTable, FiguresNameEachMetricWithItsUnitAndTablesItsIntervalColumn) {
  std::set<std::string> labels;
  for (const MetricInfo& m : metric_table()) {
    EXPECT_FALSE(m.label.empty()) << m.key;
    EXPECT_TRUE(labels.insert(std::string(m.label)).second) << m.label << " twice";
    const std::string axis = axis_label(m.key);
    if (m.unit.empty())
      EXPECT_EQ(axis, m.label);
    else
      EXPECT_EQ(axis, std::string(m.label) + " (" + std::string(m.unit) + ")");
  }
  EXPECT_EQ(axis_label("delay_s"), "delay (s)");
  // The names the committed tables (results/*/table.csv) have always used.
  EXPECT_EQ(interval_column("delay_s"), "delay_ci95");
  EXPECT_EQ(interval_column("delay_crossed_s"), "delay_crossed_ci95");
  EXPECT_EQ(interval_column("aql_veh"), "aql_ci95");
  EXPECT_EQ(interval_column("throughput_vph"), "throughput_ci95");
  EXPECT_EQ(interval_column("crossed"), "crossed_ci95");
  EXPECT_THROW(axis_label("delay"), Error);
  EXPECT_THROW(interval_column("delay"), Error);
}

TEST(MetricTable, ControllerFiguresAggregateOverIntersectionsAsBefore) {
  // Counts are summed; a key naming a rate or a mean is averaged.
  for (const char* k :
       {"guard_requests", "guard_grants", "guard_holds", "guard_withdrawn", "guard_cycle_breaks"})
    EXPECT_EQ(metric_info(k).over_intersections, OverIntersections::kSum) << k;
  for (const char* k : {"shield_rate", "guard_grant_speed_mean_mps", "guard_grant_span_mean_s"})
    EXPECT_EQ(metric_info(k).over_intersections, OverIntersections::kMean) << k;
  // The world's metrics are recomputed from the pooled vehicles, never summed or averaged.
  for (const auto& [k, v] : NetworkMetrics{}.items())
    EXPECT_EQ(metric_info(k).over_intersections, OverIntersections::kPooled) << k;
}

TEST(MetricTable, ServiceRatiosPoolTheirCounts) {
  MovementCounts c;
  c.arrived[0] = 4;
  c.crossed[0] = 3;
  c.arrived[1] = 2;
  c.crossed[1] = 1;
  for (const MetricInfo& m : metric_table())
    EXPECT_EQ(m.over_episodes == OverEpisodes::kPooledRatio, m.from_counts != nullptr) << m.key;
  EXPECT_DOUBLE_EQ(metric_info("service").from_counts(c), 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(metric_info("min_movement_service").from_counts(c), c.min_movement_service());
}

TEST(MetricTable, AnUnknownKeyIsAnErrorNamingIt) {
  EXPECT_EQ(find_metric("guard_naps"), nullptr);
  try {
    metric_info("guard_naps");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("guard_naps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sacrwb::sim
