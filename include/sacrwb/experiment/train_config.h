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

struct TrainLoopConfig {
  std::int64_t episodes = 500;         // paper
  std::int64_t seed = 1;               // training seeds; evaluation uses 1001+ by default
  std::int64_t checkpoint_every = 10;  // episodes
  bool save_replay = true;             // checkpoints hold the filled replay: exact resume
  std::int64_t threads = 1;            // LibTorch intra-op threads

  void visit(config::Visitor& v);
};

struct TrainConfig {
  // Paper Table III: "full" (biased risk predictor), "no-bias" (beta = 0), "no-risk"
  // (lambda_risk = 0, no predictor).
  std::string variant = "full";
  // "sac": SAC-RWB (with the variant above); "wang": the Wang et al. go/stop DQN baseline.
  std::string algorithm = "sac";
  sim::ScenarioConfig scenario;
  control::ControlConfig control;
  env::EnvConfig env;
  agents::SacConfig sac;
  agents::RiskConfig risk;
  agents::DqnConfig dqn;
  TrainLoopConfig train;

  bool uses_risk() const { return variant != "no-risk"; }
  // The predictor's settings with the variant applied (no-bias: beta = 0).
  agents::RiskConfig risk_for_variant() const;

  void visit(config::Visitor& v);
  void validate() const;
};

// Defaults <- file <- --set overrides, validated. Empty path: defaults only.
TrainConfig load_train_config(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace sacrwb::experiment
