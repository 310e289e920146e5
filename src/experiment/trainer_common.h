// Pieces shared by the SAC and Wang training loops.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sacrwb/control/human.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/demand.h"

namespace sacrwb::experiment {

// The training environment of a config: built-in worlds sharing one layout and demand
// profile, seeded per episode, with 'human' driving the vehicles the learner does not.
struct TrainingEnv {
  TrainingEnv(const TrainConfig& cfg, const std::string& backend);
  std::shared_ptr<const sim::Layout> layout;
  std::shared_ptr<const sim::DemandProfile> profile;
  control::HumanController human;
  env::Environment env;
  int obs_dim;
};

const std::vector<std::string>& metric_columns();
void write_text_atomically(const std::filesystem::path& path, const std::string& text);
// Keeps the header and the rows of the first `episodes` episodes (a resumed run rewrites
// later rows, which a crash or stop may have left behind).
void truncate_metrics(const std::filesystem::path& path, std::int64_t episodes);
TrainSummary train_wang(const TrainConfig& cfg, const TrainOptions& options);

}  // namespace sacrwb::experiment
