// The learned algorithms, by the value of the config's `algorithm` key, as the rule controllers
// are by their names (src/control/registry.cpp): how one trains and resumes, how a trained run
// of it drives in `eval`, `compare` and `replay`, and what `export` keeps of it. The built-in
// ones are the table of src/experiment/algorithms.cpp; docs/adding-a-controller.md shows how to
// add one. Torch-free: the config reads the names without LibTorch.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {

struct RunSetup;  // a training process's run (src/experiment/trainer_common.h)

struct LearnedAlgorithm {
  std::string name;                      // the value of `algorithm`
  std::string help;                      // one line, in the help of `algorithm`
  std::string holds = "its own policy";  // what its checkpoint holds, in words (for errors)
  // Trains the opened run, or continues it (run.restore): rows of metrics.csv, checkpoint.pt.
  std::function<TrainSummary(RunSetup& run, const TrainOptions& options)> train;
  // A trained run (full or exported) as a controller. Throws InputError naming the run when
  // its checkpoint is missing, corrupt or does not match its config.
  std::function<std::unique_ptr<control::Controller>(const std::string& run_dir,
                                                     const TrainConfig& cfg)>
      controller;
  // Writes the evaluation-only checkpoint of `sacrwb export` to `path`; empty: no export.
  std::function<void(const std::string& run_dir, const TrainConfig& cfg, const std::string& path)>
      export_checkpoint;
  // Checks of a config naming it beyond TrainConfig::validate's (ConfigError naming the key).
  std::function<void(const TrainConfig& cfg)> validate;
  bool sac_actor = false;    // its checkpoint holds a SAC actor: Python's policies, safetensors
  bool distributed = false;  // trains data-parallel over ranks (docs/distributed.md)
  bool network = false;      // trains on a grid of intersections
};

// The algorithm named `name`; ConfigError on key `algorithm` listing the names otherwise.
const LearnedAlgorithm& learned_algorithm(const std::string& name);
// Every name, the built-in ones first.
std::vector<std::string> learned_algorithm_names();
// Adds an algorithm beside the built-in ones (a test's, a plugin's); Error when its name is
// taken or it cannot train or drive.
void register_learned_algorithm(LearnedAlgorithm algorithm);

}  // namespace sacrwb::experiment
