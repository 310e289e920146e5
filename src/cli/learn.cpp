// `sacrwb train` and `sacrwb eval`.
#include <iostream>
#include <memory>

#include "commands.h"
#include "output.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/evaluate.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"

namespace sacrwb::cli {
namespace {

struct TrainArgs {
  experiment::TrainOptions opt;
  std::int64_t seed = -1, threads = -1;
  int rank = -1, world_size = -1;
  std::string master;
  double dist_timeout_s = 60.0;
  std::string backend = "builtin";
};

struct EvalArgs {
  experiment::EvalOptions opt;
  bool quiet = false;
  std::string format = "table";
  std::string backend = "builtin";
};

int run_eval(EvalArgs& a) {
  if (a.format != "table" && a.format != "json")
    throw ConfigError("", "", "--format: '" + a.format + "' is not allowed; allowed: table, json");
  a.opt.backend = sim::parse_backend(a.backend);
  a.opt.progress = !a.quiet;
  const experiment::EvalReport r = experiment::evaluate(a.opt);
  if (a.format == "json") {
    Row row;
    for (const auto& m : r.metrics) {
      row.push_back({m.key, m.mean});
      row.push_back({m.key + "_ci95", m.ci95});
    }
    row.push_back({"cr_wilson_lo_pct", r.cr_wilson_lo_pct});
    row.push_back({"cr_wilson_hi_pct", r.cr_wilson_hi_pct});
    row.push_back({"pooled_collisions", static_cast<double>(r.collisions)});
    row.push_back({"pooled_crossed", static_cast<double>(r.crossed)});
    row.push_back({"pooled_arrived", static_cast<double>(r.by_movement.total_arrived())});
    row.push_back({"pooled_service", r.by_movement.service()});
    row.push_back({"pooled_min_movement_service", r.by_movement.min_movement_service()});
    row.push_back({"long_wait_episodes", static_cast<double>(r.long_wait_episodes)});
    row.push_back({"pooled_longest_wait_s", r.longest_wait_s});
    row.push_back({"seeds", static_cast<double>(r.seeds)});
    row.push_back({"episodes", static_cast<double>(r.episodes)});
    row.push_back({"steps", static_cast<double>(r.steps)});
    row.push_back({"wall_s", r.wall_s});
    std::cout << to_json(row, {{"controller", r.controller},
                               {"demand", r.demand},
                               {"layout", r.layout},
                               {"network", r.network}})
              << "\n";
    return kExitOk;
  }
  std::cout << "controller " << r.controller << ", demand " << r.demand << ", layout " << r.layout
            << (r.network == "1x1" ? std::string() : ", " + r.network + " network") << ": "
            << r.seeds << " seeds x " << r.episodes << " episodes x " << r.steps
            << " steps (mean and 95% interval across seeds)\n";
  std::size_t w = 8;
  for (const auto& m : r.metrics) w = std::max(w, m.key.size());
  for (const auto& m : r.metrics) {
    std::cout << m.key << std::string(w + 2 - m.key.size(), ' ') << format_number(m.mean);
    if (m.ci95 > 0) std::cout << " +- " << format_number(m.ci95);
    std::cout << "\n";
  }
  std::cout << "collision rate, pooled: " << r.collisions << " / " << r.crossed << " = "
            << format_number(r.crossed ? 100.0 * r.collisions / r.crossed : 0.0)
            << "% (Wilson 95%: " << format_number(r.cr_wilson_lo_pct) << " to "
            << format_number(r.cr_wilson_hi_pct) << "%)\n";
  const sim::MovementId worst = r.by_movement.worst_movement();
  std::cout << "service, pooled: " << r.by_movement.total_crossed() << " / "
            << r.by_movement.total_arrived() << " = " << format_number(r.by_movement.service())
            << "; min_movement_service " << format_number(r.by_movement.min_movement_service())
            << (worst >= 0 ? " (" + sim::movement_name(worst) + ")" : std::string()) << "\n";
  return kExitOk;
}

}  // namespace

Runner add_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* sub = app.add_subcommand(
      "train",
      "Train SAC-RWB, the learned manager (safe-sac) or Wang's DQN (the config's algorithm), on "
      "the built-in simulator or SUMO");
  sub->add_option("--config", a->opt.config_path, "TOML config (e.g. configs/quick.toml)");
  sub->add_option("--out", a->opt.out_dir, "Run directory")->required();
  sub->add_option("--set", a->opt.overrides, "Override a config key: section.key=value");
  sub->add_flag("--resume", a->opt.resume, "Continue the run in --out from its checkpoint");
  sub->add_option("--seed", a->seed, "Seed (overrides train.seed)")->check(seed_range());
  sub->add_option("--threads", a->threads, "LibTorch intra-op threads (default 1)")
      ->check(integer_in(1, kMaxThreads));
  sub->add_flag("--quiet", a->opt.quiet, "No progress output");
  sub->add_option("--backend", a->backend, "builtin | sumo (episodes in SUMO, slower)")
      ->capture_default_str();
  sub->add_option("--rank", a->rank, "Data-parallel: this process's rank (or RANK)")
      ->check(integer_in(0, kMaxRanks - 1));
  sub->add_option("--world-size", a->world_size,
                  "Data-parallel: number of ranks (or WORLD_SIZE); see docs/distributed.md")
      ->check(integer_in(1, kMaxRanks));
  sub->add_option("--master", a->master,
                  "Data-parallel: HOST:PORT of rank 0's store (or MASTER_ADDR, MASTER_PORT)");
  sub->add_option("--dist-timeout", a->dist_timeout_s,
                  "Data-parallel: seconds before a silent rank stops the others")
      ->capture_default_str()
      ->check(positive_seconds());
  return [a] {
    a->opt.backend = sim::parse_backend(a->backend);
    if (a->seed >= 0) a->opt.seed = a->seed;
    if (a->threads > 0) a->opt.threads = a->threads;
    experiment::DistributedOptions& d = a->opt.dist;
    d.read_environment();
    if (a->world_size >= 0) {
      d.world_size = a->world_size;
      d.enabled = true;
    }
    if (a->rank >= 0) d.rank = a->rank;
    if (!a->master.empty()) d.set_master(a->master);
    d.timeout_s = a->dist_timeout_s;
    if (d.enabled) d.validate();
    const auto s = experiment::train(a->opt);
    std::cout << "trained " << s.episodes << " episodes (" << s.env_steps << " env steps, "
              << s.updates << " updates) in " << format_number(s.wall_s) << " s; run in "
              << a->opt.out_dir << "\n";
    return kExitOk;
  };
}

