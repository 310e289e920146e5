// Training of the Wang et al. (2025) baseline: every controlled vehicle chooses go / stop with
// a shared double DQN; "go" becomes a soft stop when the rule-based conflict check fires, and
// simultaneous conflicting "go"s are arbitrated by priority (include/sacrwb/env/wang.h). Reward per
// agent and step: the ego waiting-time term (+ for go, - for stop), the improvement of the
// mean waiting time over all directions, and -1 when the conflict rule fired.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "checkpoint.h"
#include "sacrwb/agents/archive_io.h"
#include "sacrwb/agents/dqn.h"
#include "sacrwb/control/human.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/progress_meter.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/env/wang.h"
#include "sacrwb/sim/world.h"
#include "trainer_common.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;
namespace {

constexpr double kEgoWaitScale_s = 30.0;  // ego term saturates after 30 s of waiting
constexpr double kEgoTermFloor = 0.1;     // a vehicle that has not waited still counts a little

double mean_wait(const env::TrafficSummary& s) {
  return std::accumulate(s.mean_wait_s.begin(), s.mean_wait_s.end(), 0.0) /
         static_cast<double>(s.mean_wait_s.size());
}

// One episode's sums.
struct EpisodeTally {
  double reward_sum = 0, loss_sum = 0;
  std::int64_t transitions = 0, outcomes = 0, conflicts = 0, updates = 0;
};

// The DQN and the run's counters, restored from the checkpoint when resuming.
struct WangRun {
  const TrainConfig& cfg;
  const std::string ckpt_path;
  TrainingEnv training;
  const int dim;
  agents::Dqn dqn;
  std::int64_t first_episode = 0, env_steps = 0;
  double credit = 0.0, wall_before = 0.0;

  WangRun(const RunSetup& run, const TrainOptions& o)
      : cfg(run.cfg),
        ckpt_path(run.checkpoint.string()),
        training(run.cfg, o.backend),
        dim(training.obs_dim),
        dqn(dim, 2, run.cfg.dqn, static_cast<std::uint64_t>(run.cfg.train.seed)) {}
  void restore(const RunSetup& run);
  void decision_step(EpisodeTally& tally);
  void update(EpisodeTally& tally, std::int64_t ep);
  void save(std::int64_t episodes, double wall_s);
};

void WangRun::restore(const RunSetup& run) {
  read_checkpoint(ckpt_path, [&](torch::serialize::InputArchive& in) {
    torch::serialize::InputArchive dqn_in;
    if (!in.try_read("dqn", dqn_in)) throw InputError(ckpt_path + ": not a wang checkpoint");
    dqn.load(dqn_in);
    const RunCounters c = read_run_counters(in);
    first_episode = c.episodes;
    env_steps = c.env_steps;
    credit = c.credit;
    wall_before = c.wall_s;
  });
  truncate_training_log(run.metrics.string(), first_episode);
}

// Every agent chooses go / stop, the rule arbitrates, the world steps, and each agent's
// transition goes to the replay with its reward.
void WangRun::decision_step(EpisodeTally& tally) {
  env::Environment& env = training.env;
  const double acc_max = cfg.env.reward.acc_max_mps2;
  const int n = env.num_agents();
  const double eps = dqn.epsilon_at(env_steps);
  const std::vector<int> choice = dqn.act(env.observations().data(), n, eps);
  std::vector<sim::MovementId> movements(n);
  std::vector<double> ego_wait(n);
  const auto& vs = env.backend().vehicles();
  for (int k = 0; k < n; ++k) {
    const sim::ObservedVehicle& v = vs[env.backend().index_of(env.agent_ids()[k])];
    movements[k] = v.movement;
    ego_wait[k] = v.waiting_s;
  }
  const double w_before = mean_wait(env.summary());
  const env::WangDecision dec =
      env::wang_decide(env.backend().layout(), env.summary(), movements, choice, acc_max);
  const std::vector<float> recorded(choice.begin(), choice.end());
  const env::StepResult& r = env.step_commands(dec.commands, recorded);
  ++env_steps;
  const double improvement = std::clamp(w_before - mean_wait(env.summary()), -1.0, 1.0);
  const float* next_obs = env.observations().data();
  for (const env::Transition& t : r.transitions) {
    const int k = t.obs_row;
    const double ego =
        std::clamp(ego_wait[k] / kEgoWaitScale_s, kEgoTermFloor, 1.0) * (dec.went[k] ? 1 : -1);
    const double reward = ego + improvement - (dec.rule_fired[k] ? 1.0 : 0.0);
    dqn.replay().add(r.prev_obs.data() + k * dim, t.action, static_cast<float>(reward),
                     t.next_row >= 0 ? next_obs + t.next_row * dim : nullptr, t.terminated);
    tally.reward_sum += reward;
    ++tally.transitions;
  }
  for (const env::Outcome& out : r.outcomes) {
    ++tally.outcomes;
    tally.conflicts += out.collision ? 1 : 0;
  }
}

// After the warm-up: the DQN updates at its configured rate.
void WangRun::update(EpisodeTally& tally, std::int64_t ep) {
  if (env_steps <= cfg.dqn.warmup_steps) return;
  credit += cfg.dqn.updates_per_step;
  while (credit >= 1.0) {
    credit -= 1.0;
    if (dqn.replay().size() < cfg.dqn.batch) continue;
    const double l = dqn.update_from_replay();
    if (!std::isfinite(l))
      throw Error("training diverged in episode " + std::to_string(ep + 1) +
                  "; the last good checkpoint is " + ckpt_path);
    tally.loss_sum += l;
    ++tally.updates;
  }
}

void WangRun::save(std::int64_t episodes, double wall_s) {
  torch::serialize::OutputArchive out, dqn_out;
  dqn.save(dqn_out, cfg.train.save_replay);
  out.write("dqn", dqn_out);
  write_run_counters(out, {episodes, env_steps, credit, wall_s});
  save_archive_atomically(out, ckpt_path);
}

// The SAC columns that mean something here: critic_loss is the TD loss and alpha the
// exploration rate; the reward parts, actor, risk, entropy and shield columns stay empty.
EpisodeRecord episode_record(const WangRun& w, const EpisodeTally& tally, std::int64_t ep,
                             const sim::Metrics& m, double wall, double ep_start,
                             std::int64_t ep_steps0) {
  EpisodeRecord rec;
  rec.episode = ep + 1;
  rec.env_steps = w.env_steps;
  rec.wall_s = wall;
  rec.reward_total =
      tally.reward_sum / static_cast<double>(std::max<std::int64_t>(1, tally.transitions));
  rec.conflict_rate = tally.outcomes ? static_cast<double>(tally.conflicts) / tally.outcomes : 0.0;
  rec.collision_rate_pct = m.collision_rate_pct;
  rec.awt_s = m.awt_s;
  rec.delay_s = m.delay_s;
  rec.aql_veh = m.aql_veh;
  if (tally.updates) rec.critic_loss = tally.loss_sum / static_cast<double>(tally.updates);
  rec.alpha = w.dqn.epsilon_at(w.env_steps);
  rec.steps_per_s = (w.env_steps - ep_steps0) / std::max(1e-9, wall - ep_start);
  rec.transitions = tally.transitions;
  rec.updates = tally.updates;
  rec.crossed = m.crossed;
  rec.collisions = m.collisions;
  rec.near_misses = m.pet_events;
  return rec;
}

}  // namespace

