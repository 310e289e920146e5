// Training of the learned ordering policy (algorithm ordering-policy, docs/ordering.md): rounds
// of labelled worlds, the first driven by the lookahead manager (behaviour cloning), the later
// ones by the policy while the manager's rollouts label its states (DAgger); after each round the
// network is fitted to every label so far. The checkpoint, written at the end of each round,
// holds the network, the labels and the counters, so a resumed run repeats the rounds after it
// bit for bit.
#include "ordering_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "checkpoint.h"
#include "ordering_policy.h"
#include "sacrwb/agents/archive_io.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/progress_meter.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/core/training_log.h"
#include "tables.h"
#include "trainer_common.h"

namespace sacrwb::experiment {
namespace {

using control::OrderingObservation;

// The stream of each episode's scenario draws (curriculum and layouts), apart from the world's.
constexpr std::uint64_t kScenarioDrawStream = 0x0de2ULL;
// World seeds of the labelled episodes: derive_seed(run seed, kWorldSeedBase + episode).
constexpr std::uint64_t kWorldSeedBase = 10000;
// Fit seeds: derive_seed(run seed, kFitSeedBase + round).
constexpr std::uint64_t kFitSeedBase = 20000;

OrderingPolicyShape shape_of(const OrderingPolicyConfig& c) {
  OrderingPolicyShape s;
  s.d_model = c.d_model;
  s.heads = c.heads;
  s.layers = c.layers;
  s.ffn = c.ffn;
  return s;
}

ImitationOptions fit_options(const TrainConfig& cfg, std::int64_t round) {
  const OrderingPolicyConfig& c = cfg.ordering_policy;
  ImitationOptions o;
  o.epochs = c.epochs;
  o.batch = c.batch;
  o.learning_rate = c.learning_rate;
  o.temperature_vs = c.temperature_vs;
  o.expected_regret = c.expected_regret;
  o.seed = derive_seed(static_cast<std::uint64_t>(cfg.train.seed),
                       kFitSeedBase + static_cast<std::uint64_t>(round));
  return o;
}

// One labelled episode's world: the scenario and control with this episode's draws applied.
struct EpisodeWorld {
  sim::ScenarioConfig scenario;
  control::ControlConfig control;
  std::uint64_t seed = 0;
};

EpisodeWorld episode_world(const TrainConfig& cfg, std::int64_t episode) {
  EpisodeWorld w{cfg.scenario, cfg.control,
                 derive_seed(static_cast<std::uint64_t>(cfg.train.seed),
                             kWorldSeedBase + static_cast<std::uint64_t>(episode))};
  Rng draw(w.seed, kScenarioDrawStream);
  auto pick = [&draw](const auto& items) {
    const auto k = static_cast<std::size_t>(draw.uniform() * static_cast<double>(items.size()));
    return items[std::min(k, items.size() - 1)];
  };
  // One draw per non-empty list, in this order.
  const CurriculumConfig::Lists c = cfg.curriculum.lists();
  if (!c.rv_rates.empty()) w.scenario.world.rv_rate = pick(c.rv_rates);
  if (!c.demands.empty()) w.scenario.demand.profile = pick(c.demands);
  if (!c.drivers.empty()) w.control.human.drivers = pick(c.drivers);
  const std::vector<std::string> layouts = split_list(cfg.ordering_policy.layouts);
  if (!layouts.empty())
    w.scenario.layout.layout =
        config::parse_enum("ordering_policy.layouts", pick(layouts), sim::kLaneLayouts);
  const std::vector<double> scales = cfg.ordering_policy.demand_scale_list();
  if (!scales.empty()) w.scenario.demand.scale = pick(scales);
  w.scenario.validate();
  return w;
}

// The labels in a checkpoint: every label's sizes and scalars, and their arrays end to end.
void write_labels(torch::serialize::OutputArchive& out, const std::vector<OrderingLabel>& labels) {
  using O = OrderingObservation;
  std::vector<std::int64_t> meta;  // per label: rows, candidates, chosen, scored, blended
  std::vector<float> vehicles, flags, rules;
  std::vector<double> scores;
  for (const OrderingLabel& l : labels) {
    const O& o = l.observation;
    meta.insert(meta.end(), {o.rows(), o.candidates, l.chosen, l.approach_scored ? 1 : 0,
                             l.approach_blended ? 1 : 0});
    vehicles.insert(vehicles.end(), o.vehicles.begin(), o.vehicles.end());
    flags.insert(flags.end(), o.flags.begin(), o.flags.end());
    rules.insert(rules.end(), o.rules.begin(), o.rules.end());
    scores.insert(scores.end(), l.scores.begin(), l.scores.end());
  }
  out.write("labels_layout",
            torch::tensor(std::vector<std::int64_t>{O::kNumFeatures, O::kNumFlags, O::kNumRules}));
  out.write("labels_meta", torch::tensor(meta, torch::kInt64));
  out.write("labels_vehicles", torch::tensor(vehicles, torch::kFloat32));
  out.write("labels_flags", torch::tensor(flags, torch::kFloat32));
  out.write("labels_rules", torch::tensor(rules, torch::kFloat32));
  out.write("labels_scores", torch::tensor(scores, torch::kFloat64));
}

// Throws Error naming the entry that does not hold what write_labels wrote.
std::vector<OrderingLabel> read_labels(torch::serialize::InputArchive& in) {
  using O = OrderingObservation;
  auto read = [&in](const char* key, torch::ScalarType type) {
    return agents::read_checked(in, key, type, {-1});
  };
  if (agents::read_int64s(in, "labels_layout", 3) !=
      std::vector<std::int64_t>{O::kNumFeatures, O::kNumFlags, O::kNumRules})
    throw Error("labels_layout: labels of another observation (control/ordering_observation.h)");
  const torch::Tensor meta = read("labels_meta", torch::kInt64);
  const torch::Tensor vehicles = read("labels_vehicles", torch::kFloat32);
  const torch::Tensor flags = read("labels_flags", torch::kFloat32);
  const torch::Tensor rules = read("labels_rules", torch::kFloat32);
  const torch::Tensor scores = read("labels_scores", torch::kFloat64);
  if (meta.numel() % 5 != 0) throw Error("labels_meta: not 5 values a label");
  const auto* m = meta.data_ptr<std::int64_t>();
  const auto* v = vehicles.data_ptr<float>();
  const auto* f = flags.data_ptr<float>();
  const auto* r = rules.data_ptr<float>();
  const auto* sc = scores.data_ptr<double>();
  std::int64_t nv = 0, nf = 0, nr = 0, ns = 0;
  std::vector<OrderingLabel> labels(static_cast<std::size_t>(meta.numel() / 5));
  for (std::size_t i = 0; i < labels.size(); ++i, m += 5) {
    const std::int64_t rows = m[0], candidates = m[1];
    if (rows < 0 || candidates < 1 || m[2] < 0 || m[2] >= candidates)
      throw Error("labels_meta: label " + std::to_string(i) + " is impossible");
    const std::int64_t take_v = rows * O::kNumFeatures, take_f = candidates * rows * O::kNumFlags,
                       take_r = candidates * O::kNumRules;
    if (nv + take_v > vehicles.numel() || nf + take_f > flags.numel() ||
        nr + take_r > rules.numel() || ns + candidates > scores.numel())
      throw Error("labels: the arrays end before label " + std::to_string(i));
    OrderingLabel& l = labels[i];
    O& o = l.observation;
    o.ids.resize(static_cast<std::size_t>(rows));
    for (std::int64_t k = 0; k < rows; ++k) o.ids[static_cast<std::size_t>(k)] = k;
    o.candidates = static_cast<int>(candidates);
    o.vehicles.assign(v + nv, v + nv + take_v);
    o.flags.assign(f + nf, f + nf + take_f);
    o.rules.assign(r + nr, r + nr + take_r);
    l.scores.assign(sc + ns, sc + ns + candidates);
    l.chosen = static_cast<int>(m[2]);
    l.approach_scored = m[3] != 0;
    l.approach_blended = m[4] != 0;
    nv += take_v;
    nf += take_f;
    nr += take_r;
    ns += candidates;
  }
  if (nv != vehicles.numel() || nf != flags.numel() || nr != rules.numel() || ns != scores.numel())
    throw Error("labels: the arrays hold more than the labels");
  return labels;
}

// One labelled episode's outcome.
struct LabelledEpisode {
  std::vector<OrderingLabel> labels;
  sim::Metrics metrics;
  double agreement = std::nan("");  // the driving policy's, on its own states
};

class OrderingRun {
 public:
  OrderingRun(const RunSetup& run, const TrainOptions& o)
      : run_(run),
        cfg_(run.cfg),
        quiet_(o.quiet),
        policy_(static_cast<std::uint64_t>(run.cfg.train.seed), shape_of(run.cfg.ordering_policy)) {
  }
  void restore();
  TrainSummary train();

