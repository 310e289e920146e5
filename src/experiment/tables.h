// Shared by compare and ablate: comma lists in config values, and the evaluation columns of
// their table.csv / table.md files (docs/results-files.md).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "sacrwb/core/csv.h"
#include "sacrwb/experiment/evaluate.h"

namespace sacrwb::experiment {

// "a, b,c" -> {"a", "b", "c"}; empty items are dropped.
std::vector<std::string> split_list(const std::string& text);
// Throws ConfigError naming `key` unless every item of the comma list is a number in [0, 1]
// (values of world.rv_rate).
void check_rv_rates(const std::string& list, const std::string& key);

// seeds .. shield_rate, in the order of docs/results-files.md.
std::vector<std::string> eval_columns();
void write_eval_columns(CsvWriter& out, const EvalReport& r);
// The fraction of decisions a learned policy's shield changed, or -1 without a shield.
double shield_rate_of(const EvalReport& r);

// Fixed decimals, for Markdown tables.
std::string fixed(double v, int decimals);

// A run in a thread pool of `jobs` threads: fn(i) for i in [0, n); the first exception is
// rethrown after every started task finished.
void parallel_for(std::size_t n, std::size_t jobs, const std::function<void(std::size_t)>& fn);

}  // namespace sacrwb::experiment
