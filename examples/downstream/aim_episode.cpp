// One episode of the rule controller 'aim' on the built-in simulator's default scenario (the
// paper's intersection at medium demand, every vehicle automated), then its metrics, one per
// line: what a program of one's own needs of an installed sacrwb (docs/install.md).
#include <cstdlib>
#include <iostream>
#include <string>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/version.h"
#include "sacrwb/sim/world.h"

int main(int argc, char** argv) {
  // Optional: the seed, and the episode's length in decision steps (1 s each).
  const std::uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  const long long steps = argc > 2 ? std::atoll(argv[2]) : 300;

  const sacrwb::sim::ScenarioConfig scenario;  // defaults: include/sacrwb/sim/config.h
  const sacrwb::control::ControlConfig control;
  sacrwb::sim::World world(scenario, seed);
  const auto aim = sacrwb::control::make_rule_controller("aim", control);
  sacrwb::control::EpisodeOptions options;
  options.decision_steps = steps;
  const sacrwb::control::EpisodeResult result =
      sacrwb::control::run_episode(world, *aim, control.human, options);

  std::cout << "sacrwb " << sacrwb::kVersion << ", aim, seed " << seed << ", " << steps
            << " steps\n";
  std::cout.precision(17);  // every digit: the same episode prints the same numbers
  for (const auto& [name, value] : result.metrics.items())
    std::cout << name << " " << value << "\n";
  return 0;
}
