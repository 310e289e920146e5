#include "sacrwb/experiment/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "oracle_filter.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/progress_meter.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/run_files.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/kinematics.h"
#include "sacrwb/sim/metric_table.h"
#include "sacrwb/sim/network.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/backends.h"
#include "sacrwb/sumo/sumo_grid.h"

namespace sacrwb::experiment {

double student_t95(std::int64_t dof) {
  static const double kT[] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365,
                              2.306, 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
                              2.120, 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
                              2.064, 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof <= 0) return 0.0;
  return dof <= 30 ? kT[dof] : 1.960;
}

std::pair<double, double> mean_ci95(const std::vector<double>& xs) {
  if (xs.empty()) return {std::nan(""), std::nan("")};
  const double n = static_cast<double>(xs.size());
  double mean = 0, var = 0;
  for (double x : xs) mean += x;
  mean /= n;
  for (double x : xs) var += (x - mean) * (x - mean);
  const double sd = xs.size() > 1 ? std::sqrt(var / (n - 1)) : 0.0;
  return {mean, student_t95(static_cast<std::int64_t>(xs.size()) - 1) * sd / std::sqrt(n)};
}

std::pair<double, double> wilson95(std::int64_t k, std::int64_t n) {
  if (n <= 0) return {0.0, 0.0};
  const double z = 1.959964, p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1.0 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string long_wait_warning(const EvalReport& r) {
  if (r.long_wait_episodes == 0) return "";
  std::ostringstream w;
  const sim::MovementId worst = r.by_movement.worst_movement();
  w << "warning: eval " << r.controller << ", " << r.layout << " layout, " << r.demand
    << " demand: " << r.long_wait_episodes << " of " << r.seeds * r.episodes
    << " episodes ended with vehicles not yet across the stop line " << sim::kLongWait_s
    << " s after their arrival (" << r.long_waits << " such vehicles in all, the longest "
    << std::fixed << std::setprecision(0) << r.longest_wait_s << " s); pooled min_movement_service "
    << std::setprecision(3) << r.by_movement.min_movement_service();
  if (worst >= 0) w << " (" << sim::movement_name(worst) << ")";
  return w.str();
}

const MetricSummary& EvalReport::metric(const std::string& key) const {
  for (const auto& m : metrics)
    if (m.key == key) return m;
  throw Error("no metric '" + key + "' in the evaluation report");
}

namespace {

using Extras = std::vector<std::pair<std::string, double>>;
using EpisodeResult = std::pair<sim::Metrics, Extras>;

void validate(const EvalOptions& o) {
  if (o.run_dir.empty() == o.controller.empty())
    throw ConfigError("", "", "eval: give exactly one of --run RUN_DIR or --controller NAME");
  if (o.seeds < 1) throw ConfigError("", "", "--seeds: must be at least 1");
  if (o.episodes < 1) throw ConfigError("", "", "--episodes: must be at least 1");
  if (o.steps < 1) throw ConfigError("", "", "--steps: must be at least 1");
  if (o.min_crossed < 0) throw ConfigError("", "", "--min-crossed: must be at least 0");
  if (o.first_seed < 0 || o.first_seed > std::numeric_limits<std::int64_t>::max() - o.seeds)
    throw ConfigError("", "",
                      "--first-seed: " + std::to_string(o.first_seed) + " is outside [0, " +
                          std::to_string(std::numeric_limits<std::int64_t>::max() - o.seeds) +
                          "] (seeds run from --first-seed to --first-seed + --seeds - 1)");
  if (o.threads < 1 || o.threads > kMaxTorchThreads)
    throw ConfigError("", "",
                      "--threads: " + std::to_string(o.threads) + " is outside [1, " +
                          std::to_string(kMaxTorchThreads) + "]");
  if (!std::isfinite(o.warmup_s) || o.warmup_s < 0)
    throw ConfigError("", "", "--warmup-s: must be a finite number of seconds >= 0");
}

// What an evaluation runs: the config in test mode, the controller (one per intersection of a
// grid), the scenario's layout and demand, and the report's header.
struct Evaluation {
  const EvalOptions& o;
  TrainConfig cfg;
  std::string junction;  // SUMO's own junction control (`sumo:TYPE`)
  std::unique_ptr<control::Controller> controller;
  std::vector<std::unique_ptr<control::Controller>> node_controllers;  // a grid's, else empty
  std::unique_ptr<OracleFilter> oracle;  // shield.mode = oracle: runs the episodes instead
  int intersections = 1;
  std::shared_ptr<const sim::Layout> layout;
  std::shared_ptr<const sim::DemandProfile> profile;
  control::EpisodeOptions opt;
  double lanes = 0;  // controlled approach lanes, for the series' queue per lane
  EvalReport rep;

  explicit Evaluation(const EvalOptions& options) : o(options) {}
  std::unique_ptr<control::Controller> make_controller() const;
  EpisodeResult run_network(std::uint64_t world_seed);
  EpisodeResult run(std::int64_t s, std::int64_t e);
};

std::unique_ptr<control::Controller> Evaluation::make_controller() const {
  return !o.run_dir.empty()
             ? load_policy_controller(o.run_dir, cfg)
             : control::make_rule_controller(junction.empty() ? o.controller : "idm", cfg.control);
}

// The config, the controller and the report's header fields.
void load(Evaluation& ev) {
  const EvalOptions& o = ev.o;
  TrainConfig& cfg = ev.cfg;
  EvalReport& rep = ev.rep;
  if (!o.run_dir.empty()) {
    cfg = load_train_config(run_config_path(o.run_dir), o.overrides);
    rep.controller = cfg.algorithm + ":" + o.run_dir;
  } else {
    cfg = load_train_config(o.config_path, o.overrides);
    ev.junction = sumo::sumo_junction_of(o.controller);
    rep.controller = o.controller;
  }
  const bool oracle = cfg.env.shield.uses_oracle();
  if (oracle) {
    if (o.run_dir.empty())
      throw ConfigError("", "shield.mode", "'oracle' filters a trained policy: give --run");
    check_oracle_filter(cfg, o.backend);
    if (o.record_series)
      throw ConfigError("", "shield.mode", "'oracle' records no dynamic series (--series)");
  } else {
    ev.controller = ev.make_controller();
  }
  cfg.scenario.world.mode = sim::WorldMode::kTest;
  cfg.scenario.world.warmup_s = o.warmup_s;
  if (!o.demand.empty()) cfg.scenario.demand.profile = o.demand;
  cfg.scenario.validate();
  sim::check_warmup(cfg.scenario.world, o.steps, "--warmup-s", "--steps");
  if (oracle) {
    TrainConfig episodes = cfg;
    episodes.env.episode_steps = o.steps;
    ev.oracle = std::make_unique<OracleFilter>(episodes, load_policy_function(o.run_dir, cfg));
  }
  rep.demand = cfg.scenario.demand.profile;
  rep.layout = sim::to_string(cfg.scenario.layout.layout);
  rep.network =
      std::to_string(cfg.scenario.network.rows) + "x" + std::to_string(cfg.scenario.network.cols);
  rep.seeds = o.seeds;
  rep.steps = o.steps;
}

// A grid: one controller per intersection (a learned policy loaded once for each, parameters
// shared), every episode on a fresh network of the episode's seed.
void make_node_controllers(Evaluation& ev) {
  const auto& network = ev.cfg.scenario.network;
  ev.intersections = static_cast<int>(network.nodes());
  if (ev.intersections <= 1) return;
  const std::string grid = std::to_string(network.rows) + " x " + std::to_string(network.cols);
  if (ev.o.record_series)
    throw ConfigError("", "",
                      "the dynamic series records one intersection; a " + grid + " network has " +
                          std::to_string(ev.intersections));
  ev.node_controllers.push_back(std::move(ev.controller));
  for (int k = 1; k < ev.intersections; ++k) ev.node_controllers.push_back(ev.make_controller());
}

// The layout, the demand and its mean arrival rate (a grid: what enters on every boundary
// approach).
void prepare_scenario(Evaluation& ev) {
  const sim::ScenarioConfig& sc = ev.cfg.scenario;
  ev.layout = std::make_shared<const sim::Layout>(sc.layout);
  ev.profile =
      std::make_shared<const sim::DemandProfile>(sim::DemandProfile::from_config(sc.demand));
  ev.opt.decision_steps = ev.o.steps;
  const double episode_s = static_cast<double>(ev.o.steps) * sc.world.decision_interval_s;
  ev.rep.demand_vph = ev.profile->mean_total_vph(episode_s);
  if (ev.intersections > 1) {
    ev.rep.demand_vph = 0;
    for (const sim::GridNode& g : sim::grid_nodes(sc, *ev.profile, 0, 0))
      ev.rep.demand_vph += g.demand->mean_total_vph(episode_s);
  }
  ev.lanes = static_cast<double>(ev.layout->controlled_approach_links().size());
}

// The controllers' figures of one grid episode, summed or averaged over the intersections as
// the metric table says (sim/metric_table.h), in the order they first appear.
Extras network_controller_figures(
    const std::vector<std::unique_ptr<control::Controller>>& controllers, int intersections) {
  std::map<std::string, double> sums;
  Extras order;
  for (auto& c : controllers)
    for (const auto& [k, v] : c->episode_metrics()) {
      if (!sums.count(k)) order.push_back({k, 0.0});
      sums[k] += v;
    }
  for (auto& [k, v] : order) {
    v = sums[k];
    const sim::MetricInfo& info = sim::metric_info(k);
    if (info.over_intersections == sim::OverIntersections::kPooled)
      throw Error("metric '" + k + "' is the network's own, not a controller's");
    if (info.over_intersections == sim::OverIntersections::kMean)
      v /= static_cast<double>(intersections);
  }
  return order;
}

EpisodeResult Evaluation::run_network(std::uint64_t world_seed) {
  std::unique_ptr<sim::Grid> network;
  if (o.backend == sim::BackendKind::kSumo || !junction.empty())
    network = std::make_unique<sumo::SumoGrid>(cfg.scenario, world_seed, junction);
  else
    network = std::make_unique<sim::Network>(cfg.scenario, world_seed);
  std::vector<control::Controller*> borrowed;
  for (auto& c : node_controllers) borrowed.push_back(c.get());
  const sim::NetworkMetrics m =
      control::run_network_episode(*network, borrowed, cfg.control.human, opt).metrics;
  // The network's own keys, then the controllers' figures.
  auto items = m.items();
  Extras extras(items.begin() + static_cast<std::ptrdiff_t>(m.totals.items().size()), items.end());
  for (const auto& kv : network_controller_figures(node_controllers, intersections))
    extras.push_back(kv);
  return std::make_pair(m.totals, extras);
}

EpisodeResult Evaluation::run(std::int64_t s, std::int64_t e) {
  const auto seed = static_cast<std::uint64_t>(o.first_seed + s);
  const std::uint64_t world_seed = derive_seed(seed, static_cast<std::uint64_t>(e));
  if (intersections > 1) return run_network(world_seed);
  if (oracle) {
    OracleFilter::Episode episode = oracle->run(world_seed);
    return std::make_pair(episode.metrics, std::move(episode.figures));
  }
  std::unique_ptr<sim::Backend> backend;
  if (o.backend == sim::BackendKind::kBuiltin && junction.empty())
    backend = std::make_unique<sim::World>(cfg.scenario, layout, profile, world_seed);
  else
    backend = sumo::make_backend(sim::BackendKind::kSumo, cfg.scenario, world_seed, junction);
  sim::Backend& world = *backend;
  if (o.record_series) {
    rep.series.resize(static_cast<std::size_t>(o.steps));
    opt.on_step = [&](std::int64_t step) {
      SeriesPoint& p = rep.series[static_cast<std::size_t>(step - 1)];  // step counts from 1
      const sim::Metrics m = world.metrics();
      int queued = 0;
      for (const auto& v : world.vehicles()) queued += sim::is_queued(v) ? 1 : 0;
      double rate = 0;
      for (int mv = 0; mv < sim::kNumMovements; ++mv) rate += profile->rate_vph(mv, world.time_s());
      p.t_s = static_cast<double>(step) * cfg.scenario.world.decision_interval_s;
      p.demand_vph += rate;
      p.awt_s += m.awt_s;
      p.aql_veh += m.aql_veh;
      p.queue_veh += queued / lanes;
    };
  }
  controller->begin_episode();
  const sim::Metrics m = control::run_episode(world, *controller, cfg.control.human, opt).metrics;
  return std::make_pair(m, controller->episode_metrics());
}

// Every episode's metrics summed per seed, and the pooled counts.
struct Tally {
  std::vector<std::string> keys;
  std::vector<char> worst_case;                  // [metric]: OverEpisodes::kMax, kept as a max
  std::vector<std::vector<double>> sums;         // [seed][metric]
  std::vector<sim::MovementCounts> seed_counts;  // [seed]
  explicit Tally(std::int64_t seeds)
      : sums(static_cast<std::size_t>(seeds)), seed_counts(static_cast<std::size_t>(seeds)) {}
  void add(std::int64_t s, const EpisodeResult& r, EvalReport& rep);
};

void Tally::add(std::int64_t s, const EpisodeResult& r, EvalReport& rep) {
  const sim::Metrics& m = r.first;
  auto items = m.items();
  items.insert(items.end(), r.second.begin(), r.second.end());
  if (keys.empty())
    for (const auto& [k, v] : items) {
      keys.push_back(k);
      worst_case.push_back(sim::metric_info(k).over_episodes == sim::OverEpisodes::kMax);
    }
  auto& row = sums[static_cast<std::size_t>(s)];
  row.resize(items.size(), 0.0);
  for (std::size_t i = 0; i < items.size(); ++i)
    row[i] = worst_case[i] ? std::max(row[i], items[i].second) : row[i] + items[i].second;
  rep.collisions += m.collisions;
  rep.crossed += m.crossed;
  rep.collisions_controlled += m.collisions_controlled;
  rep.collisions_human += m.collisions_human;
  seed_counts[static_cast<std::size_t>(s)] += m.by_movement;
  rep.by_movement += m.by_movement;
  if (m.long_waits > 0) {
    ++rep.long_wait_episodes;
    rep.long_waits += m.long_waits;
  }
  rep.longest_wait_s = std::max(rep.longest_wait_s, m.longest_wait_s);
}

std::string status(const EvalReport& rep) {
  return "crossed " + std::to_string(rep.crossed) + ", collisions " +
         std::to_string(rep.collisions);
}

// The first `episodes` per seed.
void run_first_episodes(Evaluation& ev, Tally& tally) {
  const EvalOptions& o = ev.o;
  ProgressMeter progress("eval " + ev.rep.controller, o.seeds * o.episodes, o.progress);
  progress.update(0, "seed " + std::to_string(o.first_seed));
  for (std::int64_t s = 0; s < o.seeds; ++s)
    for (std::int64_t e = 0; e < o.episodes; ++e) {
      tally.add(s, ev.run(s, e), ev.rep);
      const std::int64_t done = s * o.episodes + e + 1;
      if (done < o.seeds * o.episodes) progress.update(done, status(ev.rep));  // finish() says it
    }
  progress.finish(std::to_string(o.seeds * o.episodes) + " episodes, " + status(ev.rep));
}

// Then one more episode per seed per round while the crossings are short of min_crossed; returns
// the episodes run per seed.
std::int64_t run_until_min_crossed(Evaluation& ev, Tally& tally) {
  const EvalOptions& o = ev.o;
  EvalReport& rep = ev.rep;
  std::int64_t episodes_run = o.episodes;
  if (rep.crossed >= o.min_crossed || episodes_run >= o.max_episodes) return episodes_run;
  // Rounds still needed at the first pass's crossings per round: the meter's estimate only.
  const double per_round = std::max(1.0, static_cast<double>(rep.crossed) / o.episodes);
  const auto rounds = std::min<std::int64_t>(
      o.max_episodes - episodes_run,
      static_cast<std::int64_t>(std::ceil((o.min_crossed - rep.crossed) / per_round)));
  const std::int64_t progress_total = std::max<std::int64_t>(1, rounds) * o.seeds;
  ProgressMeter progress(
      "eval " + rep.controller + " (until " + std::to_string(o.min_crossed) + " crossed)",
      progress_total, o.progress);
  std::int64_t done = 0;
  while (rep.crossed < o.min_crossed && episodes_run < o.max_episodes) {
    for (std::int64_t s = 0; s < o.seeds; ++s) {
      tally.add(s, ev.run(s, episodes_run), rep);
      // The estimate can fall short: stay below the total until the last round.
      progress.update(std::min(++done, progress_total - 1), status(rep));
    }
    ++episodes_run;
  }
  progress.finish(std::to_string(done) + " more episodes, " + status(rep));
  return episodes_run;
}

// Each seed's mean over its episodes (the ratios of pooled counts from its pooled counts, as the
// metric table says), then each metric's mean and interval over the seeds.
void summarize(Tally& tally, std::int64_t episodes_run, EvalReport& rep) {
  const std::vector<std::string>& keys = tally.keys;
  std::vector<const sim::MetricInfo*> infos;
  for (const std::string& k : keys) infos.push_back(&sim::metric_info(k));
  std::vector<std::vector<double>> per_seed;
  for (std::size_t s = 0; s < tally.sums.size(); ++s) {
    auto& row = tally.sums[s];
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (infos[i]->over_episodes == sim::OverEpisodes::kMean)
        row[i] /= static_cast<double>(episodes_run);
      else if (infos[i]->over_episodes == sim::OverEpisodes::kPooledRatio)
        row[i] = infos[i]->from_counts(tally.seed_counts[s]);
    }
    per_seed.push_back(row);
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    std::vector<double> xs;
    for (const auto& row : per_seed) xs.push_back(row[i]);
    if (infos[i]->over_episodes == sim::OverEpisodes::kMax) {
      rep.metrics.push_back(
          {keys[i], xs.empty() ? 0.0 : *std::max_element(xs.begin(), xs.end()), 0.0});
      continue;
    }
    const auto [mean, ci95] = mean_ci95(xs);
    rep.metrics.push_back({keys[i], mean, ci95});
  }
  const auto [lo, hi] = wilson95(rep.collisions, rep.crossed);
  rep.cr_wilson_lo_pct = 100.0 * lo;
  rep.cr_wilson_hi_pct = 100.0 * hi;
}

// The series' sums over every episode made means.
void average_series(EvalReport& rep, std::int64_t episodes) {
  const double n = static_cast<double>(episodes);
  for (auto& p : rep.series) {
    p.demand_vph /= n;
    p.awt_s /= n;
    p.aql_veh /= n;
    p.queue_veh /= n;
  }
}

void warn_long_waits(const EvalReport& rep, const std::vector<std::string>& overrides) {
  if (rep.long_wait_episodes == 0) return;
  // The overrides tell apart the cells of a `compare` (layout, IDM preset, rv_rate).
  std::string cell;
  for (const auto& set : overrides) cell += (cell.empty() ? " [" : ", ") + set;
  std::cerr << long_wait_warning(rep) << (cell.empty() ? "" : cell + "]") << "\n";
}

}  // namespace

EvalReport evaluate(const EvalOptions& o) {
  validate(o);
  set_torch_threads(static_cast<int>(o.threads));
  Evaluation ev(o);
  load(ev);
  make_node_controllers(ev);
  prepare_scenario(ev);
  Tally tally(o.seeds);
  const auto start = std::chrono::steady_clock::now();
  run_first_episodes(ev, tally);
  const std::int64_t episodes_run = run_until_min_crossed(ev, tally);
  EvalReport& rep = ev.rep;
  rep.episodes = episodes_run;
  if (o.record_series) average_series(rep, o.seeds * episodes_run);
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summarize(tally, episodes_run, rep);
  warn_long_waits(rep, o.overrides);
  return std::move(rep);
}

}  // namespace sacrwb::experiment