Runner add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand("eval", "Evaluate a trained run or a rule controller");
  sub->add_option("--run", a->opt.run_dir, "Run directory of a trained policy")
      ->transform(input_path);
  sub->add_option(
      "--controller", a->opt.controller,
      "Rule controller: " + control::rule_controller_list(" | ") +
          " | sumo:allway_stop | sumo:priority | sumo:traffic_light (with --backend sumo)");
  sub->add_option("--config", a->opt.config_path, "TOML config (with --controller)");
  sub->add_option("--set", a->opt.overrides, "Override a config key: section.key=value");
  sub->add_option("--demand", a->opt.demand, "low | medium | high | ramp | FILE.csv")
      ->transform(demand_input);
  sub->add_option("--seeds", a->opt.seeds, "Number of evaluation seeds")
      ->capture_default_str()
      ->check(integer_in(1, kMaxEvalSeeds));
  sub->add_option("--first-seed", a->opt.first_seed, "First seed")
      ->capture_default_str()
      ->check(seed_range());
  sub->add_option("--episodes", a->opt.episodes, "Episodes per seed")
      ->capture_default_str()
      ->check(integer_in(1, kMaxEvalEpisodes));
  sub->add_option("--steps", a->opt.steps, "Decision steps per episode")
      ->capture_default_str()
      ->check(integer_in(1, kMaxDecisionSteps));
  sub->add_option("--min-crossed", a->opt.min_crossed,
                  "Add episodes per seed until this many vehicles crossed (0: off)")
      ->capture_default_str()
      ->check(integer_in(0, kMaxMinCrossed));
  sub->add_option("--warmup-s", a->opt.warmup_s,
                  "Exclude the first seconds of each episode (shorter than the episode)")
      ->capture_default_str()
      ->check(nonnegative_seconds());
  sub->add_option("--threads", a->opt.threads, "LibTorch intra-op threads")
      ->capture_default_str()
      ->check(integer_in(1, kMaxThreads));
  sub->add_flag("--quiet", a->quiet, "No progress output");
  sub->add_option("--backend", a->backend, "builtin | sumo (SUMO through libsumo)")
      ->capture_default_str();
  sub->add_option("--format", a->format, "table | json")->capture_default_str();
  return [a] { return run_eval(*a); };
}

Runner add_export(CLI::App& app) {
  struct Args {
    std::string run, out, format = "checkpoint";
    std::vector<std::string> overrides;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "export", "Copy a trained run's policy alone (no critics, optimisers or replay) to ship it");
  sub->add_option("--run", a->run, "Run directory")->transform(input_path)->required();
  sub->add_option("--out", a->out, "Directory of the exported model")->required();
  sub->add_option("--set", a->overrides,
                  "Override a key of the exported config.toml (the setting the model ships "
                  "with): section.key=value");
  sub->add_option("--format", a->format,
                  "checkpoint (for eval, compare, replay) | safetensors (the actor for Python: "
                  "docs/python.md)")
      ->capture_default_str();
  return [a] {
    if (a->format != "checkpoint" && a->format != "safetensors")
      throw ConfigError(
          "", "", "--format: '" + a->format + "' is not allowed; allowed: checkpoint, safetensors");
    const bool tensors = a->format == "safetensors";
    const auto bytes = tensors ? experiment::export_safetensors(a->run, a->out, a->overrides)
                               : experiment::export_policy(a->run, a->out, a->overrides);
    std::cout << "exported the policy of " << a->run << " to " << a->out << " ("
              << (tensors ? "policy.safetensors " : "checkpoint ")
              << format_number(static_cast<double>(bytes) / 1024.0) << " KiB)\n";
    return kExitOk;
  };
}

}  // namespace sacrwb::cli
