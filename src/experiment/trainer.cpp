// The training loop (paper Algorithm 1 with DESIGN.md section 8's corrections), without the
// risk predictor: batch all agents' observations -> actor -> actions; step the world; store
// one transition per agent (bootstrapping at truncation); update SAC at the configured ratio.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "checkpoint.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/rng_state.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/control/human.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/progress.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/backends.h"
#include "trainer_common.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;
namespace {

const std::vector<std::string> kMetricColumnList = {
    "episode",     "env_steps",   "wall_s",        "reward_total",       "reward_eff",
    "reward_risk", "reward_safe", "conflict_rate", "collision_rate_pct", "awt_s",
    "delay_s",     "aql_veh",     "critic_loss",   "actor_loss",         "alpha",
    "risk_loss",   "risk_acc",    "steps_per_s",   "transitions",        "updates",
    "crossed",     "collisions",  "entropy"};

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
  const fs::path ckpt_path = dir / kCheckpointFile;
  const fs::path metrics_path = dir / kMetricsFile;
  TrainConfig cfg;
  if (o.resume) {
    if (!fs::exists(dir / kConfigFile))
      throw Error((dir / kConfigFile).string() + ": no run to resume");
    cfg = load_train_config((dir / kConfigFile).string(), o.overrides);
    if (!fs::exists(ckpt_path)) throw Error(ckpt_path.string() + ": no checkpoint to resume from");
  } else {
    cfg = load_train_config(o.config_path, o.overrides);
    if (o.seed) cfg.train.seed = *o.seed;
    if (fs::exists(ckpt_path) || fs::exists(metrics_path))
      throw Error(dir.string() + " already holds a run; use --resume or another --out");
    fs::create_directories(dir);
    write_text_atomically(dir / kConfigFile, config::to_toml(config::visitor_of(cfg)));
  }
  if (o.threads) cfg.train.threads = *o.threads;
  cfg.scenario.world.mode = "training";  // paper section IV: a stop in the box is a conflict
  set_torch_threads(static_cast<int>(cfg.train.threads));
  check_blas();
  if (cfg.algorithm == "wang") return train_wang(cfg, o);

  const std::uint64_t seed = static_cast<std::uint64_t>(cfg.train.seed);
  TrainingEnv training(cfg, o.backend);
  env::Environment& env = training.env;
  const int dim = training.obs_dim;
  agents::Sac sac(dim, cfg.sac, seed);
  Rng explore(seed, 3);  // warm-up actions
  const agents::RiskConfig risk_cfg = cfg.risk_for_variant();
  std::unique_ptr<agents::RiskPredictor> risk;
  if (cfg.uses_risk()) risk = std::make_unique<agents::RiskPredictor>(risk_cfg, dim, seed);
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
    truncate_metrics(metrics_path, first_episode);
  }

  const bool new_file = !fs::exists(metrics_path);
  CsvWriter metrics(metrics_path.string(), /*append=*/!new_file);
  if (new_file) metrics.header(metric_columns());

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
    save_archive_atomically(out, ckpt_path.string());
  };

  const std::int64_t episodes = cfg.train.episodes;
  Progress progress("train", episodes, !o.quiet);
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
    EpisodeStats st;
    while (!env.done()) {
      const int n = env.num_agents();
      if (env_steps < cfg.sac.warmup_steps) {
        actions.resize(n);
        for (auto& a : actions) a = static_cast<float>(explore.uniform(-1.0, 1.0));
      } else {
        actions = sac.act(env.observations().data(), n, false);
      }
      const env::StepResult& r = env.step(actions);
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
        sac.replay().add(r.prev_obs.data() + t.obs_row * dim, t.action, static_cast<float>(reward),
                         t.next_row >= 0 ? next_obs + t.next_row * dim : nullptr, t.terminated);
        st.reward_total += reward;
        st.reward_eff += t.parts.eff;
        st.reward_safe += t.parts.safe;
        st.reward_risk += t.parts.risk;
        ++st.transitions;
      }
      for (const env::Outcome& out : r.outcomes) {
        ++st.outcomes;
        st.conflicts += out.collision ? 1 : 0;
        if (risk)
          risk->log().finish(out.id, out.collision, risk_cfg.windows == "all",
                             risk_cfg.braking_augmentation, risk->replay(), risk->rng());
      }
      if (risk && env_steps % risk_cfg.train_every == 0 && risk->replay().ready()) {
        const agents::RiskTrainStats rs = risk->train_round();
        if (!std::isfinite(rs.loss))
          throw Error("risk predictor diverged in episode " + std::to_string(ep + 1) +
                      "; the last good checkpoint is " + ckpt_path.string());
        st.risk_loss += rs.loss * rs.batches;
        st.risk_batches += rs.batches;
      }
      if (env_steps <= cfg.sac.warmup_steps) continue;
      credit += cfg.sac.updates_per_step;
      while (credit >= 1.0) {
        credit -= 1.0;
        if (sac.replay().size() < cfg.sac.batch) continue;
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
    const double tn = st.transitions ? static_cast<double>(st.transitions) : 1.0;
    const double un = static_cast<double>(st.updates);
    const double conflict_rate =
        st.outcomes ? static_cast<double>(st.conflicts) / st.outcomes : 0.0;
    const double sps = (env_steps - ep_steps0) / std::max(1e-9, wall - ep_start);
    metrics << static_cast<long long>(ep + 1) << static_cast<long long>(env_steps) << wall
            << st.reward_total / tn << st.reward_eff / tn << st.reward_risk / tn
            << st.reward_safe / tn << conflict_rate << m.collision_rate_pct << m.awt_s << m.delay_s
            << m.aql_veh;
    if (st.updates)
      metrics << st.critic / un << st.actor / un << st.alpha / un;
    else
      metrics << ""
              << "" << sac.alpha();
    if (st.risk_batches)
      metrics << st.risk_loss / static_cast<double>(st.risk_batches);
    else
      metrics << "";
    if (risk_acc >= 0)
      metrics << risk_acc;
    else
      metrics << "";
    metrics << sps << static_cast<long long>(st.transitions) << static_cast<long long>(st.updates)
            << static_cast<long long>(m.crossed) << static_cast<long long>(m.collisions);
    if (st.updates)
      metrics << st.entropy / un;
    else
      metrics << "";
    metrics.end_row();
    metrics.flush();

    if ((ep + 1) % cfg.train.checkpoint_every == 0 || ep + 1 == episodes)
      save_checkpoint(ep + 1, wall);
    progress.update(
        ep + 1,
        "conflict " + fmt(conflict_rate, 3) + "  CR " + fmt(m.collision_rate_pct, 2) + "%  AWT " +
            fmt(m.awt_s, 1) + "s  R " + fmt(st.reward_total / tn, 2) +
            (st.risk_batches ? "  risk loss " + fmt(st.risk_loss / st.risk_batches, 3) : "") +
            (risk_acc >= 0 ? " acc " + fmt(risk_acc, 2) : "") + "  " + fmt(sps, 0) + " steps/s");
  }
  TrainSummary summary{episodes, env_steps, sac.updates(), wall_now()};
  progress.finish(std::to_string(env_steps) + " env steps, " + std::to_string(sac.updates()) +
                  " updates");
  return summary;
}

}  // namespace sacrwb::experiment
