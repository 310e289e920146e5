// Soft Actor-Critic hyper-parameters (docs/training.md; paper section IV-A), torch-free so
// configs can be read by layers that do not link LibTorch.
#pragma once

#include <cstdint>

#include "sacrwb/core/config.h"

namespace sacrwb::agents {

struct SacConfig {
  std::int64_t hidden = 256;  // two hidden layers of this width, ReLU (paper)
  double actor_lr = 3e-4;     // paper
  double critic_lr = 4e-4;    // paper
  double alpha_lr = 3e-4;
  double initial_alpha = 0.12;   // paper
  bool auto_alpha = true;        // tune the temperature toward the target entropy
  double target_entropy = -1.0;  // -|A|
  double gamma = 0.99;
  double tau = 0.005;                      // Polyak rate of the target critics
  std::int64_t batch = 256;                // paper
  std::int64_t replay_capacity = 1000000;  // paper
  std::int64_t warmup_steps = 2000;        // env steps of uniform random actions first
  double updates_per_step = 0.25;          // SAC updates per env (decision) step
  // 0: every agent draws its own exploration noise each decision (SAC). N > 0: the agents of
  // one intersection share one draw, held for N decisions, so that a reward shared by them
  // shows what a common shift of their actions does.
  std::int64_t shared_noise_steps = 0;
  double log_std_min = -20.0, log_std_max = 2.0;

  void visit(config::Visitor& v);
};

}  // namespace sacrwb::agents
