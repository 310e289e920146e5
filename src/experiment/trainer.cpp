// The SAC-RWB training loop: paper Algorithm 1 with the corrections of docs/training.md
// (synchronous learner, bootstrapping at truncation). Per decision step: batch every agent's
// observation -> actor -> actions (behind the shield, when one is on) -> step the world ->
// score each agent's history with the risk predictor (r_risk = -P) -> store one transition per
// agent -> train the predictor and update SAC at their configured rates.
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "branching.h"
#include "checkpoint.h"
#include "process_group.h"
#include "sacrwb/agents/archive_io.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/bool_buffer.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"
#include "sacrwb/core/progress_meter.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/env/outcome_credit.h"
#include "sacrwb/env/social_tail.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/sim/world.h"
#include "shielding.h"
#include "tables.h"
#include "trainer_common.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;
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

RunSetup open_run(const TrainOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("", "", "--out: a run directory is required");
  RunSetup run;
  run.dir = o.out_dir;
  // Data-parallel: every rank joins the process group first; rank 0 alone checks and writes
  // the run directory and hands its final config to the others through the store.
  if (o.dist.enabled) run.group = std::make_unique<ProcessGroup>(o.dist);
  if (run.group) {
    run.rank = run.group->rank();
    run.world = run.group->world_size();
  }
  run.checkpoint = rank_checkpoint(run.dir, run.rank);
  run.metrics = run.dir / kMetricsFile;
  const fs::path config_file = run.dir / kConfigFile;
  TrainConfig& cfg = run.cfg;
  if (run.lead()) {
    try {
      // A compare or ablate directory's config.toml is not a run's to replace.
      refuse_foreign_results_dir(run.dir.string(), "train", "use another --out");
      if (o.resume) {
        if (!fs::exists(config_file)) throw InputError(config_file.string() + ": no run to resume");
        cfg = load_train_config(config_file.string(), o.overrides);
        run.restore = fs::exists(run.checkpoint);
        if (!run.restore && run.group)
          throw InputError(run.checkpoint.string() + ": no checkpoint to resume from");
        if (!run.restore && fs::exists(run.metrics)) truncate_training_log(run.metrics.string(), 0);
      } else {
        cfg = load_train_config(o.config_path, o.overrides);
        if (cfg.manager.policy != ManagerPolicy::kLearned)
          throw ConfigError("", "manager.policy",
                            std::string("'") + to_string(cfg.manager.policy) +
                                "' has nothing to train; evaluate it with `sacrwb eval --run "
                                "RUN --set manager.policy=" +
                                to_string(cfg.manager.policy) + "`");
        if (o.seed) cfg.train.seed = *o.seed;
        if (fs::exists(run.checkpoint) || fs::exists(run.metrics))
          throw InputError(run.dir.string() +
                           " already holds a run; use --resume or another --out");
        fs::create_directories(run.dir);
        write_text_atomically(config_file.string(), config::to_toml(config::visitor_of(cfg)));
      }
    } catch (const std::exception& e) {
      if (run.group) run.group->share_text("config", kRankFailed + std::string(e.what()));
      throw;
    }
    if (run.group) run.group->share_text("config", config::to_toml(config::visitor_of(cfg)));
  } else {
    const std::string text = run.group->share_text("config", "");
    if (text.rfind(kRankFailed, 0) == 0)
      throw Error("distributed training, rank " + std::to_string(run.rank) + ": " + text);
    const auto visit = config::visitor_of(cfg);
    config::load_toml_string(text, "rank 0's config", visit);
    cfg.validate();
    run.restore = o.resume;
    if (o.resume && !fs::exists(run.checkpoint))
      throw InputError(run.checkpoint.string() + ": no checkpoint of rank " +
                       std::to_string(run.rank) + " to resume from");
  }
  if (o.threads) cfg.train.threads = *o.threads;
  cfg.scenario.world.mode = sim::WorldMode::kTraining;  // paper IV: a stop in the box conflicts
  return run;
}