TrainSummary train_wang(const RunSetup& run, const TrainOptions& o) {
  const TrainConfig& cfg = run.cfg;
  const std::uint64_t seed = static_cast<std::uint64_t>(cfg.train.seed);
  WangRun w(run, o);
  if (run.restore) w.restore(run);
  TrainingLogWriter log(run.metrics.string());
  env::Environment& env = w.training.env;

  ProgressMeter progress("train wang", cfg.train.episodes, !o.quiet);
  const auto start = std::chrono::steady_clock::now();
  auto wall_now = [&] {
    return w.wall_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  for (std::int64_t ep = w.first_episode; ep < cfg.train.episodes; ++ep) {
    const double ep_start = wall_now();
    const std::int64_t ep_steps0 = w.env_steps;
    w.training.reset(derive_seed(seed, 10000 + static_cast<std::uint64_t>(ep)));
    EpisodeTally tally;
    while (!env.done()) {
      w.decision_step(tally);
      w.update(tally, ep);
    }
    if (!w.dqn.parameters_finite())
      throw Error("training diverged in episode " + std::to_string(ep + 1) +
                  " (non-finite parameters); the last good checkpoint is " + w.ckpt_path);
    const sim::Metrics m = env.backend().metrics();
    const double wall = wall_now();
    const EpisodeRecord rec = episode_record(w, tally, ep, m, wall, ep_start, ep_steps0);
    log.write(rec);
    if ((ep + 1) % cfg.train.checkpoint_every == 0 || ep + 1 == cfg.train.episodes)
      w.save(ep + 1, wall);
    progress.update(ep + 1, "conflict " + std::to_string(rec.conflict_rate).substr(0, 5) +
                                "  AWT " + std::to_string(m.awt_s).substr(0, 5) + "s  eps " +
                                std::to_string(w.dqn.epsilon_at(w.env_steps)).substr(0, 4));
  }
  progress.finish(std::to_string(w.env_steps) + " env steps, " + std::to_string(w.dqn.updates()) +
                  " updates");
  return {cfg.train.episodes, w.env_steps, w.dqn.updates(), wall_now()};
}

}  // namespace sacrwb::experiment
