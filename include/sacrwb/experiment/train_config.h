// The configuration of `sacrwb train`: scenario, controllers for uncontrolled vehicles,
// observation, reward, SAC and the training loop. Torch-free: the CLI reads it without LibTorch.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/agents/dqn_config.h"
#include "sacrwb/agents/risk_config.h"
#include "sacrwb/agents/sac_config.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/env/config.h"
#include "sacrwb/sim/config.h"

namespace sacrwb::experiment {

// SAC-RWB variants of paper Table III: biased risk predictor, standard attention (beta = 0),
// no predictor (lambda_risk = 0).
enum class Variant : std::uint8_t { kFull, kNoBias, kNoRisk };
inline constexpr config::EnumNames<Variant, 3> kVariants{
    {{Variant::kFull, "full"}, {Variant::kNoBias, "no-bias"}, {Variant::kNoRisk, "no-risk"}}};
inline const char* to_string(Variant v) { return config::name_of(v, kVariants); }

// The built-in learners (experiment/algorithms.h lists them with any others): SAC-RWB, the
// Wang et al. go/stop DQN baseline, and the learned intersection manager (docs/manager.md): SAC
// behind the safety layer, which asks ahead for reservations.
inline constexpr const char* kSacRwb = "sac";
inline constexpr const char* kWangDqn = "wang";
inline constexpr const char* kSafeSac = "safe-sac";
// The learned ordering policy (docs/ordering.md): a network over the vehicles within reach that
// picks the lookahead manager's candidate order, taught by its rollouts.
inline constexpr const char* kOrderingPolicy = "ordering-policy";

// The learned manager (algorithm safe-sac): its safety layer's reservations, and which policy
// drives behind it. `fixed` keeps the layer and the manager's requests and replaces the learned
// policy by one constant action: the ablation of what learning adds. The others are scripted
// adversaries of raw accelerations (experiment/adversary.h), behind the manager's layer or
// (algorithm sac) SAC-RWB's shield: the layer under attack (docs/safety.md).
enum class ManagerPolicy : std::uint8_t {
  kLearned,
  kFixed,
  kRandom,
  kBangBang,
  kFullThrottle,
  kBrakeThenThrottle
};
inline constexpr config::EnumNames<ManagerPolicy, 6> kManagerPolicies{
    {{ManagerPolicy::kLearned, "learned"},
     {ManagerPolicy::kFixed, "fixed"},
     {ManagerPolicy::kRandom, "random"},
     {ManagerPolicy::kBangBang, "bang-bang"},
     {ManagerPolicy::kFullThrottle, "full-throttle"},
     {ManagerPolicy::kBrakeThenThrottle, "brake-then-throttle"}}};
inline const char* to_string(ManagerPolicy p) { return config::name_of(p, kManagerPolicies); }
inline bool is_adversary(ManagerPolicy p) {
  return p != ManagerPolicy::kLearned && p != ManagerPolicy::kFixed;
}

// What the learned manager's action a in [-1, 1] means: an acceleration (3a m/s^2, as
// SAC-RWB's), or a blend, re-evaluated every sub-step, from the hold toward the stop line
// (a = -1, 'aim's approach without a reservation) to full acceleration (a = 1).
enum class ManagerAction : std::uint8_t { kAcceleration, kHoldToFull };
inline constexpr config::EnumNames<ManagerAction, 2> kManagerActions{
    {{ManagerAction::kAcceleration, "acceleration"}, {ManagerAction::kHoldToFull, "hold-to-full"}}};

struct ManagerConfig {
  ManagerPolicy policy = ManagerPolicy::kLearned;
  ManagerAction action = ManagerAction::kHoldToFull;
  double buffer_s = 0.1;       // reservation buffer on both sides of every window (docs/manager.md)
  double max_plan_s = 60.0;    // a plan that does not clear its zones within this is not granted
  double fixed_action = 1.0;   // the fixed policy's action a in [-1, 1] (1: full acceleration)
  double action_offset = 0.0;  // added to the learned policy's action before the blend
  double action_scale = 1.0;   // the learned policy's action times this, before the offset

