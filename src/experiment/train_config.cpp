#include "sacrwb/experiment/train_config.h"

#include <cstdlib>

#include "sacrwb/core/error.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/algorithms.h"
#include "tables.h"

namespace sacrwb::experiment {

void TrainLoopConfig::visit(config::Visitor& v) {
  v.integer("episodes", episodes, 1, 1000000, "Training episodes (paper: 500).");
  v.integer("seed", seed, 0, 1000000000, "Seed of the run (the CLI's --seed overrides it).");
  v.integer("checkpoint_every", checkpoint_every, 1, 1000000,
            "Write a checkpoint every this many episodes (and at the end).");
  v.flag("save_replay", save_replay,
         "Checkpoints hold the filled part of the replay, so --resume continues exactly.");
  v.integer("threads", threads, 1, 256, "LibTorch intra-op threads (the CLI's --threads).");
}

void ManagerConfig::visit(config::Visitor& v) {
  v.choice("policy", policy, kManagerPolicies,
           "learned = the trained policy; fixed = manager.fixed_action behind the same safety "
           "layer and requests (the ablation of what learning adds); random, bang-bang, "
           "full-throttle, brake-then-throttle = scripted adversaries of raw accelerations, "
           "behind the manager's layer or (algorithm sac) the shield (docs/safety.md).");
  v.choice("action", action, kManagerActions,
           "What the action a in [-1, 1] commands: acceleration = acc_max a; hold-to-full = a "
           "blend, every sub-step, from the hold toward the stop line (a = -1, aim's approach) "
           "to full acceleration (a = 1).");
  v.real("buffer_s", buffer_s, 0.0, 10.0,
         "Reservation buffer on both sides of every reserved window, s (0.1 s covers a case the "
         "layer misses on the shared layout with a 2 m jam gap, docs/manager.md).");
  v.real("max_plan_s", max_plan_s, 5.0, 300.0,
         "A plan that does not clear its zones within this time is not granted, s.");
  v.real("fixed_action", fixed_action, -1.0, 1.0,
         "With policy = fixed: the constant action a of every controlled vehicle (1 = full "
         "acceleration; with hold-to-full, -1 = the hold toward the line).");
  v.real("action_offset", action_offset, -1.0, 1.0,
         "With action = hold-to-full: the learned policy's action plus this offset (clamped to "
         "[-1, 1]) drives the blend, so that an untrained policy starts at that constant blend "
         "(a residual around manager.fixed_action's rule); 0 = the action itself.");
  v.real("action_scale", action_scale, 0.0, 1.0,
         "With action = hold-to-full: the learned policy's action is multiplied by this before "
         "the offset, so that the policy only moves the blend this far either side of "
         "manager.action_offset; 1 = the action itself.");
}

void OrderingPolicyConfig::visit(config::Visitor& v) {
  v.integer("steps", steps, 10, 1000000, "Decision steps of every labelled world (episode).");
  v.integer("worlds_per_round", worlds_per_round, 1, 10000,
            "Episodes per round: the first round is driven by the lookahead manager (behaviour "
            "cloning), the later ones by the policy (DAgger); the network is fitted to every "
            "label so far after each round.");
  v.integer("epochs", epochs, 1, 10000, "Passes over every label at each fit.");
  v.integer("batch", batch, 1, 100000, "Labels per gradient step.");
  v.real("learning_rate", learning_rate, 1e-6, 1.0, "Adam's step size.");
  v.real("temperature_vs", temperature_vs, 0.0, 1000.0,
         "Targets softmax(-(score - least score) / T) over the candidates, vehicle-seconds; "
         "0: shared equally by the least-scoring ones.");
  v.flag("expected_regret", expected_regret,
         "Fit the expected regret of the policy's choice, sum over candidates of p_k (score_k - "
         "least score), instead of the cross-entropy toward the least-scoring ones.");
  v.integer("d_model", d_model, 4, 1024, "Width of the network (nn/ordering_net.h).");
  v.integer("heads", heads, 1, 64, "Attention heads; must divide d_model.");
  v.integer("layers", layers, 0, 16, "Transformer blocks over the set of vehicles.");
  v.integer("ffn", ffn, 1, 8192, "Hidden width of each block's feed-forward layer.");
  v.text("layouts", layouts,
         "Each episode draws one layout.layout from this comma-separated list (dedicated, "
         "shared); empty: the scenario's.");
  v.text("demand_scales", demand_scales,
         "Each episode draws one demand.scale from this comma-separated list (e.g. \"1,1.5\" with "
         "curriculum.demands = \"medium,high\" trains up to 1.5 x high); empty: the scenario's.");
  v.integer("threads", threads, 1, 256,
            "Worlds of a round labelled at once; every value trains the same run, bit for bit.");
}

void OrderingPolicyConfig::validate() const {
  if (d_model % heads != 0)
    throw ConfigError("", "ordering_policy.heads",
                      std::to_string(heads) +
                          " does not divide ordering_policy.d_model = " + std::to_string(d_model));
  if (expected_regret && temperature_vs > 0)
    throw ConfigError("", "ordering_policy.temperature_vs",
                      "shapes the cross-entropy's targets; ordering_policy.expected_regret fits "
                      "the scores themselves (use 0)");
  for (const std::string& l : split_list(layouts))
    (void)config::parse_enum("ordering_policy.layouts", l, sim::kLaneLayouts);
  (void)demand_scale_list();
}

std::vector<double> OrderingPolicyConfig::demand_scale_list() const {
  std::vector<double> out;
  for (const std::string& text : split_list(demand_scales)) {
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(x > 0.0) || x > 100.0)
      throw ConfigError("", "ordering_policy.demand_scales",
                        "'" + text + "' is not a demand scale in (0, 100] (demand.scale's range)");
    out.push_back(x);
  }
  return out;
}

