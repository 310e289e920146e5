// `sacrwb train`: the training loop of paper Algorithm 1 as corrected by docs/training.md
// (synchronous learner, bootstrapping at truncation), the risk predictor trained beside the
// policy; `algorithm = "wang"` trains Wang's DQN instead. Torch-free interface; the loops live
// in trainer.cpp and wang_trainer.cpp.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sacrwb/experiment/distributed.h"
#include "sacrwb/sim/config.h"

namespace sacrwb::experiment {

struct TrainOptions {
  std::string config_path;
  std::string out_dir;
  std::vector<std::string> overrides;
  std::optional<std::int64_t> seed;
  std::optional<std::int64_t> threads;
  bool resume = false;
  bool quiet = false;                                     // no progress output (tests)
  sim::BackendKind backend = sim::BackendKind::kBuiltin;  // episodes in SUMO, or built-in
  DistributedOptions dist;  // data-parallel over ranks (docs/distributed.md)
};

struct TrainSummary {
  std::int64_t episodes = 0, env_steps = 0, updates = 0;
  double wall_s = 0;
};

// Trains, writing config.toml, metrics.csv and checkpoint.pt into out_dir. Throws Error /
// ConfigError with a clear message on bad input, a corrupt checkpoint or divergence.
TrainSummary train(const TrainOptions& options);

}  // namespace sacrwb::experiment
