// `sacrwb report`: one self-contained HTML page of results directories (runs, compare and
// ablation outputs), with their tables, figures and configs.
#include "sacrwb/report/report.h"

#include <iostream>
#include <memory>

#include "commands.h"
#include "sacrwb/experiment/policy.h"

namespace sacrwb::cli {

Runner add_report(CLI::App& app) {
  auto opt = std::make_shared<report::ReportOptions>();
  auto no_save = std::make_shared<bool>(false), no_figures = std::make_shared<bool>(false);
  CLI::App* sub =
      app.add_subcommand("report", "Write one HTML report of run, compare or ablation directories");
  sub->add_option("dirs", opt->dirs, "Results directories (see docs/results-files.md)")->required();
  sub->add_option("--out", opt->out_path, "HTML file to write")->capture_default_str();
  sub->add_option("--title", opt->title, "Report title")->capture_default_str();
  sub->add_flag("--no-save-figures", *no_save,
                "Make missing figures in a temporary folder instead of DIR/figures");
  sub->add_flag("--no-figures", *no_figures, "Tables, summaries and configs only (no gnuplot)");
  return [opt, no_save, no_figures] {
    opt->save_figures = !*no_save;
    opt->with_figures = !*no_figures;
    opt->software_versions = experiment::software_versions();
    std::cout << report::write_report(*opt) << "\n";
    return kExitOk;
  };
}

}  // namespace sacrwb::cli