void CurriculumConfig::visit(config::Visitor& v) {
  v.text("rv_rates", rv_rates,
         "Training only: each episode draws one world.rv_rate from this comma-separated list "
         "(each in [0, 1]); empty: the scenario's.");
  v.file_list("demands", demands, sim::kDemandPresets,
              "Training only: each episode draws one demand.profile from this comma-separated list "
              "(low, medium, high, ramp or a flow CSV); empty: the scenario's.");
  v.text("drivers", drivers,
         "Training only: each episode draws one human.drivers from this comma-separated list "
         "(identical, heterogeneous); empty: the scenario's.");
}

CurriculumConfig::Lists CurriculumConfig::lists() const {
  check_rv_rates(rv_rates, "curriculum.rv_rates");
  Lists l;
  for (const auto& r : split_list(rv_rates)) l.rv_rates.push_back(std::strtod(r.c_str(), nullptr));
  l.demands = split_list(demands);
  for (const auto& d : split_list(drivers))
    l.drivers.push_back(config::parse_enum("curriculum.drivers", d, control::kDriverMixes));
  return l;
}

void TrainConfig::visit(config::Visitor& v) {
  v.choice("variant", variant, kVariants,
           "SAC-RWB variant (paper Table III): full = biased risk predictor, no-bias = "
           "standard attention (beta = 0), no-risk = no predictor (lambda_risk = 0).");
  std::string learners;
  for (const std::string& name : learned_algorithm_names())
    learners += (learners.empty() ? "" : ", ") + name + " (" + learned_algorithm(name).help + ")";
  v.choice("algorithm", algorithm, learned_algorithm_names(),
           ("Learner: " + learners + ".").c_str());
  scenario.visit(v);
  control.visit(v);
  v.section("obs", env.obs, "Observation (paper section II-C).");
  v.section("reward", env.reward, "Reward components and weights (paper section II-C).");
  v.section("shield", env.shield,
            "Safety shield between the policy and the vehicles (not in the paper; off = paper).");
  v.section("sac", sac, "Soft Actor-Critic (paper section IV-A).");
  v.section("risk", risk, "Risk predictor with biased attention and hierarchical replay.");
  v.section("dqn", dqn, "Double DQN of the wang baseline.");
  v.section("manager", manager,
            "The learned manager (algorithm safe-sac, docs/manager.md): its safety layer and "
            "policy.");
  v.section("curriculum", curriculum,
            "Training over a mix of scenarios, drawn per episode (not in the paper).");
  v.section("ordering_policy", ordering_policy,
            "The learned ordering policy (algorithm ordering-policy, docs/ordering.md): its "
            "labelled worlds, rounds and network.");
  v.section("train", train, "The training loop.");
  v.begin_section("episode", "Episode length.");
  v.integer("steps", env.episode_steps, 1, 100000000,
            "Decision steps per episode; the end is a truncation (paper: 1000).");
  v.end_section();
}

