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

// The learner: SAC-RWB, or the Wang et al. go/stop DQN baseline.
enum class Algorithm : std::uint8_t { kSac, kWang };
inline constexpr config::EnumNames<Algorithm, 2> kAlgorithms{
    {{Algorithm::kSac, "sac"}, {Algorithm::kWang, "wang"}}};
inline const char* to_string(Algorithm a) { return config::name_of(a, kAlgorithms); }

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
  Algorithm algorithm = Algorithm::kSac;
  sim::ScenarioConfig scenario;
  control::ControlConfig control;
  env::EnvConfig env;
  agents::SacConfig sac;
  agents::RiskConfig risk;
  agents::DqnConfig dqn;
  TrainLoopConfig train;

  bool uses_risk() const { return variant != Variant::kNoRisk; }
  // The predictor's settings with the variant applied (no-bias: beta = 0).
  agents::RiskConfig risk_for_variant() const;

  void visit(config::Visitor& v);
  void validate() const;
};

// Defaults <- file <- --set overrides, validated. Empty path: defaults only.
TrainConfig load_train_config(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace sacrwb::experiment
