// `sacrwb ablate` (paper Table III): trains the variants full / no-bias / no-risk on several
// seeds as parallel processes, evaluates every run at each demand, and writes the table, the
// training curves and the risk-predictor analyses. Result files: docs/results-files.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/core/config.h"

namespace sacrwb::experiment {

struct AblationConfig {
  std::string train_config = "configs/quick.toml";  // relative to the working directory
  std::string train_overrides;                      // "section.key=value,..." for every run
  std::string variants = "full,no-bias,no-risk";
  std::string seeds = "1,2,3";  // training seeds
  std::string demands = "low,medium,high";
  std::string table_demand = "medium";  // the demand of the Table III analogue
  std::int64_t eval_seeds = 3;
  std::int64_t eval_first_seed = 1001;
  std::int64_t eval_episodes = 4;
  std::int64_t eval_steps = 1000;
  std::int64_t min_crossed = 0;  // pooled per run and demand
  bool analyze = true;           // attention maps and sensitivity of the first seed's runs

  // The comma-separated lists, split (the order they are written in).
  struct Lists {
    std::vector<std::string> variants, seeds, demands, train_overrides;
  };

  void visit(config::Visitor& v);
  // Throws ConfigError naming the key of a bad item, a repeated one or an empty list.
  void validate() const { (void)lists(); }
  Lists lists() const;  // split and checked (ConfigError as validate)
};

struct AblateOptions {
  std::string config_path;
  std::string out_dir;
  std::vector<std::string> overrides;  // ablation.key=value
  std::int64_t jobs = 1;               // training processes / evaluation threads side by side
  std::int64_t ranks = 1;              // data-parallel ranks per training (sacrwb launch)
  bool quiet = false;
  std::string executable;  // the sacrwb binary for the training processes (default: this one)
  // Replace the results in out_dir made by another command or config (refused otherwise),
  // its trained runs and finished evaluations included.
  bool overwrite = false;
};

// Every key of an ablation config file ([ablation]) with its help, range and value: the
// defaults, or those of the TOML file at `path` when it is not empty (`sacrwb config ablation`).
std::string ablation_keys_toml(const std::string& path = "");

struct AblationSummary {
  std::int64_t runs_trained = 0, runs_reused = 0;
  std::string table_md;  // the Table III analogue
};

// Every file is written atomically and listed in DIR/manifest.txt; finished trainings are
// reused, interrupted ones resumed, and finished evaluations kept in DIR/cells/, so the same
// command run again redoes neither. Throws InputError for a DIR of another command or config
// (unless overwrite) or one that cannot be written, before any training.
AblationSummary run_ablation(const AblateOptions& options);

}  // namespace sacrwb::experiment
