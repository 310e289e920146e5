// Double DQN (van Hasselt et al. 2016) with a target network and epsilon-greedy exploration,
// the learner of the Wang et al. go/stop baseline (docs/baselines.md). Torch; the config is
// torch-free in dqn_config.h.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "sacrwb/agents/dqn_config.h"
#include "sacrwb/agents/replay.h"
#include "sacrwb/nn/sac_nets.h"

namespace sacrwb::agents {

class Dqn {
 public:
  Dqn(std::int64_t obs_dim, std::int64_t actions, const DqnConfig& cfg, std::uint64_t seed);

  // Greedy actions for n observations, or epsilon-greedy with the agent's own RNG.
  std::vector<int> act(const float* obs, std::int64_t n, double epsilon);
  double epsilon_at(std::int64_t env_steps) const;
  // One double-DQN step on a replay batch (Huber loss); returns the loss.
  double update_from_replay();

  ReplayBuffer& replay() { return replay_; }
  Rng& rng() { return rng_; }
  std::int64_t updates() const { return updates_; }
  bool parameters_finite();

  void save(torch::serialize::OutputArchive& out, bool with_replay) const;
  void load(torch::serialize::InputArchive& in);
  // The Q-network's weights only (evaluation).
  void load_q(torch::serialize::InputArchive& in) { q_->load(in); }
  void save_q(torch::serialize::OutputArchive& out) const { q_->save(out); }

 private:
  std::int64_t obs_dim_, actions_;
  DqnConfig cfg_;
  nn::Mlp q_{nullptr}, target_{nullptr};
  std::unique_ptr<torch::optim::Adam> opt_;
  ReplayBuffer replay_;
  Rng rng_;
  std::int64_t updates_ = 0;
};

}  // namespace sacrwb::agents
