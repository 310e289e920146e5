// `sacrwb analyze attention|sensitivity --run RUN_DIR`.
#include "sacrwb/experiment/analyze.h"

#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.h"
#include "output.h"

namespace sacrwb::cli {

Runner add_analyze(CLI::App& app) {
  struct Args {
    std::string run;
    std::int64_t sample = -1;
    std::int64_t points = 13;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand("analyze", "Inspect a trained run's risk predictor");
  sub->require_subcommand(1);
  CLI::App* att = sub->add_subcommand("attention", "Attention maps of one stored risk sequence");
  att->add_option("--run", a->run, "Run directory")->required();
  att->add_option("--sample", a->sample,
                  "Index of the stored risk sequence (default: the first with a full history)");
  CLI::App* sens = sub->add_subcommand("sensitivity", "Risk as the last action sweeps -3..3 m/s^2");
  sens->add_option("--run", a->run, "Run directory")->required();
  sens->add_option("--points", a->points, "Points of the sweep")->capture_default_str();
  return [a, att] {
    if (att->parsed()) {
      const auto r = experiment::analyze_attention(a->run, a->sample);
      std::cout << "risk sequence " << r.sample << " (" << r.valid_steps
                << " real steps): P(collision) = " << format_number(r.risk) << "\n";
      for (std::size_t l = 0; l < r.last_query_weights.size(); ++l) {
        std::cout << "layer " << l << ", last query's mean weight per key (oldest .. current):";
        for (double w : r.last_query_weights[l]) std::cout << " " << format_number(w);
        std::cout << "\n";
      }
      std::cout << "wrote raw, bias, biased and weights matrices for " << r.layers << " layers x "
                << r.heads << " heads to " << r.out_dir << "\n";
      return kExitOk;
    }
    const auto r = experiment::analyze_sensitivity(a->run, a->points);
    std::cout << "riskiest stored situation at least 15 m before the line, last action swept:\n";
    for (const auto& [acc, p] : r.curve)
      std::cout << "  " << format_number(acc) << " m/s^2 -> " << format_number(p) << "\n";
    std::cout << "risk at -3 m/s^2: " << format_number(r.curve.front().second)
              << ", at +3 m/s^2: " << format_number(r.curve.back().second) << "; wrote " << r.path
              << "\n";
    return kExitOk;
  };
}

}  // namespace sacrwb::cli
