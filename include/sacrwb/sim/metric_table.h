// The metrics an evaluation reports, one row each: key, unit, how the evaluation protocol
// aggregates it over episodes and over a grid's intersections, and how compare's table and
// the report's figures show it. The world's metrics (sim::Metrics, sim::NetworkMetrics; what each
// means: docs/simulator.md) and the controllers' own figures (Controller::episode_metrics;
// docs/safety.md) are all here, so no reader decides by a key's spelling.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sacrwb::sim {

struct MovementCounts;

// How a seed's episodes make its value; the seeds' values then make a mean with a Student-t
// interval (experiment/evaluate.h).
enum class OverEpisodes {
  kMean,         // the mean of the episodes' values
  kPooledRatio,  // a ratio of the counts pooled over the episodes (never a mean of ratios)
  kMax,          // a worst case: the largest of every episode of every seed (no interval)
};

// How one episode's values at a grid's intersections make the network's value.
enum class OverIntersections {
  kPooled,  // the network recomputes it from every node's vehicles (sim::NetworkMetrics)
  kSum,     // a count: summed over the intersections
  kMean,    // a rate or a mean: averaged over the intersections
};

struct MetricInfo {
  std::string_view key;
  std::string_view label;  // a figure's axis, with the unit (axis_label)
  std::string_view unit;   // "" for counts and fractions
  OverEpisodes over_episodes;
  OverIntersections over_intersections;
  int decimals;  // digits after the point where compare's table shows it
  // For kPooledRatio: the ratio from the pooled counts.
  double (*from_counts)(const MovementCounts&) = nullptr;
};

// Every metric, world's first (in the order sim::Metrics::items and NetworkMetrics::items give
// them), then the controllers'.
const std::vector<MetricInfo>& metric_table();
// The row of `key`, nullptr when the table has none.
const MetricInfo* find_metric(std::string_view key);
// The row of `key`; throws Error naming the key when the table has none (a figure a new
// controller reports needs its row before an evaluation can aggregate it).
const MetricInfo& metric_info(std::string_view key);
// "label (unit)", or the label alone for a count or fraction: how a figure names the metric.
// Throws as metric_info.
std::string axis_label(std::string_view key);
// The CSV column of a table (compare, ablate) that holds the metric's 95 % half-width: the key
// without its unit's suffix, then _ci95 (delay_s: delay_ci95; crossed: crossed_ci95). The
// tables write it and the report reads it by this name. Throws as metric_info.
std::string interval_column(std::string_view key);

}  // namespace sacrwb::sim
