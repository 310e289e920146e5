#include "sacrwb/experiment/evaluate.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {

double student_t95(std::int64_t dof) {
  static const double kT[] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365,
                              2.306, 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
                              2.120, 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
                              2.064, 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof <= 0) return 0.0;
  return dof <= 30 ? kT[dof] : 1.960;
}

std::pair<double, double> wilson95(std::int64_t k, std::int64_t n) {
  if (n <= 0) return {0.0, 0.0};
  const double z = 1.959964, p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1.0 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

EvalReport evaluate(const EvalOptions& o) {
  if (o.run_dir.empty() == o.controller.empty())
    throw ConfigError("", "", "eval: give exactly one of --run RUN_DIR or --controller NAME");
  if (o.seeds < 1) throw ConfigError("", "", "--seeds: must be at least 1");
  if (o.episodes < 1) throw ConfigError("", "", "--episodes: must be at least 1");
  if (o.steps < 1) throw ConfigError("", "", "--steps: must be at least 1");
  set_torch_threads(static_cast<int>(o.threads));

  TrainConfig cfg;
  std::unique_ptr<control::Controller> controller;
  EvalReport rep;
  if (!o.run_dir.empty()) {
    const auto path = std::filesystem::path(o.run_dir) / "config.toml";
    if (!std::filesystem::exists(path))
      throw ConfigError("", "", "--run: " + o.run_dir + " is not a run directory (no config.toml)");
    cfg = load_train_config(path.string(), o.overrides);
    controller = load_policy_controller(o.run_dir, cfg);
    rep.controller = cfg.algorithm + ":" + o.run_dir;
  } else {
    cfg = load_train_config(o.config_path, o.overrides);
    controller = control::make_rule_controller(o.controller, cfg.control);
    rep.controller = o.controller;
  }
  cfg.scenario.world.mode = "test";
  cfg.scenario.world.warmup_s = o.warmup_s;
  if (!o.demand.empty()) cfg.scenario.demand.profile = o.demand;
  cfg.scenario.validate();
  rep.demand = cfg.scenario.demand.profile;
  rep.layout = cfg.scenario.layout.layout;
  rep.seeds = o.seeds;
  rep.episodes = o.episodes;
  rep.steps = o.steps;

  auto layout = std::make_shared<const sim::Layout>(cfg.scenario.layout);
  auto profile = std::make_shared<const sim::DemandProfile>(
      sim::DemandProfile::from_config(cfg.scenario.demand));
  control::EpisodeOptions opt;
  opt.decision_steps = o.steps;

  std::vector<std::string> keys;
  std::vector<std::vector<double>> per_seed;  // [seed][metric]
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t s = 0; s < o.seeds; ++s) {
    const auto seed = static_cast<std::uint64_t>(o.first_seed + s);
    std::vector<double> sums;
    for (std::int64_t e = 0; e < o.episodes; ++e) {
      sim::World world(cfg.scenario, layout, profile,
                       derive_seed(seed, static_cast<std::uint64_t>(e)));
      const auto r = control::run_episode(world, *controller, cfg.control.human, opt);
      const auto items = r.metrics.items();
      if (keys.empty())
        for (const auto& [k, v] : items) keys.push_back(k);
      sums.resize(items.size(), 0.0);
      for (std::size_t i = 0; i < items.size(); ++i) sums[i] += items[i].second;
      rep.collisions += r.metrics.collisions;
      rep.crossed += r.metrics.crossed;
    }
    for (double& v : sums) v /= static_cast<double>(o.episodes);
    per_seed.push_back(sums);
  }
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double t = student_t95(o.seeds - 1);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    double mean = 0, var = 0;
    for (const auto& row : per_seed) mean += row[i];
    mean /= static_cast<double>(per_seed.size());
    for (const auto& row : per_seed) var += (row[i] - mean) * (row[i] - mean);
    const double sd = per_seed.size() > 1 ? std::sqrt(var / (per_seed.size() - 1)) : 0.0;
    rep.metrics.push_back(
        {keys[i], mean, t * sd / std::sqrt(static_cast<double>(per_seed.size()))});
  }
  const auto [lo, hi] = wilson95(rep.collisions, rep.crossed);
  rep.cr_wilson_lo_pct = 100.0 * lo;
  rep.cr_wilson_hi_pct = 100.0 * hi;
  return rep;
}

}  // namespace sacrwb::experiment
