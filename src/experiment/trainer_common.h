// Pieces shared by the SAC and Wang training loops: the training environment
// (experiment/training_env.h), the run directory a training process writes, and the per-episode
// sums behind each metrics.csv row.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "process_group.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/experiment/training_env.h"

namespace sacrwb::experiment {

// A training process's place in its run: the resolved config (rank 0 reads or checks it and
// hands it to the other ranks), its rank and the files it writes.
struct RunSetup {
  std::unique_ptr<ProcessGroup> group;  // null in a single process
  int rank = 0, world = 1;
  bool lead() const { return rank == 0; }
  TrainConfig cfg;
  std::filesystem::path dir, checkpoint, metrics;
  // --resume with a checkpoint: continue from it. A single-process run killed before its first
  // checkpoint has none: it starts over from its saved config.
  bool restore = false;
};

// Joins the process group (when distributed), then loads, checks and writes the run's config
// (rank 0) or receives it (the other ranks). Throws Error / ConfigError on bad input.
RunSetup open_run(const TrainOptions& o);

// The built-in training loops (experiment/algorithms.h): SAC-RWB and the learned manager
// (trainer.cpp), Wang's DQN (wang_trainer.cpp).
TrainSummary train_sac(RunSetup& run, const TrainOptions& options);
TrainSummary train_wang(const RunSetup& run, const TrainOptions& options);

}  // namespace sacrwb::experiment