void TrainConfig::validate() const {
  scenario.validate();
  config::check_ranges([this](config::Visitor& v) { const_cast<TrainConfig*>(this)->visit(v); });
  curriculum.validate();
  ordering_policy.validate();
  const LearnedAlgorithm& learner = learned_algorithm(algorithm);
  if (learner.validate) learner.validate(*this);
  if (algorithm != kSafeSac && manager.policy == ManagerPolicy::kFixed)
    throw ConfigError("", "manager.policy", "'fixed' is for algorithm = \"safe-sac\"");
  if (algorithm != kSafeSac && algorithm != kSacRwb && manager.policy != ManagerPolicy::kLearned)
    throw ConfigError("", "manager.policy",
                      std::string("'") + to_string(manager.policy) +
                          "' drives behind algorithm = \"safe-sac\" or \"sac\", not \"" +
                          algorithm + "\"");
  if (manager.policy != ManagerPolicy::kFixed && manager.fixed_action != 1.0)
    throw ConfigError("", "manager.fixed_action", "is the action of manager.policy = \"fixed\"");
  if (manager.action_offset != 0.0 &&
      (algorithm != kSafeSac || manager.action != ManagerAction::kHoldToFull))
    throw ConfigError("", "manager.action_offset",
                      "shifts the blend of algorithm = \"safe-sac\" with action = hold-to-full");
  if (manager.action_scale != 1.0 &&
      (algorithm != kSafeSac || manager.action != ManagerAction::kHoldToFull))
    throw ConfigError("", "manager.action_scale",
                      "scales the blend of algorithm = \"safe-sac\" with action = hold-to-full");
  if (env.reward.social_tail_steps > 0 && env.reward.lambda_social <= 0.0)
    throw ConfigError("", "reward.social_tail_steps",
                      "continues the social reward after an agent's exit; set "
                      "reward.lambda_social > 0");
  if (env.reward.social_tail_steps > 0 && env.reward.outcome_penalty > 0.0)
    throw ConfigError("", "reward.social_tail_steps",
                      "and reward.outcome_penalty both hold terminal transitions; use one");
  if (env.reward.social_tail_steps > 0 && env.reward.lambda_near_miss > 0.0)
    throw ConfigError("", "reward.social_tail_steps",
                      "and reward.lambda_near_miss both hold terminal transitions; use one");
  if (risk.labels == agents::RiskLabels::kCounterfactual && !uses_risk())
    throw ConfigError("", "risk.labels",
                      "'counterfactual' labels the risk predictor's data; variant '" +
                          std::string(to_string(variant)) + "' has none");
  if (risk.labels == agents::RiskLabels::kCounterfactual && risk.braking_augmentation)
    throw ConfigError("", "risk.braking_augmentation",
                      "is a heuristic for observed labels; counterfactual labels try braking "
                      "in the simulator");
  if (risk.signal == agents::RiskSignal::kSimulated && !uses_risk())
    throw ConfigError("", "risk.signal",
                      "'simulated' is a source of the risk reward; variant '" +
                          std::string(to_string(variant)) + "' has none");
  if (env.shield.uses_risk() && !uses_risk())
    throw ConfigError("", "shield.mode",
                      "'" + std::string(env::to_string(env.shield.mode)) +
                          "' needs the risk predictor; variant '" + to_string(variant) +
                          "' has none (use kinematic)");
}

agents::RiskConfig TrainConfig::risk_for_variant() const {
  agents::RiskConfig r = risk;
  if (variant == Variant::kNoBias) r.beta = 0.0;
  return r;
}

env::ObsConfig TrainConfig::risk_observation() const {
  env::ObsConfig o = env.obs;
  if (risk.input == agents::RiskInput::kExtended) o.foe_features = true;
  return o;
}

int TrainConfig::risk_state_dim() const { return env::obs_dim(risk_observation()); }

TrainConfig load_train_config(const std::string& path, const std::vector<std::string>& overrides) {
  TrainConfig cfg;
  const auto visit = config::visitor_of(cfg);
  if (!path.empty()) config::load_toml_file(path, visit);
  for (const auto& o : overrides) config::apply_override(o, visit);
  cfg.validate();
  return cfg;
}

}  // namespace sacrwb::experiment
