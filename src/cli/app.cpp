#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>

#include "commands.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/version.h"

namespace sacrwb::cli {

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        long long v = 0;
        const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || p != text.data() + text.size() || v < lo || v > hi)
          return "'" + text + "' is not an integer in " + range;
        return "";
      },
      "INT in " + range);
}

CLI::Validator seed_range() { return integer_in(0, std::numeric_limits<long long>::max()); }

CLI::Validator positive_seconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v <= 0)
          return "'" + text + "' is not a finite number of seconds > 0";
        return "";
      },
      "SECONDS > 0");
}

int main_entry(int argc, char** argv) {
  CLI::App app{"sacrwb: risk-aware Soft Actor-Critic for unsignalized intersections"};
  app.set_version_flag("--version", std::string("sacrwb ") + kVersion);
  app.require_subcommand(1);
  const Runner simulate = add_simulate(app);
  const Runner config = add_config(app);
  const Runner train = add_train(app);
  const Runner eval = add_eval(app);
  const Runner export_model = add_export(app);
  const Runner analyze = add_analyze(app);
  const Runner compare = add_compare(app);
  const Runner crosscheck = add_crosscheck(app);
  const Runner ablate = add_ablate(app);
  const Runner report = add_report(app);
  const Runner replay = add_replay(app);
  const Runner launch = add_launch(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "sacrwb: error: " << e.what() << "\n";
    return kExitUsage;
  }
  try {
    if (app.got_subcommand("simulate")) return simulate();
    if (app.got_subcommand("config")) return config();
    if (app.got_subcommand("train")) return train();
    if (app.got_subcommand("eval")) return eval();
    if (app.got_subcommand("export")) return export_model();
    if (app.got_subcommand("analyze")) return analyze();
    if (app.got_subcommand("compare")) return compare();
    if (app.got_subcommand("crosscheck")) return crosscheck();
    if (app.got_subcommand("ablate")) return ablate();
    if (app.got_subcommand("report")) return report();
    if (app.got_subcommand("replay")) return replay();
    if (app.got_subcommand("launch")) return launch();
  } catch (const InputError& e) {
    std::cerr << "sacrwb: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "sacrwb: error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitUsage;
}

}  // namespace sacrwb::cli
