// The training loop (paper Algorithm 1 with DESIGN.md section 8's corrections), without the
// risk predictor: batch all agents' observations -> actor -> actions; step the world; store
// one transition per agent (bootstrapping at truncation); update SAC at the configured ratio.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "checkpoint.h"
#include "process_group.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/rng_state.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/control/human.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/progress.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/env/outcome_credit.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/backends.h"
#include "shielding.h"
#include "trainer_common.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;
namespace {

const std::vector<std::string> kMetricColumnList = {
    "episode",     "env_steps",   "wall_s",        "reward_total",       "reward_eff",
    "reward_risk", "reward_safe", "conflict_rate", "collision_rate_pct", "awt_s",
    "delay_s",     "aql_veh",     "critic_loss",   "actor_loss",         "alpha",
    "risk_loss",   "risk_acc",    "steps_per_s",   "transitions",        "updates",
    "crossed",     "collisions",  "entropy",       "shield_rate"};

struct EpisodeStats {
  double reward_total = 0, reward_eff = 0, reward_safe = 0;
  std::int64_t transitions = 0, outcomes = 0, conflicts = 0;
  double critic = 0, actor = 0, alpha = 0, entropy = 0;
  std::int64_t updates = 0;
  double reward_risk = 0, risk_loss = 0;
  std::int64_t risk_batches = 0;
};

}  // namespace

const std::vector<std::string>& metric_columns() { return kMetricColumnList; }

TrainingEnv::TrainingEnv(const TrainConfig& cfg, const std::string& backend)
    : layout(std::make_shared<const sim::Layout>(cfg.scenario.layout)),
      profile(std::make_shared<const sim::DemandProfile>(
          sim::DemandProfile::from_config(cfg.scenario.demand))),
      human(cfg.control.human),
      env(cfg.env,
          [scenario = cfg.scenario, l = layout, p = profile,
           backend](std::uint64_t s) -> std::unique_ptr<sim::Backend> {
            if (backend == "sumo") return sumo::make_backend("sumo", scenario, s);
            return std::make_unique<sim::World>(scenario, l, p, s);
          }),
      obs_dim(env::kBaseObsDim + (cfg.env.obs.movement_onehot ? 2 : 0)) {
  if (cfg.scenario.world.rv_rate < 1.0) env.set_background(&human);
}

void write_text_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error(tmp.string() + ": cannot write");
    out << text;
  }
  fs::rename(tmp, path);
}

// Keeps the header and the rows of the first `episodes` episodes (a resumed run rewrites later
// rows, which the crash or stop may have left behind).
void truncate_metrics(const fs::path& path, std::int64_t episodes) {
  std::ifstream in(path);
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      kept += line + "\n";
      header = false;
      continue;
    }
    const long long ep = std::atoll(line.c_str());
    if (ep <= episodes) kept += line + "\n";  // rows are numbered from 1
  }
  in.close();
  write_text_atomically(path, kept);
}

namespace {

// Checkpoint of a rank: rank 0's is the run's checkpoint.pt (what eval loads); every other
// rank keeps its own replay and random state next to it, for --resume.
fs::path rank_checkpoint(const fs::path& dir, int rank) {
  return rank == 0 ? dir / kCheckpointFile
                   : dir / ("checkpoint.rank" + std::to_string(rank) + ".pt");
}

constexpr const char* kRankFailed = "rank 0 failed: ";

std::string fmt(double v, int prec = 3) {
  std::ostringstream os;
  os.precision(prec);
  os << std::fixed << v;
  return os.str();
}

}  // namespace