namespace {

// One episode's sums on one rank. Summed over the ranks (every field, in one reduction), they
// become the episode's row of metrics.csv.
struct EpisodeTotals {
  double reward_total = 0, reward_eff = 0, reward_risk = 0, reward_safe = 0;
  double transitions = 0, outcomes = 0, conflicts = 0;
  double collision_rate_pct = 0, awt_s = 0, delay_s = 0, aql_veh = 0;  // this rank's world
  double critic = 0, actor = 0, alpha = 0, entropy = 0, updates = 0;
  double risk_loss = 0, risk_batches = 0, risk_acc = 0;
  double steps_per_s = 0, crossed = 0, collisions = 0, near_misses = 0;
  double shield_decisions = 0, shield_interventions = 0;

  template <class Self, class F>
  static void fields(Self& t, F&& f) {
    for (auto* x : {&t.reward_total, &t.reward_eff,   &t.reward_risk,      &t.reward_safe,
                    &t.transitions,  &t.outcomes,     &t.conflicts,        &t.collision_rate_pct,
                    &t.awt_s,        &t.delay_s,      &t.aql_veh,          &t.critic,
                    &t.actor,        &t.alpha,        &t.entropy,          &t.updates,
                    &t.risk_loss,    &t.risk_batches, &t.risk_acc,         &t.steps_per_s,
                    &t.crossed,      &t.collisions,   &t.shield_decisions, &t.shield_interventions,
                    &t.near_misses})
      f(*x);
  }

  void sum_over(ProcessGroup& group) {
    std::vector<double> flat;
    fields(*this, [&](double x) { flat.push_back(x); });
    group.sum(flat);
    std::size_t i = 0;
    fields(*this, [&](double& x) { x = flat[i++]; });
  }

