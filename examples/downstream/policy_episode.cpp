// One episode of a trained run (default: the shipped learned manager, models/safe-sac in the
// installed data folder that find_package(sacrwb) names, SACRWB_DATA_DIR) on the scenario it was
// trained on, then its metrics: a learned policy from an installed sacrwb, with LibTorch behind
// sacrwb::experiment (docs/install.md).
#include <cstdlib>
#include <iostream>
#include <string>

#include "sacrwb/control/runner.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/run_files.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/world.h"

int main(int argc, char** argv) {
  const std::string run = argc > 1 ? argv[1] : SACRWB_DATA_DIR "/models/safe-sac";
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const long long steps = argc > 3 ? std::atoll(argv[3]) : 300;
  try {
    const sacrwb::experiment::TrainConfig cfg =
        sacrwb::experiment::load_train_config(sacrwb::experiment::run_config_path(run), {});
    const auto policy = sacrwb::experiment::load_policy_controller(run, cfg);
    sacrwb::sim::World world(cfg.scenario, seed);
    sacrwb::control::EpisodeOptions options;
    options.decision_steps = steps;
    const auto result = sacrwb::control::run_episode(world, *policy, cfg.control.human, options);
    std::cout << run << ", seed " << seed << ", " << steps << " steps\n";
    std::cout.precision(17);
    for (const auto& [name, value] : result.metrics.items())
      std::cout << name << " " << value << "\n";
  } catch (const std::exception& e) {
    std::cerr << "policy_episode: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
