// The files of a training run's directory (docs/results-files.md), named once, and the one
// check that a directory is a run: every command that reads a run (eval, replay, analyze,
// export, compare's runs) opens it here.
#pragma once

#include <string>

namespace sacrwb::experiment {

inline constexpr const char* kConfigFile = "config.toml";
inline constexpr const char* kMetricsFile = "metrics.csv";
inline constexpr const char* kCheckpointFile = "checkpoint.pt";
// The actor that `export --format safetensors` writes.
inline constexpr const char* kSafetensorsFile = "policy.safetensors";

// The path of run_dir's config.toml. Throws ConfigError for `key` when there is none:
// "FLAG: RUN_DIR is not a run directory (no config.toml)", without "FLAG: " when flag is empty.
std::string run_config_path(const std::string& run_dir, const std::string& key = "",
                            const std::string& flag = "--run");

}  // namespace sacrwb::experiment
