// Run checkpoints (torch archives): written atomically (temp file, then rename), read with a
// clear error, and the trained networks they hold.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>

#include "sacrwb/experiment/train_config.h"

namespace sacrwb::agents {
class Dqn;
class Sac;
}  // namespace sacrwb::agents

namespace sacrwb::experiment {

inline constexpr const char* kCheckpointFile = "checkpoint.pt";
inline constexpr const char* kConfigFile = "config.toml";
inline constexpr const char* kMetricsFile = "metrics.csv";
inline constexpr std::int64_t kCheckpointVersion = 1;

void save_archive_atomically(torch::serialize::OutputArchive& archive, const std::string& path);
// Throws Error naming the file when it is missing or not a sacrwb checkpoint.
void load_archive(torch::serialize::InputArchive& archive, const std::string& path);

// The trained networks of a run's checkpoint (full or exported) for evaluation, with a replay
// too small to matter. Throws Error naming run_dir when the checkpoint lacks them or does not
// match the run's config.
std::unique_ptr<agents::Dqn> load_q_network(torch::serialize::InputArchive& in,
                                            const std::string& run_dir, const TrainConfig& cfg);
std::unique_ptr<agents::Sac> load_actor(torch::serialize::InputArchive& in,
                                        const std::string& run_dir, const TrainConfig& cfg);

}  // namespace sacrwb::experiment
