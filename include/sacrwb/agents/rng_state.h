// Rng state as a tensor, so checkpoints (torch archives) carry every RNG stream of a run.
#pragma once

#include <torch/torch.h>

#include "sacrwb/core/rng.h"

namespace sacrwb::agents {

inline torch::Tensor rng_to_tensor(const Rng& r) {
  torch::Tensor t = torch::empty({4}, torch::kInt64);
  for (int i = 0; i < 4; ++i)
    t.data_ptr<std::int64_t>()[i] = static_cast<std::int64_t>(r.state()[i]);
  return t;
}

inline Rng rng_from_tensor(const torch::Tensor& t) {
  Rng::State s{};
  for (int i = 0; i < 4; ++i) s[i] = static_cast<std::uint64_t>(t.data_ptr<std::int64_t>()[i]);
  Rng r;
  r.set_state(s);
  return r;
}

}  // namespace sacrwb::agents
