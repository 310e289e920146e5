// The learned ordering policy as a learned algorithm (experiment/algorithms.h): its training
// loop, a trained run as a controller, its export and its config checks (ordering_trainer.cpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ordering_policy.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {

struct RunSetup;

TrainSummary train_ordering_policy(RunSetup& run, const TrainOptions& options);
// RUN_DIR/checkpoint.pt (full or exported) as the ordering policy's controller; InputError
// naming the file when it is missing or not such a policy.
std::unique_ptr<control::Controller> load_ordering_controller(const std::string& run_dir,
                                                              const TrainConfig& cfg);
// The network alone, as `sacrwb export` writes it.
void export_ordering_policy(const std::string& run_dir, const TrainConfig& cfg,
                            const std::string& path);
// A training run's checkpoint as it was saved: its network and every label so far (InputError
// naming the file when it is not such a checkpoint).
struct OrderingRunState {
  OrderingPolicy policy;
  std::vector<OrderingLabel> labels;
};
OrderingRunState read_ordering_run(const std::string& run_dir);
// ConfigError naming the key of what the algorithm does not train with.
void validate_ordering_policy(const TrainConfig& cfg);

}  // namespace sacrwb::experiment
