// `sacrwb compare` (paper Table II and the dynamic-performance figure): every controller on the
// same seeds and demand presets, for each layout and IDM preset, on the evaluation protocol of
// docs/training.md, with enough episodes that the collision rate rests on at least
// `min_crossed` vehicles per controller. Result files: docs/results-files.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/core/config.h"
#include "sacrwb/experiment/evaluate.h"

namespace sacrwb::experiment {

struct CompareConfig {
  std::string controllers = "idm,human,fcfs,signal,aim";  // rule controllers
  std::string runs;         // trained runs as "label=RUN_DIR,...", each evaluated on its own layout
  bool transfer = false;    // evaluate the runs on every layout and IDM preset too
  std::string base_config;  // TOML scenario for the rule controllers (empty: defaults)
  std::string layouts = "dedicated,shared";
  std::string idm = "paper,realistic";  // IDM presets (realistic: configs/realistic.toml)
  std::string rv_rates = "1";  // world.rv_rate values: share of vehicles the controller drives
  std::string networks;        // ROWSxCOLS grids, e.g. "1x4,4x4" (empty: as configured)
  std::string demands = "low,medium,high";
  std::string drivers;              // human.drivers values (empty: as configured)
  std::string demand_scales = "1";  // demand.scale values: every flow times each
  std::int64_t seeds = 3;
  std::int64_t first_seed = 1001;
  std::int64_t episodes = 10;  // per seed, before the min_crossed rounds
  std::int64_t steps = 1000;
  std::int64_t min_crossed = 30000;
  std::int64_t max_episodes = 400;  // per seed
  bool ramp = true;                 // the dynamic series under the ramp demand
  std::int64_t ramp_episodes = 2;   // per seed

  // The comma-separated lists, split (the order they are written in).
  struct Lists {
    std::vector<std::string> controllers, runs, layouts, idm, rv_rates, networks, demands;
    std::vector<std::string> drivers, demand_scales;
  };

  void visit(config::Visitor& v);
  // Throws ConfigError naming the key of a bad item, a repeated one or an empty list.
  void validate() const { (void)lists(); }
  Lists lists() const;  // split and checked (ConfigError as validate)
};

struct CompareOptions {
  std::string config_path;
  std::string out_dir;
  std::vector<std::string> overrides;  // compare.key=value
  std::int64_t jobs = 1;               // evaluations run side by side (threads)
  bool quiet = false;
  // Replace the results in out_dir made by another command or config (refused otherwise),
  // and start over instead of reusing its finished evaluations.
  bool overwrite = false;
};

struct CompareRow {
  std::string layout, idm, rv_rate, demand, controller;
  std::string network;       // ROWSxCOLS, "" when compare.networks is empty
  std::string drivers;       // human.drivers, "" when compare.drivers is empty
  std::string demand_scale;  // demand.scale
  EvalReport report;
};

// Runs the comparison, writes DIR/{config.toml,manifest.txt,table.csv,table.md,ramp/*.csv}
// (each atomically) and returns the rows in table order. Every finished evaluation is kept in
// DIR/cells/, so the same command run again after an interruption evaluates only the rest.
// Throws InputError for a DIR of another command or config (unless overwrite) or one that
// cannot be written, before any evaluation.
std::vector<CompareRow> run_compare(const CompareOptions& options);

// Every key of a compare config file ([compare]) with its help, range and value: the defaults,
// or those of the TOML file at `path` when it is not empty (`sacrwb config compare`).
std::string compare_keys_toml(const std::string& path = "");

// The Markdown table of one scenario's rows (paper Table II plus delay, throughput, intervals
// and the pooled min_movement_service); `by_driver` adds the delay of human-driven and of
// controlled vehicles (mixed traffic).
std::string markdown_table(const std::vector<const EvalReport*>& rows,
                           const std::vector<std::string>& labels,
                           const std::string& label_column = "controller", bool by_driver = false);

}  // namespace sacrwb::experiment
