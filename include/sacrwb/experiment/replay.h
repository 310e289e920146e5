// `sacrwb replay`: one episode of a trained run or a rule controller recorded at every
// decision step and written as the page of report/replay_page.h, which animates it on a
// canvas. Torch-free interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/report/replay_page.h"

namespace sacrwb::experiment {

struct ReplayOptions {
  std::string run_dir;                 // a trained run (config.toml + checkpoint.pt), or
  std::string controller;              // a registered rule controller (control/controller.h)
  std::string config_path;             // TOML config (with controller only: a run has its own)
  std::vector<std::string> overrides;  // section.key=value
  std::string demand;                  // empty: the config's
  std::string layout;                  // empty: the config's
  std::uint64_t seed = 1;
  std::int64_t steps = 300;  // decision steps
};

// Runs the episode. Throws ConfigError for bad options (unknown controller, both or neither of
// run and controller, steps < 1, unknown layout or demand) and Error for an unreadable run.
report::Replay record_replay(const ReplayOptions& options);

// Records the episode and writes the page to out_path; returns its size in bytes. Throws
// ConfigError when out_path cannot be written.
std::size_t write_replay(const ReplayOptions& options, const std::string& out_path);

}  // namespace sacrwb::experiment