  // The row: counts and rewards summed over ranks, world metrics and accuracy averaged, losses
  // per update, steps/s summed (the run's throughput). `alpha_now` fills alpha before the
  // first update; `risk_measured` says whether this run has a predictor to report.
  EpisodeRecord record(std::int64_t episode, std::int64_t env_steps, double wall_s, int world,
                       double alpha_now, bool risk_measured) const {
    const double ranks = static_cast<double>(world);
    const double tn = transitions > 0 ? transitions : 1.0;
    EpisodeRecord r;
    r.episode = episode;
    r.env_steps = env_steps;
    r.wall_s = wall_s;
    r.reward_total = reward_total / tn;
    r.reward_eff = reward_eff / tn;
    r.reward_risk = reward_risk / tn;
    r.reward_safe = reward_safe / tn;
    r.conflict_rate = outcomes > 0 ? conflicts / outcomes : 0.0;
    r.collision_rate_pct = collision_rate_pct / ranks;
    r.awt_s = awt_s / ranks;
    r.delay_s = delay_s / ranks;
    r.aql_veh = aql_veh / ranks;
    if (updates > 0) {
      r.critic_loss = critic / updates;
      r.actor_loss = actor / updates;
      r.alpha = alpha / updates;
      r.entropy = entropy / updates;
    } else {
      r.alpha = alpha_now;
    }
    if (risk_batches > 0) r.risk_loss = risk_loss / risk_batches;
    if (risk_measured) r.risk_acc = risk_acc / ranks;
    r.steps_per_s = steps_per_s;
    r.transitions = static_cast<std::int64_t>(transitions);
    r.updates = static_cast<std::int64_t>(updates / ranks);
    r.crossed = static_cast<std::int64_t>(crossed);
    r.collisions = static_cast<std::int64_t>(collisions);
    r.near_misses = static_cast<std::int64_t>(near_misses);
    r.shield_rate = shield_decisions > 0 ? shield_interventions / shield_decisions : 0.0;
    return r;
  }
};

std::string progress_status(const EpisodeRecord& r, int world) {
  return "conflict " + fmt(r.conflict_rate, 3) + "  CR " + fmt(r.collision_rate_pct, 2) +
         "%  AWT " + fmt(r.awt_s, 1) + "s  R " + fmt(*r.reward_total, 2) +
         (r.risk_loss ? "  risk loss " + fmt(*r.risk_loss, 3) : "") +
         (r.risk_acc ? " acc " + fmt(*r.risk_acc, 2) : "") + "  " + fmt(r.steps_per_s, 0) +
         " steps/s" + (world > 1 ? " (" + std::to_string(world) + " ranks)" : "");
}

// Everything one rank's SAC-RWB training holds, with the stages of a run as methods.
class SacTraining {
 public:
  SacTraining(RunSetup& run, const TrainOptions& o)
      : run_(run),
        cfg_(run.cfg),
        // Rank 0 draws exactly what a plain run draws; the others see other worlds and noise.
        seed_(run.lead() ? static_cast<std::uint64_t>(cfg_.train.seed)
                         : derive_seed(static_cast<std::uint64_t>(cfg_.train.seed),
                                       1000 + static_cast<std::uint64_t>(run.rank))),
        training_(cfg_, o.backend),
        env_(training_.env),
        dim_(training_.obs_dim),
        sac_(dim_, cfg_.sac, seed_),
        explore_(seed_, 3),
        risk_cfg_(cfg_.risk_for_variant()),
        risk_dim_(cfg_.risk_state_dim()),
        risk_(cfg_.uses_risk()
                  ? std::make_unique<agents::RiskPredictor>(risk_cfg_, risk_dim_, seed_)
                  : nullptr),
        // Off by default (the paper): the shield between policy and vehicles, and the outcome
        // credit that holds terminal transitions until the box shows what they led to.
        shield_(cfg_.env.shield, cfg_.env.reward.acc_max_mps2, risk_model()),
        no_history_(risk_cfg_.history, risk_dim_),
        outcome_credit_(cfg_.env.reward.outcome_penalty, cfg_.env.reward.lambda_near_miss),
        social_tail_(cfg_.env.reward.social_tail_steps, cfg_.sac.gamma,
                     cfg_.env.reward.lambda_social),
        reward_cfg_(cfg_.env.reward),
        manager_(cfg_.algorithm == kSafeSac),
        branch_rng_(seed_, 23),
        noise_rng_(seed_, 29) {
    if (!risk_) reward_cfg_.lambda_risk = 0.0;
    if (risk_ && risk_cfg_.labels == agents::RiskLabels::kCounterfactual) {
      counterfactual_ = true;
      candidates_ = risk_cfg_.candidate_actions();
    }
    simulated_signal_ = risk_ && risk_cfg_.signal == agents::RiskSignal::kSimulated;
    if (counterfactual_ || simulated_signal_)
      branch_ = std::make_unique<TrainingEnv>(cfg_, o.backend);
  }

  std::int64_t first_episode() const { return first_episode_; }
  std::int64_t env_steps() const { return env_steps_; }
  std::int64_t updates() const { return sac_.updates(); }
  double alpha() const { return sac_.alpha(); }
  bool has_risk() const { return risk_ != nullptr; }
  double wall_before() const { return wall_before_; }

