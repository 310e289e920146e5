// A trained SAC policy as a controller (torch-free interface): deterministic actions tanh(mean)
// for every controlled vehicle in the control zone, in one batched forward pass per decision.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {

// Loads RUN_DIR/checkpoint.pt for the run's config. Throws Error when the checkpoint is
// missing, corrupt or does not match the config.
std::unique_ptr<control::Controller> load_policy_controller(const std::string& run_dir,
                                                            const TrainConfig& cfg);

// A trained SAC run's actor as a plain function (the Python module's load_policy): n x obs_dim
// observations -> n actions in [-1, 1], the deterministic tanh(mean) a learned controller
// applies before its shield or safety layer. Throws InputError for a run without an actor (Wang's
// go/stop network, safe-sac's fixed ablation) and as load_policy_controller otherwise.
struct PolicyFunction {
  int obs_dim = 0;
  std::function<std::vector<float>(const float* obs, std::int64_t n)> act;
};
PolicyFunction load_policy_function(const std::string& run_dir, const TrainConfig& cfg);

// Writes an evaluation-only copy of a trained run into out_dir: config.toml, metrics.csv and
// a checkpoint with the policy network alone (no critics, optimisers, predictor or replay),
// which `eval`, `compare` and `replay` read like the full one. `overrides` (section.key=value)
// change the exported config.toml, not the run's: the setting a model ships with (a safety
// margin, say) when it differs from the one it trained with; an override of the policy itself
// (its algorithm, observation, networks or action) is refused. Returns the checkpoint's size.
std::uintmax_t export_policy(const std::string& run_dir, const std::string& out_dir,
                             const std::vector<std::string>& overrides = {});
// The same for a Python stack: out_dir/policy.safetensors holds the SAC actor's weights by name
// (F32), the architecture and the run's config in its metadata (docs/python.md; the numpy
// reader and forward pass: python/sacrwb_numpy.py), next to config.toml and metrics.csv.
// Throws InputError for a run without an actor. Returns the file's size.
std::uintmax_t export_safetensors(const std::string& run_dir, const std::string& out_dir,
                                  const std::vector<std::string>& overrides = {});

// Warns on stderr when LibTorch computes on the reference BLAS (about 4x slower than
// OpenBLAS, docs/architecture.md). Returns the BLAS library found, or "".
std::string check_blas(bool warn = true);

// One "name: version" line each for LibTorch, the compiler and the BLAS in use, for the
// software table of the report (report::ReportOptions::software_versions).
std::string software_versions();

}  // namespace sacrwb::experiment

namespace sacrwb::experiment {
// Sets LibTorch's intra-op threads (docs/architecture.md: default 1 per process).
void set_torch_threads(int threads);
}  // namespace sacrwb::experiment
