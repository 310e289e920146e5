// Double DQN settings for the Wang et al. baseline, torch-free.
#pragma once

#include <cstdint>

#include "sacrwb/core/config.h"

namespace sacrwb::agents {

struct DqnConfig {
  std::int64_t hidden = 256;
  double lr = 5e-4;
  double gamma = 0.99;
  std::int64_t batch = 128;
  std::int64_t replay_capacity = 200000;
  std::int64_t warmup_steps = 1000;  // env steps of random actions first
  double epsilon_start = 1.0, epsilon_end = 0.05;
  std::int64_t epsilon_decay_steps = 10000;  // env steps from start to end, linear
  std::int64_t target_every = 250;           // updates between target-network copies
  double updates_per_step = 0.25;

  void visit(config::Visitor& v);
};

}  // namespace sacrwb::agents
