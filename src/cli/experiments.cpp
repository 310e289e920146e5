// `sacrwb compare` (paper Table II) and `sacrwb ablate` (paper Table III).
#include <iostream>
#include <memory>

#include "commands.h"
#include "sacrwb/experiment/ablate.h"
#include "sacrwb/experiment/compare.h"
#include "sacrwb/experiment/report.h"

namespace sacrwb::cli {

Runner add_compare(CLI::App& app) {
  auto o = std::make_shared<experiment::CompareOptions>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Evaluate every controller on the same seeds and demands (paper Table II)");
  sub->add_option("--config", o->config_path, "TOML file with a [compare] section")
      ->capture_default_str();
  sub->add_option("--out", o->out_dir, "Results directory")->required();
  sub->add_option("--set", o->overrides, "Override a key: compare.key=value");
  sub->add_option("--jobs", o->jobs, "Evaluations run side by side")->capture_default_str();
  sub->add_flag("--quiet", o->quiet, "No progress output");
  return [o] {
    const auto rows = experiment::run_compare(*o);
    const auto figures = experiment::make_figures(o->out_dir);
    std::cout << "compared " << rows.size() << " (scenario, controller) pairs; wrote " << o->out_dir
              << "/table.csv, table.md and " << figures.size() << " figures\n";
    return kExitOk;
  };
}

Runner add_ablate(CLI::App& app) {
  auto o = std::make_shared<experiment::AblateOptions>();
  CLI::App* sub = app.add_subcommand(
      "ablate", "Train and evaluate full / no-bias / no-risk on several seeds (paper Table III)");
  sub->add_option("--config", o->config_path, "TOML file with an [ablation] section")
      ->capture_default_str();
  sub->add_option("--out", o->out_dir, "Results directory")->required();
  sub->add_option("--set", o->overrides, "Override a key: ablation.key=value");
  sub->add_option("--jobs", o->jobs, "Training processes (and evaluation threads) side by side")
      ->capture_default_str();
  sub->add_flag("--quiet", o->quiet, "No progress output");
  return [o] {
    const auto s = experiment::run_ablation(*o);
    const auto figures = experiment::make_figures(o->out_dir);
    std::cout << s.table_md << "trained " << s.runs_trained << " runs, reused " << s.runs_reused
              << "; wrote " << o->out_dir << "/table.csv, table.md and " << figures.size()
              << " figures\n";
    return kExitOk;
  };
}

}  // namespace sacrwb::cli