  // --resume: networks, replays, counters and random state from this rank's checkpoint.
  void restore() {
    const std::string path = run_.checkpoint.string();
    read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
      torch::serialize::InputArchive sac_in;
      in.read("sac", sac_in);
      sac_.load(sac_in);
      if (risk_) {
        torch::serialize::InputArchive risk_in;
        if (!in.try_read("risk", risk_in))
          throw InputError(path + ": checkpoint has no risk predictor, but variant is " +
                           std::string(to_string(cfg_.variant)));
        risk_->load(risk_in);
      }
      const RunCounters c = read_run_counters(in);
      first_episode_ = c.episodes;
      env_steps_ = c.env_steps;
      credit_ = c.credit;
      wall_before_ = c.wall_s;
      torch::Tensor rng;
      in.read("explore_rng", rng);
      explore_ = agents::rng_from_tensor(rng);
      if (torch::Tensor branch_rng; in.try_read("branch_rng", branch_rng))
        branch_rng_ = agents::rng_from_tensor(branch_rng);
      if (torch::Tensor noise_rng; in.try_read("noise_rng", noise_rng))
        noise_rng_ = agents::rng_from_tensor(noise_rng);
      // The predictor's dropout draws from LibTorch's global generator.
      if (torch::Tensor torch_rng; in.try_read("torch_rng", torch_rng))
        at::Generator(at::detail::getDefaultCPUGenerator()).set_state(torch_rng);
      risk_trained_ = risk_ && risk_->replay().ready();
      torch::Tensor ranks;
      const std::int64_t saved_world =
          in.try_read("ranks", ranks) ? agents::int64s(ranks, "ranks", 2)[1] : 1;
      if (saved_world != run_.world)
        throw InputError(path + ": the run was trained with " + std::to_string(saved_world) +
                         " rank(s); resume it with the same world size, not " +
                         std::to_string(run_.world));
    });
  }

  // Data-parallel: every rank must be at the same episode, then starts from rank 0's networks.
  void join_ranks() {
    ProcessGroup& group = *run_.group;
    std::vector<double> episode{static_cast<double>(first_episode_)};
    group.sum(episode);
    if (episode[0] != static_cast<double>(first_episode_ * run_.world))
      throw Error("distributed resume: the ranks' checkpoints are from different episodes; " +
                  run_.checkpoint.string() + " is at episode " + std::to_string(first_episode_));
    sac_.set_collective(&group);
    sac_.broadcast_parameters();
    if (risk_) {
      risk_->set_collective(&group);
      risk_->broadcast_parameters();
    }
  }

  // One episode; returns this rank's sums (world metrics included).
  EpisodeTotals run_episode(std::int64_t ep) {
    const std::uint64_t episode_seed = derive_seed(seed_, 10000 + static_cast<std::uint64_t>(ep));
    training_.reset(episode_seed);
    if (branch_) branch_->reset(episode_seed);
    shield_.reset_counts();
    episode_step_ = 0;
    EpisodeTotals t;
    while (!env_.done()) {
      choose_actions();
      if (counterfactual_) label_counterfactuals();
      if (simulated_signal_) simulate_risk(episode_seed);
      const env::StepResult& r = step_world();
      ++env_steps_;
      ++episode_step_;
      if (manager_) take_overrides(r, t);
      if (risk_) score_risk(r);
      store_transitions(r, t);
      record_outcomes(r, t);
      if (risk_ && env_steps_ % risk_cfg_.train_every == 0 && everywhere(risk_->replay().ready()))
        train_risk(ep, t);
      if (env_steps_ > cfg_.sac.warmup_steps) update_sac(ep, t);
    }
    finish_episode(ep, t);
    return t;
  }

  void save_checkpoint(std::int64_t episodes_done, double wall) {
    torch::serialize::OutputArchive out, sac_out;
    sac_.save(sac_out, cfg_.train.save_replay);
    out.write("sac", sac_out);
    if (risk_) {
      torch::serialize::OutputArchive risk_out;
      risk_->save(risk_out, cfg_.train.save_replay);
      out.write("risk", risk_out);
    }
    write_run_counters(out, {episodes_done, env_steps_, credit_, wall});
    out.write("explore_rng", agents::rng_to_tensor(explore_));
    out.write("branch_rng", agents::rng_to_tensor(branch_rng_));
    out.write("noise_rng", agents::rng_to_tensor(noise_rng_));
    out.write("torch_rng", at::detail::getDefaultCPUGenerator().get_state());
    out.write("ranks", torch::tensor({static_cast<std::int64_t>(run_.rank),
                                      static_cast<std::int64_t>(run_.world)},
                                     torch::kInt64));
    save_archive_atomically(out, run_.checkpoint.string());
  }

 private:
  RiskModel risk_model() {
    if (!risk_) return RiskModel();
    return RiskModel([this](const float* x, const bool* valid, std::int64_t n) {
      return risk_->predict(x, valid, n);
    });
  }

  // Collective decisions: every rank takes part in the same reductions (no group: local).
  bool everywhere(bool flag) { return run_.group ? run_.group->all(flag) : flag; }

  std::string diverged(std::int64_t ep, const std::string& what) const {
    return "training diverged in episode " + std::to_string(ep + 1) + what +
           "; the last good checkpoint is " + run_.checkpoint.string();
  }

  // Uniform random actions during warm-up, then the stochastic policy: each agent's own noise,
  // or (sac.shared_noise_steps) one draw per intersection held for that many decisions.
  void choose_actions() {
    const int n = env_.num_agents();
    const std::int64_t hold = cfg_.sac.shared_noise_steps;
    if (env_steps_ < cfg_.sac.warmup_steps) {
      actions_.resize(n);
      for (auto& a : actions_) a = static_cast<float>(explore_.uniform(-1.0, 1.0));
    } else if (hold == 0) {
      actions_ = sac_.act(env_.observations().data(), n, false);
    } else {
      const auto nodes = static_cast<std::size_t>(env_.intersections());
      // A new draw every `hold` decisions of the episode, and at the first after warm-up.
      if (episode_step_ % hold == 0 || shared_noise_.size() != nodes) {
        shared_noise_.resize(nodes);
        for (float& e : shared_noise_) e = static_cast<float>(noise_rng_.normal());
      }
      noise_.resize(static_cast<std::size_t>(n));
      const std::vector<sim::VehicleId>& ids = env_.agent_ids();
      for (int k = 0; k < n; ++k) noise_[k] = shared_noise_[env_.node_of(ids[k])];
      actions_ = sac_.act_with_noise(env_.observations().data(), n, noise_.data());
    }
  }

  const env::StepResult& step_world() {
    training_.set_drive(actions_);
    if (!shield_.active()) return env_.step(actions_);
    if (env_.on_network()) {  // kinematic only (TrainingEnv refuses the rest): the layers alone
      shield_.add_interventions(training_.take_braked());
      return env_.step(actions_);
    }
    shield_.set_risk_ready(risk_trained_);
    if (training_.guarded()) shield_.add_interventions(training_.take_braked());
    shield_.apply(env_.backend(), env_.agent_ids(), env_.risk_observations().data(), actions_,
                  risk_ ? risk_->log() : no_history_, cfg_.scenario.world.decision_interval_s);
    return env_.step_commands(shield_.commands(), shield_.recorded());
  }

  // The learned manager: the agents the safety layer braked against their proposal during the
  // interval (their transitions get r_override = -1), counted as the shield rate.
  void take_overrides(const env::StepResult& r, EpisodeTotals& t) {
    overridden_ = training_.braked_agents();
    t.shield_decisions += static_cast<double>(r.transitions.size());
    t.shield_interventions += static_cast<double>(training_.take_braked());
  }
  bool overridden(sim::VehicleId id) const {
    return std::binary_search(overridden_.begin(), overridden_.end(), id);
  }

  // Each agent's history now ends with (s_t, a_t); one batched pass gives P for r_risk = -P.
  void score_risk(const env::StepResult& r) {
    const std::int64_t hist = risk_cfg_.history;
    const std::size_t nt = r.transitions.size();
    windows_.resize(nt * hist * risk_->dim());
    valid_.resize(nt * hist);
    for (std::size_t k = 0; k < nt; ++k) {
      const env::Transition& t = r.transitions[k];
      risk_->log().append(t.id, env_.prev_risk_row(r, t.obs_row), t.action);
      risk_->log().window(t.id, windows_.data() + k * hist * risk_->dim(),
                          valid_.data() + k * hist);
    }
    risk_p_ = risk_->predict(windows_.data(), valid_.data(), static_cast<std::int64_t>(nt));
  }

  void store_transitions(const env::StepResult& r, EpisodeTotals& t) {
    const float* next_obs = env_.observations().data();
    if (social_tail_.active()) {
      take_node_social();
      for (const env::HeldTransition& h : social_tail_.advance(node_social_)) add_held(h);
    }
    for (std::size_t k = 0; k < r.transitions.size(); ++k) {
      env::Transition tr = r.transitions[k];
      if (risk_) tr.parts.risk = simulated_signal_ ? -simulated_p_[tr.obs_row] : -risk_p_[k];
      if (manager_ && overridden(tr.id)) tr.parts.override_ = -1.0;
      const double reward = tr.parts.total(reward_cfg_);
      const float* obs = r.prev_obs.data() + tr.obs_row * dim_;
      if (outcome_credit_.active() && tr.terminated)
        outcome_credit_.hold(
            {tr.id, std::vector<float>(obs, obs + dim_), {}, tr.action, reward, true, false});
      else if (social_tail_.active() && tr.terminated)
        social_tail_.hold(
            env_.node_of(tr.id),
            {tr.id, std::vector<float>(obs, obs + dim_), {}, tr.action, reward, true, false});
      else
        sac_.replay().add(obs, tr.action, static_cast<float>(reward),
                          tr.next_row >= 0 ? next_obs + tr.next_row * dim_ : nullptr,
                          tr.terminated);
      t.reward_total += reward;
      t.reward_eff += tr.parts.eff;
      t.reward_safe += tr.parts.safe;
      t.reward_risk += tr.parts.risk;
      t.transitions += 1;
    }
    if (outcome_credit_.active())
      for (const env::HeldTransition& h : outcome_credit_.resolve(r.outcomes)) add_held(h);
  }

  void take_node_social() {
    node_social_.resize(static_cast<std::size_t>(env_.intersections()));
    for (int k = 0; k < env_.intersections(); ++k)
      node_social_[static_cast<std::size_t>(k)] = env_.social_reward(k);
  }

  void add_held(const env::HeldTransition& h) {
    sac_.replay().add(h.obs.data(), h.action, static_cast<float>(h.reward), nullptr, true);
  }

  // An agent's outcome ends its trajectory in the risk predictor's hierarchical replay.
  void record_outcomes(const env::StepResult& r, EpisodeTotals& t) {
    for (const env::Outcome& out : r.outcomes) {
      t.outcomes += 1;
      t.conflicts += out.collision ? 1 : 0;
      if (risk_ && counterfactual_)
        risk_->log().forget(out.id);  // its labels came from the branches
      else if (risk_)
        risk_->log().finish(out.id, out.collision, risk_cfg_.windows == agents::RiskWindows::kAll,
                            risk_cfg_.braking_augmentation, risk_->replay(), risk_->rng());
    }
  }

  // Counterfactual labels: at a sampled decision point, every candidate action of one agent is
  // tried in a branch of the world (branching.h) and its window, ending in (s_t, candidate), is
  // labelled with the outcome. Branches need the horizon before the episode's end.
  void label_counterfactuals() {
    if (env_.steps() + risk_cfg_.branch_horizon > cfg_.env.episode_steps) return;
    const int k = pick_branch_agent(env_.conflict_flags(), risk_cfg_.branch_every,
                                    risk_cfg_.conflict_weight, branch_rng_);
    if (k < 0) return;
    const TrainingEnv::Snapshot from = training_.snapshot();
    const BranchPolicy policy = [this](const float* obs, int n) { return sac_.act(obs, n, true); };
    const sim::VehicleId ego = env_.agent_ids()[k];
    const float* state = env_.risk_observations().data() + k * risk_dim_;
    const std::int64_t hist = risk_cfg_.history;
    windows_.resize(hist * risk_->dim());
    valid_.resize(hist);
    for (float c : candidates_) {
      const BranchOutcome o =
          run_branch(*branch_, from, k, c, actions_, policy, risk_cfg_.branch_horizon);
      risk_->log().window_with(ego, state, c, windows_.data(), valid_.data());
      std::int64_t valid_len = 0;
      for (std::int64_t i = 0; i < hist; ++i) valid_len += valid_.data()[i] ? 1 : 0;
      risk_->replay().add(windows_.data(), valid_len, o.collision, risk_->rng());
    }
  }

  // The simulated risk signal: each agent's decision, the action it takes, branched over
  // resampled futures (branching.h); the share that collide replaces the predictor's P in the
  // risk reward. The futures' seeds come from the episode and step, so a resumed run draws the
  // same ones.
  void simulate_risk(std::uint64_t episode_seed) {
    const int n = env_.num_agents();
    simulated_p_.assign(static_cast<std::size_t>(n), 0.0f);
    if (n == 0) return;
    const TrainingEnv::Snapshot from = training_.snapshot();
    const BranchPolicy policy = [this](const float* obs, int m) { return sac_.act(obs, m, true); };
    const std::uint64_t step_seed =
        derive_seed(episode_seed, 60000 + static_cast<std::uint64_t>(episode_step_));
    for (int k = 0; k < n; ++k)
      simulated_p_[k] = static_cast<float>(simulated_risk(
          *branch_, from, k, actions_[k], actions_, policy, risk_cfg_.branch_horizon,
          risk_cfg_.signal_futures, derive_seed(step_seed, static_cast<std::uint64_t>(k))));
  }

  void train_risk(std::int64_t ep, EpisodeTotals& t) {
    const agents::RiskTrainStats rs = risk_->train_round();
    risk_trained_ = true;
    if (!std::isfinite(rs.loss))
      throw Error("risk predictor diverged in episode " + std::to_string(ep + 1) +
                  "; the last good checkpoint is " + run_.checkpoint.string());
    t.risk_loss += rs.loss * rs.batches;
    t.risk_batches += rs.batches;
  }

  // updates_per_step SAC updates per decision step, carried over as credit.
  void update_sac(std::int64_t ep, EpisodeTotals& t) {
    credit_ += cfg_.sac.updates_per_step;
    const bool replay_ready = credit_ < 1.0 || everywhere(sac_.replay().size() >= cfg_.sac.batch);
    while (credit_ >= 1.0) {
      credit_ -= 1.0;
      if (!replay_ready) continue;
      const agents::SacLosses l = sac_.update_from_replay();
      if (!std::isfinite(l.critic) || !std::isfinite(l.actor) || !std::isfinite(l.alpha))
        throw Error(diverged(ep, " (critic loss " + std::to_string(l.critic) + ", actor loss " +
                                     std::to_string(l.actor) + ")"));
      t.critic += l.critic;
      t.actor += l.actor;
      t.alpha += l.alpha;
      t.entropy += l.entropy;
      t.updates += 1;
    }
  }

  // Held transitions whose outcome is unknown go in unchanged; the predictor's histories end;
  // the networks are checked; the world's metrics join the totals.
  void finish_episode(std::int64_t ep, EpisodeTotals& t) {
    for (const env::HeldTransition& h : outcome_credit_.release_all()) add_held(h);
    if (social_tail_.active()) {
      take_node_social();
      for (const env::HeldTransition& h : social_tail_.release_all(node_social_)) add_held(h);
    }
    if (risk_) {
      risk_->log().clear();  // outcomes after the episode's end are never known
      if (!risk_->parameters_finite())
        throw Error("risk predictor diverged in episode " + std::to_string(ep + 1) +
                    " (non-finite parameters); the last good checkpoint is " +
                    run_.checkpoint.string());
      t.risk_acc = risk_->holdout_accuracy();
    } else {
      t.risk_acc = -1.0;
    }
    if (!sac_.parameters_finite()) throw Error(diverged(ep, " (non-finite parameters)"));
    const sim::Metrics m = env_.metrics();
    t.collision_rate_pct = m.collision_rate_pct;
    t.awt_s = m.awt_s;
    t.delay_s = m.delay_s;
    t.aql_veh = m.aql_veh;
    t.crossed = static_cast<double>(m.crossed);
    t.collisions = static_cast<double>(m.collisions);
    t.near_misses = static_cast<double>(m.pet_events);
    if (!manager_) {
      t.shield_decisions = static_cast<double>(shield_.decisions());
      t.shield_interventions = static_cast<double>(shield_.interventions());
    }
  }

  RunSetup& run_;
  const TrainConfig& cfg_;
  const std::uint64_t seed_;
  TrainingEnv training_;
  env::Environment& env_;
  const int dim_;
  agents::Sac sac_;
  Rng explore_;  // warm-up actions
  const agents::RiskConfig risk_cfg_;
  const int risk_dim_;  // the predictor's state per step (risk.input)
  std::unique_ptr<agents::RiskPredictor> risk_;
  DecisionShield shield_;
  const agents::TrajectoryLog no_history_;
  bool risk_trained_ = false;  // the risk rule waits for the predictor's first training round
  env::OutcomeCredit outcome_credit_;
  env::SocialTail social_tail_;
  std::vector<double> node_social_;  // r_social of each intersection over the last step
  env::RewardConfig reward_cfg_;
  const bool manager_;                      // safe-sac: the layer's overrides are penalised
  std::vector<sim::VehicleId> overridden_;  // this step's, sorted
  // Counterfactual labels and the simulated signal: a second environment the branches run in,
  // the candidates, and the signal of each agent's decision this step.
  bool counterfactual_ = false, simulated_signal_ = false;
  std::unique_ptr<TrainingEnv> branch_;
  std::vector<float> simulated_p_;
  std::vector<float> candidates_;
  Rng branch_rng_;
  Rng noise_rng_;                            // shared exploration noise (sac.shared_noise_steps)
  std::vector<float> shared_noise_, noise_;  // per intersection; per agent
  std::int64_t episode_step_ = 0;            // decisions so far in this episode
  std::int64_t first_episode_ = 0, env_steps_ = 0;
  double credit_ = 0.0, wall_before_ = 0.0;
  // Per-step buffers, kept to avoid reallocation.
  std::vector<float> actions_, windows_, risk_p_;
  BoolBuffer valid_;
};

}  // namespace