  void visit(config::Visitor& v);
};

// Training over a mix of scenarios: each episode draws one value of every non-empty list
// (uniformly, from the run's seed and the episode), which replaces the scenario's key for
// that episode. Empty lists keep the scenario as configured.
struct CurriculumConfig {
  std::string rv_rates;  // world.rv_rate values, e.g. "0.25,0.5,0.75,1"
  std::string demands;   // demand.profile values, e.g. "low,medium,high"
  std::string drivers;   // human.drivers values, e.g. "identical,heterogeneous"

  // The lists parsed, what each episode draws from (empty: the scenario's).
  struct Lists {
    std::vector<double> rv_rates;
    std::vector<std::string> demands;
    std::vector<control::DriverMix> drivers;
  };

  void visit(config::Visitor& v);
  // Throws ConfigError naming the key of a value that is not one of its list.
  void validate() const { (void)lists(); }
  Lists lists() const;  // parsed and checked (ConfigError as validate)
  bool active() const { return !rv_rates.empty() || !demands.empty() || !drivers.empty(); }
};

// Training of the learned ordering policy (algorithm ordering-policy): every episode is one world
// driven for `steps` decision steps whose decisions the lookahead manager's rollouts label;
// episodes come in rounds of `worlds_per_round`, the first driven by the manager (behaviour
// cloning), the later ones by the policy (DAgger), and after each round the network is fitted
// to every label so far. The curriculum's lists and `layouts` draw each episode's scenario.
struct OrderingPolicyConfig {
  std::int64_t steps = 1000;          // decision steps per labelled world
  std::int64_t worlds_per_round = 4;  // episodes between two fits
  std::int64_t epochs = 20;           // passes over every label at each fit
  std::int64_t batch = 64;            // labels per gradient step
  double learning_rate = 1e-3;        // Adam
  double temperature_vs = 0.0;        // targets softmax(-(score - least) / T); 0: the best ones
  bool expected_regret = false;       // fit the expected regret instead of the cross-entropy
  std::int64_t d_model = 64, heads = 4, layers = 2, ffn = 128;  // the network (nn/ordering_net.h)
  std::string layouts;        // each episode draws one layout.layout; empty: the scenario's
  std::string demand_scales;  // ... and one demand.scale; empty: the scenario's
  std::int64_t threads = 1;   // worlds of a round labelled at once (any value: same run)

  void visit(config::Visitor& v);
  void validate() const;
  std::vector<double> demand_scale_list() const;  // parsed (ConfigError naming the key)
};

struct TrainLoopConfig {
  std::int64_t episodes = 500;         // paper
  std::int64_t seed = 1;               // training seeds; evaluation uses 1001+ by default
  std::int64_t checkpoint_every = 10;  // episodes
  bool save_replay = true;             // checkpoints hold the filled replay: exact resume
  std::int64_t threads = 1;            // LibTorch intra-op threads

  void visit(config::Visitor& v);
};

struct TrainConfig {
  Variant variant = Variant::kFull;
  std::string algorithm = kSacRwb;  // a name of experiment/algorithms.h
  sim::ScenarioConfig scenario;
  control::ControlConfig control;
  env::EnvConfig env;
  agents::SacConfig sac;
  agents::RiskConfig risk;
  agents::DqnConfig dqn;
  ManagerConfig manager;
  CurriculumConfig curriculum;
  OrderingPolicyConfig ordering_policy;
  TrainLoopConfig train;

  bool uses_risk() const { return variant != Variant::kNoRisk; }
  // The predictor's settings with the variant applied (no-bias: beta = 0).
  agents::RiskConfig risk_for_variant() const;
  // What each step of the risk predictor's history observes (risk.input), and its length.
  env::ObsConfig risk_observation() const;
  int risk_state_dim() const;

  void visit(config::Visitor& v);
  void validate() const;
};

// Defaults <- file <- --set overrides, validated. Empty path: defaults only.
TrainConfig load_train_config(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace sacrwb::experiment