TrainSummary train(const TrainOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("", "", "--out: a run directory is required");
  if (o.backend != "builtin" && o.backend != "sumo")
    throw ConfigError("", "",
                      "--backend: '" + o.backend + "' is not allowed; allowed: builtin, sumo");
  const fs::path dir(o.out_dir);
  // Data-parallel: every rank joins the process group first; rank 0 alone checks and writes
  // the run directory and hands its final config to the others through the store.
  std::unique_ptr<ProcessGroup> group;
  if (o.dist.enabled) group = std::make_unique<ProcessGroup>(o.dist);
  const int rank = group ? group->rank() : 0, world = group ? group->world_size() : 1;
  const bool lead = rank == 0;
  const fs::path ckpt_path = rank_checkpoint(dir, rank);
  const fs::path metrics_path = dir / kMetricsFile;
  TrainConfig cfg;
  if (lead) {
    try {
      if (o.resume) {
        if (!fs::exists(dir / kConfigFile))
          throw Error((dir / kConfigFile).string() + ": no run to resume");
        cfg = load_train_config((dir / kConfigFile).string(), o.overrides);
        if (!fs::exists(ckpt_path))
          throw Error(ckpt_path.string() + ": no checkpoint to resume from");
      } else {
        cfg = load_train_config(o.config_path, o.overrides);
        if (o.seed) cfg.train.seed = *o.seed;
        if (fs::exists(ckpt_path) || fs::exists(metrics_path))
          throw Error(dir.string() + " already holds a run; use --resume or another --out");
        fs::create_directories(dir);
        write_text_atomically(dir / kConfigFile, config::to_toml(config::visitor_of(cfg)));
      }
    } catch (const std::exception& e) {
      if (group) group->share_text("config", kRankFailed + std::string(e.what()));
      throw;
    }
    if (group) group->share_text("config", config::to_toml(config::visitor_of(cfg)));
  } else {
    const std::string text = group->share_text("config", "");
    if (text.rfind(kRankFailed, 0) == 0)
      throw Error("distributed training, rank " + std::to_string(rank) + ": " + text);
    const auto visit = config::visitor_of(cfg);
    config::load_toml_string(text, "rank 0's config", visit);
    cfg.validate();
    if (o.resume && !fs::exists(ckpt_path))
      throw Error(ckpt_path.string() + ": no checkpoint of rank " + std::to_string(rank) +
                  " to resume from");
  }
  if (o.threads) cfg.train.threads = *o.threads;
  cfg.scenario.world.mode = "training";  // paper section IV: a stop in the box is a conflict
  set_torch_threads(static_cast<int>(cfg.train.threads));
  check_blas();
  if (cfg.algorithm == "wang") {
    if (group)
      throw Error("distributed training supports algorithm = \"sac\"; run wang in one process");
    return train_wang(cfg, o);
  }

  // Rank 0 draws exactly what a plain run draws; the other ranks see other worlds and noise.
  const std::uint64_t seed = lead ? static_cast<std::uint64_t>(cfg.train.seed)
                                  : derive_seed(static_cast<std::uint64_t>(cfg.train.seed),
                                                1000 + static_cast<std::uint64_t>(rank));
  TrainingEnv training(cfg, o.backend);
  env::Environment& env = training.env;
  const int dim = training.obs_dim;
  agents::Sac sac(dim, cfg.sac, seed);
  Rng explore(seed, 3);  // warm-up actions
  const agents::RiskConfig risk_cfg = cfg.risk_for_variant();
  std::unique_ptr<agents::RiskPredictor> risk;
  if (cfg.uses_risk()) risk = std::make_unique<agents::RiskPredictor>(risk_cfg, dim, seed);
  // Issue 9 (off by default = the paper): the shield between policy and vehicles, and the
  // outcome credit that holds terminal transitions until the box shows what they led to.
  DecisionShield shield(cfg.env.shield, cfg.env.reward.acc_max_mps2,
                        risk
                            ? RiskModel([&risk](const float* x, const bool* valid, std::int64_t n) {
                                return risk->predict(x, valid, n);
                              })
                            : RiskModel());
  const agents::TrajectoryLog no_history(risk_cfg.history, dim);
  bool risk_trained = false;  // the risk rule waits for the predictor's first training round
  env::OutcomeCredit outcome_credit(cfg.env.reward.outcome_penalty);
  auto add_held = [&](const env::HeldTransition& h) {
    sac.replay().add(h.obs.data(), h.action, static_cast<float>(h.reward), nullptr, true);
  };
  // Collective decisions: every rank takes part in the same reductions (a null group: local).
  auto everywhere = [&](bool flag) { return group ? group->all(flag) : flag; };
  env::RewardConfig reward_cfg = cfg.env.reward;
  if (!risk) reward_cfg.lambda_risk = 0.0;
  const std::int64_t hist = risk_cfg.history;
  std::vector<float> windows, risk_p;
  std::vector<char> valid;
  std::int64_t first_episode = 0, env_steps = 0;
  double credit = 0.0, wall_before = 0.0;

  if (o.resume) {
    torch::serialize::InputArchive in;
    load_archive(in, ckpt_path.string());
    torch::serialize::InputArchive sac_in;
    in.read("sac", sac_in);
    sac.load(sac_in);
    if (risk) {
      torch::serialize::InputArchive risk_in;
      if (!in.try_read("risk", risk_in))
        throw Error(ckpt_path.string() + ": checkpoint has no risk predictor, but variant is " +
                    cfg.variant);
      risk->load(risk_in);
    }
    torch::Tensor counters, state, rng;
    in.read("counters", counters);
    in.read("state", state);
    in.read("explore_rng", rng);
    first_episode = counters.data_ptr<std::int64_t>()[0];
    env_steps = counters.data_ptr<std::int64_t>()[1];
    credit = state.data_ptr<double>()[0];
    wall_before = state.data_ptr<double>()[1];
    explore = agents::rng_from_tensor(rng);
    risk_trained = risk && risk->replay().ready();
    torch::Tensor ranks;
    const std::int64_t saved_world =
        in.try_read("ranks", ranks) ? ranks.data_ptr<std::int64_t>()[1] : 1;
    if (saved_world != world)
      throw Error(ckpt_path.string() + ": the run was trained with " + std::to_string(saved_world) +
                  " rank(s); resume it with the same world size, not " + std::to_string(world));
    if (lead) truncate_metrics(metrics_path, first_episode);
  }
  if (group) {
    // Every rank must resume from the same episode, then starts from rank 0's networks.
    std::vector<double> episode{static_cast<double>(first_episode)};
    group->sum(episode);
    if (episode[0] != static_cast<double>(first_episode * world))
      throw Error("distributed resume: the ranks' checkpoints are from different episodes; " +
                  ckpt_path.string() + " is at episode " + std::to_string(first_episode));
    sac.set_collective(group.get());
    sac.broadcast_parameters();
    if (risk) {
      risk->set_collective(group.get());
      risk->broadcast_parameters();
    }
  }

  std::unique_ptr<CsvWriter> metrics_file;
  if (lead) {
    const bool new_file = !fs::exists(metrics_path);
    metrics_file = std::make_unique<CsvWriter>(metrics_path.string(), /*append=*/!new_file);
    if (new_file) metrics_file->header(metric_columns());
  }

  auto save_checkpoint = [&](std::int64_t episodes_done, double wall) {
    torch::serialize::OutputArchive out, sac_out;
    sac.save(sac_out, cfg.train.save_replay);
    out.write("format", torch::tensor({kCheckpointVersion}, torch::kInt64));
    out.write("sac", sac_out);
    if (risk) {
      torch::serialize::OutputArchive risk_out;
      risk->save(risk_out, cfg.train.save_replay);
      out.write("risk", risk_out);
    }
    out.write("counters", torch::tensor({episodes_done, env_steps}, torch::kInt64));
    out.write("state", torch::tensor({credit, wall}, torch::kFloat64));
    out.write("explore_rng", agents::rng_to_tensor(explore));
    out.write("ranks",
              torch::tensor({static_cast<std::int64_t>(rank), static_cast<std::int64_t>(world)},
                            torch::kInt64));
    save_archive_atomically(out, ckpt_path.string());
  };

  const std::int64_t episodes = cfg.train.episodes;
  Progress progress("train", episodes, !o.quiet && lead);
  const auto start = std::chrono::steady_clock::now();
  auto wall_now = [&] {
    return wall_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::vector<float> actions;
  for (std::int64_t ep = first_episode; ep < episodes; ++ep) {
    const double ep_start = wall_now();
    const std::int64_t ep_steps0 = env_steps;
    env.reset(derive_seed(seed, 10000 + static_cast<std::uint64_t>(ep)));
    shield.reset_counts();
    EpisodeStats st;
    while (!env.done()) {
      const int n = env.num_agents();
      if (env_steps < cfg.sac.warmup_steps) {
        actions.resize(n);
        for (auto& a : actions) a = static_cast<float>(explore.uniform(-1.0, 1.0));
      } else {
        actions = sac.act(env.observations().data(), n, false);
      }
      const env::StepResult* step = nullptr;
      if (shield.active()) {
        shield.set_risk_ready(risk_trained);
        shield.apply(env.backend(), env.agent_ids(), env.observations().data(), actions,
                     risk ? risk->log() : no_history, cfg.scenario.world.decision_interval_s);
        step = &env.step_commands(shield.commands(), shield.recorded());
      } else {
        step = &env.step(actions);
      }
      const env::StepResult& r = *step;
      ++env_steps;
      const float* next_obs = env.observations().data();
      if (risk) {
        // Each agent's history now ends with (s_t, a_t); one batched pass gives r_risk = -P.
        const std::size_t nt = r.transitions.size();
        windows.resize(nt * hist * risk->dim());
        valid.resize(nt * hist);
        for (std::size_t k = 0; k < nt; ++k) {
          const env::Transition& t = r.transitions[k];
          risk->log().append(t.id, r.prev_obs.data() + t.obs_row * dim, t.action);
          risk->log().window(t.id, windows.data() + k * hist * risk->dim(),
                             reinterpret_cast<bool*>(valid.data()) + k * hist);
        }
        risk_p = risk->predict(windows.data(), reinterpret_cast<const bool*>(valid.data()),
                               static_cast<std::int64_t>(nt));
      }
      for (std::size_t k = 0; k < r.transitions.size(); ++k) {
        env::Transition t = r.transitions[k];
        if (risk) t.parts.risk = -risk_p[k];
        const double reward = t.parts.total(reward_cfg);
        const float* obs = r.prev_obs.data() + t.obs_row * dim;
        if (outcome_credit.active() && t.terminated)
          outcome_credit.hold(
              {t.id, std::vector<float>(obs, obs + dim), {}, t.action, reward, true, false});
        else
          sac.replay().add(obs, t.action, static_cast<float>(reward),
                           t.next_row >= 0 ? next_obs + t.next_row * dim : nullptr, t.terminated);
        st.reward_total += reward;
        st.reward_eff += t.parts.eff;
        st.reward_safe += t.parts.safe;
        st.reward_risk += t.parts.risk;
        ++st.transitions;
      }
      if (outcome_credit.active())
        for (const env::HeldTransition& h : outcome_credit.resolve(r.outcomes)) add_held(h);
      for (const env::Outcome& out : r.outcomes) {
        ++st.outcomes;
        st.conflicts += out.collision ? 1 : 0;
        if (risk)
          risk->log().finish(out.id, out.collision, risk_cfg.windows == "all",
                             risk_cfg.braking_augmentation, risk->replay(), risk->rng());
      }
      if (risk && env_steps % risk_cfg.train_every == 0 && everywhere(risk->replay().ready())) {
        const agents::RiskTrainStats rs = risk->train_round();
        risk_trained = true;
        if (!std::isfinite(rs.loss))
          throw Error("risk predictor diverged in episode " + std::to_string(ep + 1) +
                      "; the last good checkpoint is " + ckpt_path.string());
        st.risk_loss += rs.loss * rs.batches;
        st.risk_batches += rs.batches;
      }
      if (env_steps <= cfg.sac.warmup_steps) continue;
      credit += cfg.sac.updates_per_step;
      const bool replay_ready = credit < 1.0 || everywhere(sac.replay().size() >= cfg.sac.batch);
      while (credit >= 1.0) {
        credit -= 1.0;
        if (!replay_ready) continue;
        const agents::SacLosses l = sac.update_from_replay();
        if (!std::isfinite(l.critic) || !std::isfinite(l.actor) || !std::isfinite(l.alpha))
          throw Error("training diverged in episode " + std::to_string(ep + 1) + " (critic loss " +
                      std::to_string(l.critic) + ", actor loss " + std::to_string(l.actor) +
                      "); the last good checkpoint is " + ckpt_path.string());
        st.critic += l.critic;
        st.actor += l.actor;
        st.alpha += l.alpha;
        st.entropy += l.entropy;
        ++st.updates;
      }
    }
    for (const env::HeldTransition& h : outcome_credit.release_all())
      add_held(h);  // outcome unknown
    double risk_acc = -1.0;
    if (risk) {
      risk->log().clear();  // outcomes after the episode's end are never known
      if (!risk->parameters_finite())
        throw Error("risk predictor diverged in episode " + std::to_string(ep + 1) +
                    " (non-finite parameters); the last good checkpoint is " + ckpt_path.string());
      risk_acc = risk->holdout_accuracy();
    }
    if (!sac.parameters_finite())
      throw Error("training diverged in episode " + std::to_string(ep + 1) +
                  " (non-finite parameters); the last good checkpoint is " + ckpt_path.string());

    const sim::Metrics m = env.backend().metrics();
    const double wall = wall_now();
    // The episode over every rank: counts and rewards summed, rates and losses averaged,
    // steps/s summed (the run's throughput). One rank: the values themselves.
    std::vector<double> g{st.reward_total,
                          st.reward_eff,
                          st.reward_risk,
                          st.reward_safe,
                          static_cast<double>(st.transitions),
                          static_cast<double>(st.outcomes),
                          static_cast<double>(st.conflicts),
                          m.collision_rate_pct,
                          m.awt_s,
                          m.delay_s,
                          m.aql_veh,
                          st.critic,
                          st.actor,
                          st.alpha,
                          st.entropy,
                          static_cast<double>(st.updates),
                          st.risk_loss,
                          static_cast<double>(st.risk_batches),
                          risk_acc,
                          (env_steps - ep_steps0) / std::max(1e-9, wall - ep_start),
                          static_cast<double>(m.crossed),
                          static_cast<double>(m.collisions),
                          static_cast<double>(shield.decisions()),
                          static_cast<double>(shield.interventions())};
    if (group) group->sum(g);
    const double ranks = static_cast<double>(world);
    const double transitions = g[4], outcomes = g[5], updates = g[15], risk_batches = g[17];
    const double tn = transitions > 0 ? transitions : 1.0;
    const double conflict_rate = outcomes > 0 ? g[6] / outcomes : 0.0;
    const double sps = g[19];
    const double mean_risk_acc = g[18] / ranks;
    if (lead) {
      CsvWriter& metrics = *metrics_file;
      metrics << static_cast<long long>(ep + 1) << static_cast<long long>(env_steps) << wall
              << g[0] / tn << g[1] / tn << g[2] / tn << g[3] / tn << conflict_rate << g[7] / ranks
              << g[8] / ranks << g[9] / ranks << g[10] / ranks;
      if (updates > 0)
        metrics << g[11] / updates << g[12] / updates << g[13] / updates;
      else
        metrics << ""
                << "" << sac.alpha();
      if (risk_batches > 0)
        metrics << g[16] / risk_batches;
      else
        metrics << "";
      if (risk_acc >= 0)
        metrics << mean_risk_acc;
      else
        metrics << "";
      metrics << sps << static_cast<long long>(transitions)
              << static_cast<long long>(updates / ranks) << static_cast<long long>(g[20])
              << static_cast<long long>(g[21]);
      if (updates > 0)
        metrics << g[14] / updates;
      else
        metrics << "";
      metrics << (g[22] > 0 ? g[23] / g[22] : 0.0);
      metrics.end_row();
      metrics.flush();
    }

    if ((ep + 1) % cfg.train.checkpoint_every == 0 || ep + 1 == episodes)
      save_checkpoint(ep + 1, wall);
    progress.update(
        ep + 1, "conflict " + fmt(conflict_rate, 3) + "  CR " + fmt(g[7] / ranks, 2) + "%  AWT " +
                    fmt(g[8] / ranks, 1) + "s  R " + fmt(g[0] / tn, 2) +
                    (risk_batches > 0 ? "  risk loss " + fmt(g[16] / risk_batches, 3) : "") +
                    (risk_acc >= 0 ? " acc " + fmt(mean_risk_acc, 2) : "") + "  " + fmt(sps, 0) +
                    " steps/s" + (world > 1 ? " (" + std::to_string(world) + " ranks)" : ""));
  }
  TrainSummary summary{episodes, env_steps, sac.updates(), wall_now()};
  progress.finish(std::to_string(env_steps) + " env steps, " + std::to_string(sac.updates()) +
                  " updates");
  return summary;
}

}  // namespace sacrwb::experiment