TrainSummary train_sac(RunSetup& run, const TrainOptions& o) {
  SacTraining training(run, o);
  if (run.restore) {
    training.restore();
    if (run.lead()) truncate_training_log(run.metrics.string(), training.first_episode());
  }
  if (run.group) training.join_ranks();
  std::unique_ptr<TrainingLogWriter> log;
  if (run.lead()) log = std::make_unique<TrainingLogWriter>(run.metrics.string());

  const std::int64_t episodes = run.cfg.train.episodes;
  ProgressMeter progress("train", episodes, !o.quiet && run.lead());
  const auto start = std::chrono::steady_clock::now();
  auto wall_now = [&] {
    return training.wall_before() +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  for (std::int64_t ep = training.first_episode(); ep < episodes; ++ep) {
    const double ep_start = wall_now();
    const std::int64_t steps_before = training.env_steps();
    EpisodeTotals totals = training.run_episode(ep);
    const double wall = wall_now();
    totals.steps_per_s = (training.env_steps() - steps_before) / std::max(1e-9, wall - ep_start);
    const bool risk_measured = training.has_risk();
    if (run.group) totals.sum_over(*run.group);
    const EpisodeRecord record = totals.record(ep + 1, training.env_steps(), wall, run.world,
                                               training.alpha(), risk_measured);
    if (log) log->write(record);
    if ((ep + 1) % run.cfg.train.checkpoint_every == 0 || ep + 1 == episodes)
      training.save_checkpoint(ep + 1, wall);
    progress.update(ep + 1, progress_status(record, run.world));
  }
  TrainSummary summary{episodes, training.env_steps(), training.updates(), wall_now()};
  progress.finish(std::to_string(training.env_steps()) + " env steps, " +
                  std::to_string(training.updates()) + " updates");
  return summary;
}

}  // namespace sacrwb::experiment