 private:
  std::vector<LabelledEpisode> label_episodes(std::int64_t first, std::int64_t count, bool dagger);
  void save(double wall_s);
  double wall_now() const {
    return wall_before_ +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  const RunSetup& run_;
  const TrainConfig& cfg_;
  const bool quiet_;
  OrderingPolicy policy_;
  std::vector<OrderingLabel> labels_;  // every label so far
  std::int64_t episodes_ = 0, env_steps_ = 0, updates_ = 0;
  double wall_before_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void OrderingRun::restore() {
  const std::string path = run_.checkpoint.string();
  read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
    policy_ = OrderingPolicy::read(in, path);
    labels_ = read_labels(in);
    const RunCounters c = read_run_counters(in);
    episodes_ = c.episodes;
    env_steps_ = c.env_steps;
    updates_ = static_cast<std::int64_t>(c.credit);
    wall_before_ = c.wall_s;
  });
  if (!(policy_.shape() == shape_of(cfg_.ordering_policy)))
    throw InputError(path + ": its network is not the shape of the run's [ordering_policy]");
  truncate_training_log(run_.metrics.string(), episodes_);
}

void OrderingRun::save(double wall_s) {
  torch::serialize::OutputArchive out;
  policy_.write(out);
  write_labels(out, labels_);
  // The fit's gradient steps so far ride in the counters' credit slot, which this run has no
  // other use for.
  write_run_counters(out, {episodes_, env_steps_, static_cast<double>(updates_), wall_s});
  save_archive_atomically(out, run_.checkpoint.string());
}

// Episodes first .. first + count - 1, `threads` at once, each on its own copy of the policy.
std::vector<LabelledEpisode> OrderingRun::label_episodes(std::int64_t first, std::int64_t count,
                                                         bool dagger) {
  std::vector<LabelledEpisode> out(static_cast<std::size_t>(count));
  std::vector<OrderingPolicy> drivers;
  if (dagger)
    for (std::int64_t k = 0; k < count; ++k) drivers.push_back(policy_.clone());
  auto label = [&](std::int64_t k) {
    const EpisodeWorld w = episode_world(cfg_, first + k);
    LabelledEpisode& e = out[static_cast<std::size_t>(k)];
    OrderingPolicy* driver = dagger ? &drivers[static_cast<std::size_t>(k)] : nullptr;
    e.labels =
        collect_ordering_labels(w.scenario, w.control, w.seed,
                                static_cast<int>(cfg_.ordering_policy.steps), driver, &e.metrics);
    if (driver) e.agreement = driver->agreement(e.labels);
  };
  parallel_for(static_cast<std::size_t>(count), static_cast<std::size_t>(count),
               [&](std::size_t k) { label(static_cast<std::int64_t>(k)); });
  return out;
}

EpisodeRecord episode_record(const LabelledEpisode& e, std::int64_t episode, std::int64_t env_steps,
                             double wall_s, double episode_wall_s, std::int64_t steps) {
  EpisodeRecord rec;
  rec.episode = episode;
  rec.env_steps = env_steps;
  rec.wall_s = wall_s;
  const sim::Metrics& m = e.metrics;
  rec.collision_rate_pct = m.collision_rate_pct;
  rec.awt_s = m.awt_s;
  rec.delay_s = m.delay_s;
  rec.aql_veh = m.aql_veh;
  rec.steps_per_s = static_cast<double>(steps) / std::max(1e-9, episode_wall_s);
  rec.transitions = static_cast<std::int64_t>(e.labels.size());
  rec.crossed = m.crossed;
  rec.collisions = m.collisions;
  rec.near_misses = m.pet_events;
  if (!std::isnan(e.agreement)) rec.agreement = e.agreement;
  return rec;
}

TrainSummary OrderingRun::train() {
  const OrderingPolicyConfig& c = cfg_.ordering_policy;
  const std::int64_t total = cfg_.train.episodes;
  if (episodes_ > total)
    throw ConfigError("", "train.episodes",
                      std::to_string(total) + " is fewer than the " + std::to_string(episodes_) +
                          " episodes the run has done");
  TrainingLogWriter log(run_.metrics.string());
  ProgressMeter progress("train ordering-policy", total, !quiet_);
  while (episodes_ < total) {
    // train.episodes is whole rounds (validate_ordering_policy): every run ends on a fit, and a
    // longer run continues from it as if it had never stopped.
    const std::int64_t round = episodes_ / c.worlds_per_round;
    const std::int64_t round_end = (round + 1) * c.worlds_per_round;
    const std::int64_t count = std::min(c.threads, round_end - episodes_);
    const double started = wall_now();
    std::vector<LabelledEpisode> batch = label_episodes(episodes_, count, round > 0);
    const double took = (wall_now() - started) / static_cast<double>(count);
    for (LabelledEpisode& e : batch) {
      ++episodes_;
      env_steps_ += c.steps;
      EpisodeRecord rec = episode_record(e, episodes_, env_steps_, wall_now(), took, c.steps);
      labels_.insert(labels_.end(), std::make_move_iterator(e.labels.begin()),
                     std::make_move_iterator(e.labels.end()));
      e.labels.clear();
      if (episodes_ == round_end) {
        // The round's fit on every label so far; its loss and steps go on the round's last row.
        const ImitationOptions fit = fit_options(cfg_, round);
        rec.actor_loss = policy_.imitate(labels_, fit);
        const auto batches =
            static_cast<std::int64_t>((labels_.size() + static_cast<std::size_t>(fit.batch) - 1) /
                                      static_cast<std::size_t>(fit.batch));
        rec.updates = batches * fit.epochs;
        updates_ += rec.updates;
        rec.wall_s = wall_now();
      }
      log.write(rec);
      progress.update(episodes_, "delay " + std::to_string(rec.delay_s).substr(0, 5) +
                                     "s  labels " + std::to_string(labels_.size()));
    }
    // Mid-round the policy is still the round's driver, which a resumed run drives on with.
    if (episodes_ == round_end || episodes_ % cfg_.train.checkpoint_every == 0) save(wall_now());
  }
  progress.finish(std::to_string(labels_.size()) + " labels, " + std::to_string(updates_) +
                  " gradient steps");
  return {total, env_steps_, updates_, wall_now()};
}

}  // namespace

TrainSummary train_ordering_policy(RunSetup& run, const TrainOptions& options) {
  if (options.backend != sim::BackendKind::kBuiltin)
    throw ConfigError("", "--backend",
                      "the ordering policy trains on the built-in simulator (the lookahead "
                      "manager's model); evaluate it in SUMO with `eval --run --backend sumo`");
  if (run.cfg.scenario.network.nodes() > 1)
    throw ConfigError("", "network.rows",
                      "algorithm = \"ordering-policy\" trains at one intersection; evaluate the "
                      "trained policy on a grid with `eval --run`");
  OrderingRun r(run, options);
  if (run.restore) r.restore();
  return r.train();
}

std::unique_ptr<control::Controller> load_ordering_controller(const std::string& run_dir,
                                                              const TrainConfig& cfg) {
  const std::string path = (std::filesystem::path(run_dir) / "checkpoint.pt").string();
  auto policy = std::make_shared<OrderingPolicy>(OrderingPolicy::load(path));
  return std::make_unique<OrderingPolicyController>(std::move(policy), cfg.control);
}

OrderingRunState read_ordering_run(const std::string& run_dir) {
  const std::string path = (std::filesystem::path(run_dir) / "checkpoint.pt").string();
  return read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
    OrderingPolicy policy = OrderingPolicy::read(in, path);
    return OrderingRunState{std::move(policy), read_labels(in)};
  });
}

void export_ordering_policy(const std::string& run_dir, const TrainConfig&,
                            const std::string& path) {
  OrderingPolicy::load((std::filesystem::path(run_dir) / "checkpoint.pt").string()).save(path);
}

void validate_ordering_policy(const TrainConfig& cfg) {
  if (cfg.env.shield.active())
    throw ConfigError("", "shield.mode",
                      "'" + std::string(env::to_string(cfg.env.shield.mode)) +
                          "': the ordering policy drives behind the lookahead manager's safety "
                          "layer; use off");
  const OrderingPolicyConfig& c = cfg.ordering_policy;
  if (cfg.train.episodes % c.worlds_per_round != 0)
    throw ConfigError("", "train.episodes",
                      std::to_string(cfg.train.episodes) +
                          " is not whole rounds of "
                          "ordering_policy.worlds_per_round = " +
                          std::to_string(c.worlds_per_round));
}

}  // namespace sacrwb::experiment
