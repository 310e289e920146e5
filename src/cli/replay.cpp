// `sacrwb replay`: one episode of a trained run or a rule controller as a self-contained HTML
// page that animates it (docs/replay.md).
#include "sacrwb/experiment/replay.h"

#include <iostream>
#include <memory>

#include "commands.h"
#include "sacrwb/control/controller.h"

namespace sacrwb::cli {

Runner add_replay(CLI::App& app) {
  auto opt = std::make_shared<experiment::ReplayOptions>();
  auto out_path = std::make_shared<std::string>();
  CLI::App* sub =
      app.add_subcommand("replay", "Write an HTML page that animates one episode on a canvas");
  sub->add_option("--run", opt->run_dir, "Run directory of a trained policy")
      ->transform(input_path);
  sub->add_option("--controller", opt->controller,
                  "Rule controller: " + control::rule_controller_list(" | "));
  sub->add_option("--demand", opt->demand,
                  "low | medium | high | ramp | none | FILE.csv (default: config, medium)")
      ->transform(demand_input);
  sub->add_option("--layout", opt->layout, "dedicated | shared (default: config, dedicated)");
  sub->add_option("--config", opt->config_path, "TOML config file (with --controller)");
  sub->add_option("--set", opt->overrides, "Override a config key: section.key=value");
  sub->add_option("--seed", opt->seed, "Random seed (as `simulate --seed`)")
      ->capture_default_str()
      ->check(seed_range());
  sub->add_option("--steps", opt->steps, "Decision steps (1 s each by default)")
      ->capture_default_str()
      ->check(integer_in(1, kMaxDecisionSteps));
  sub->add_option("--max-mb", opt->max_page_mb,
                  "Refuse to write a page larger than this, MB (warns above " +
                      std::to_string(static_cast<int>(experiment::kReplayWarnMb)) + " MB)")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--out", *out_path, "The HTML page to write")->required();
  return [opt, out_path] {
    const std::size_t bytes = experiment::write_replay(*opt, *out_path);
    std::cout << "replay of " << (opt->run_dir.empty() ? opt->controller : opt->run_dir) << ", "
              << opt->steps << " steps, seed " << opt->seed << ": " << *out_path << " ("
              << (bytes + 500) / 1000
              << " kB); open it in a browser, add #t=SECONDS to start paused at a time\n";
    return kExitOk;
  };
}

}  // namespace sacrwb::cli
