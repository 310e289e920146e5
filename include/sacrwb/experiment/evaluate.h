// `sacrwb eval`: the evaluation protocol of DESIGN.md section 10. A controller runs E episodes
// x `steps` decision steps on each of S seeds (1001.. by default, disjoint from training), in
// test mode with a deterministic policy; every metric is reported as the mean over seeds with
// a Student-t 95% interval, and the collision rate also with a Wilson interval from the
// pooled counts.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sacrwb::experiment {

struct EvalOptions {
  std::string run_dir;     // a trained run (config.toml + checkpoint.pt), or
  std::string controller;  // a rule controller: idm, human, fcfs
  std::string config_path;
  std::vector<std::string> overrides;
  std::string demand;  // empty: the config's
  std::int64_t seeds = 3;
  std::int64_t first_seed = 1001;
  std::int64_t episodes = 10;
  std::int64_t steps = 1000;
  double warmup_s = 0.0;
  std::int64_t threads = 1;
};

struct MetricSummary {
  std::string key;
  double mean = 0, ci95 = 0;
};

struct EvalReport {
  std::string controller, demand, layout;
  std::vector<MetricSummary> metrics;
  std::int64_t collisions = 0, crossed = 0;  // pooled
  double cr_wilson_lo_pct = 0, cr_wilson_hi_pct = 0;
  double wall_s = 0;
  std::int64_t seeds = 0, episodes = 0, steps = 0;
};

EvalReport evaluate(const EvalOptions& options);

// Student t quantile for a two-sided 95% interval with `dof` degrees of freedom.
double student_t95(std::int64_t dof);
// Wilson score interval (95%) for k successes in n trials, as fractions.
std::pair<double, double> wilson95(std::int64_t k, std::int64_t n);

}  // namespace sacrwb::experiment
