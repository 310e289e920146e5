// Soft Actor-Critic (Haarnoja et al. 2018) as docs/training.md specifies: twin critics with
// Polyak-averaged targets, y = r + gamma (1 - terminated)(min Q'(s', a') - alpha log pi(a'|s')),
// automatic temperature toward the target entropy, batched action selection for all agents.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "sacrwb/agents/collective.h"
#include "sacrwb/agents/replay.h"
#include "sacrwb/agents/sac_config.h"
#include "sacrwb/nn/sac_nets.h"

namespace sacrwb::agents {

struct SacLosses {
  double critic = 0, actor = 0, alpha_loss = 0, alpha = 0, entropy = 0;
};

// The soft Bellman target for a batch (exposed for tests).
torch::Tensor soft_target(const torch::Tensor& reward, const torch::Tensor& terminated,
                          const torch::Tensor& q1_next, const torch::Tensor& q2_next,
                          const torch::Tensor& log_prob_next, double alpha, double gamma);

class Sac {
 public:
  Sac(std::int64_t obs_dim, const SacConfig& cfg, std::uint64_t seed);

  // One action in [-1, 1] per row of obs (n x obs_dim, row-major), in one forward pass.
  std::vector<float> act(const float* obs, std::int64_t n, bool deterministic);
  // The same with the exploration noise given: one standard normal draw per row.
  std::vector<float> act_with_noise(const float* obs, std::int64_t n, const float* noise);
  SacLosses update(const Batch& batch);
  // Samples a batch from the replay with the agent's own RNG and updates once.
  SacLosses update_from_replay();

  ReplayBuffer& replay() { return replay_; }
  const ReplayBuffer& replay() const { return replay_; }
  Rng& rng() { return rng_; }
  double alpha() const;
  std::int64_t updates() const { return updates_; }
  std::int64_t obs_dim() const { return obs_dim_; }
  const SacConfig& config() const { return cfg_; }
  nn::SquashedGaussianActor& actor() { return actor_; }
  nn::TwinCritic& critic() { return critic_; }
  nn::TwinCritic& target_critic() { return target_; }

  // Data-parallel training: gradients are averaged over `c`'s ranks before every optimiser
  // step (null: a single process). Call broadcast_parameters() once after setting it.
  void set_collective(Collective* c) { collective_ = c; }
  // Rank 0's networks and temperature on every rank.
  void broadcast_parameters();

  // True when every parameter is finite.
  bool parameters_finite();

  // Weights, optimisers, temperature, RNG states, counters; the replay when asked.
  void save(torch::serialize::OutputArchive& out, bool with_replay) const;
  void load(torch::serialize::InputArchive& in);
  // Weights of the actor only (what evaluation needs).
  void load_actor(torch::serialize::InputArchive& in);
  // Only what load_actor reads: the policy network (an exported, evaluation-only model).
  void save_actor(torch::serialize::OutputArchive& out) const;

 private:
  std::int64_t obs_dim_;
  SacConfig cfg_;
  nn::SquashedGaussianActor actor_{nullptr};
  nn::TwinCritic critic_{nullptr}, target_{nullptr};
  torch::Tensor log_alpha_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_, alpha_opt_;
  ReplayBuffer replay_;
  Rng rng_;            // replay sampling
  at::Generator gen_;  // exploration noise
  std::int64_t updates_ = 0;
  Collective* collective_ = nullptr;
};

}  // namespace sacrwb::agents
