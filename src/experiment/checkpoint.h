// Reading and writing run checkpoints (torch archives), atomically: temp file then rename.
#pragma once

#include <torch/torch.h>

#include <string>

namespace sacrwb::experiment {

inline constexpr const char* kCheckpointFile = "checkpoint.pt";
inline constexpr const char* kConfigFile = "config.toml";
inline constexpr const char* kMetricsFile = "metrics.csv";
inline constexpr std::int64_t kCheckpointVersion = 1;

void save_archive_atomically(torch::serialize::OutputArchive& archive, const std::string& path);
// Throws Error naming the file when it is missing or not a sacrwb checkpoint.
void load_archive(torch::serialize::InputArchive& archive, const std::string& path);

}  // namespace sacrwb::experiment
