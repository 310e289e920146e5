// `sacrwb analyze attention|sensitivity|risk-eval --run RUN_DIR`.
#include "sacrwb/experiment/analyze.h"

#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "commands.h"
#include "output.h"
#include "sacrwb/core/error.h"

namespace sacrwb::cli {

constexpr long long kMaxSweepPoints = 1001;  // points of a sensitivity sweep
constexpr long long kMaxResamples = 1000;    // futures per decisive candidate of risk-eval

namespace {

struct AnalyzeArgs {
  std::string run;
  std::int64_t sample = -1;
  std::int64_t points = 13;
  experiment::RiskEvalOptions eval;
  std::string format = "table";
};

CLI::App* add_attention(CLI::App* sub, AnalyzeArgs* a) {
  CLI::App* att = sub->add_subcommand("attention", "Attention maps of one stored risk sequence");
  att->add_option("--run", a->run, "Run directory")->transform(input_path)->required();
  att->add_option("--sample", a->sample,
                  "Index of the stored risk sequence (default: the first with a full history)")
      ->check(integer_in(0, std::numeric_limits<long long>::max()));
  return att;
}

void add_sensitivity(CLI::App* sub, AnalyzeArgs* a) {
  CLI::App* sens = sub->add_subcommand("sensitivity", "Risk as the last action sweeps -3..3 m/s^2");
  sens->add_option("--run", a->run, "Run directory")->transform(input_path)->required();
  sens->add_option("--points", a->points, "Points of the sweep")
      ->capture_default_str()
      ->check(integer_in(2, kMaxSweepPoints));
}

CLI::App* add_risk_eval(CLI::App* sub, AnalyzeArgs* a) {
  CLI::App* ev = sub->add_subcommand(
      "risk-eval",
      "Ground truth for the predictor: branch held-out decision points over every candidate "
      "action and score P against the simulated outcomes (docs/risk-eval.md)");
  ev->add_option("--run", a->run, "Run directory")->transform(input_path)->required();
  ev->add_option("--episodes", a->eval.episodes, "Held-out episodes")
      ->capture_default_str()
      ->check(integer_in(1, kMaxEvalEpisodes));
  ev->add_option("--steps", a->eval.steps, "Decision steps per episode (0: the run's)")
      ->capture_default_str()
      ->check(integer_in(0, kMaxDecisionSteps));
  ev->add_option("--seed", a->eval.seed, "Held-out seeds derive from this")
      ->capture_default_str()
      ->check(seed_range());
  ev->add_option("--branch-every", a->eval.branch_every,
                 "Mean decision steps between branched situations")
      ->capture_default_str();
  ev->add_option("--points", a->eval.points, "Points of the sensitivity sweep")
      ->capture_default_str()
      ->check(integer_in(2, kMaxSweepPoints));
  ev->add_option("--resamples", a->eval.resamples,
                 "Branches of each decisive candidate in other futures, for the oracle's bound "
                 "(0: none)")
      ->capture_default_str()
      ->check(integer_in(0, kMaxResamples));
  ev->add_option("--resample-speed-sd", a->eval.resample_speed_sd_mps,
                 "With --resamples: every other vehicle's speed also drawn with this deviation "
                 "(m/s)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  ev->add_option("--out", a->eval.out_dir, "Output directory (default: RUN/analysis)");
  ev->add_option("--format", a->format, "table | json")->capture_default_str();
  return ev;
}

int run_risk_eval(const AnalyzeArgs& a) {
  if (a.format != "table" && a.format != "json")
    throw ConfigError("", "", "--format: '" + a.format + "' is not allowed; allowed: table, json");
  const auto r = experiment::analyze_risk_eval(a.run, a.eval);
  if (a.format == "json") {
    std::cout << to_json({{"auc", r.auc},
                          {"safe_ranked_lower", r.safe_ranked_lower},
                          {"ece", r.ece},
                          {"decisive_situations", static_cast<double>(r.decisive_situations)}},
                         {})
              << "\n";
    return kExitOk;
  }
  std::cout << "settings: " << r.episodes << " held-out episodes (seed " << a.eval.seed << ", "
            << (a.eval.steps ? std::to_string(a.eval.steps) : std::string("run's"))
            << " steps), a branch every " << format_number(a.eval.branch_every)
            << " decision steps, " << r.candidates
            << " candidate actions, no post-hoc calibration\n";
  std::vector<std::pair<std::string, double>> rows = {
      {"auc", r.auc},
      {"safe_ranked_lower", r.safe_ranked_lower},
      {"ece", r.ece},
      {"decisive_situations", static_cast<double>(r.decisive_situations)},
      {"branched_situations", static_cast<double>(r.situations)},
      {"auc_all_situations", r.auc_all},
      {"unseen_partner_share", r.unseen_partner_share},
      {"stopped_in_box_share", r.stopped_in_box_share}};
  if (a.eval.resamples > 0) {
    rows.push_back({"oracle_auc", r.oracle_auc});
    rows.push_back({"oracle_safe_ranked_lower", r.oracle_safe_ranked_lower});
    rows.push_back({"outcome_agreement", r.outcome_agreement});
  }
  print_table(std::cout, {"value"}, {rows});
  std::cout << "wrote " << r.json_path << ", " << r.reliability_path << " and "
            << r.sensitivity_path << "\n";
  return kExitOk;
}

int run_attention(const AnalyzeArgs& a) {
  const auto r = experiment::analyze_attention(a.run, a.sample);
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

int run_sensitivity(const AnalyzeArgs& a) {
  const auto r = experiment::analyze_sensitivity(a.run, a.points);
  std::cout << "riskiest stored situation at least 15 m before the line, last action swept:\n";
  for (const auto& [acc, p] : r.curve)
    std::cout << "  " << format_number(acc) << " m/s^2 -> " << format_number(p) << "\n";
  std::cout << "risk at -3 m/s^2: " << format_number(r.curve.front().second)
            << ", at +3 m/s^2: " << format_number(r.curve.back().second) << "; wrote " << r.path
            << "\n";
  return kExitOk;
}

}  // namespace

Runner add_analyze(CLI::App& app) {
  auto a = std::make_shared<AnalyzeArgs>();
  CLI::App* sub = app.add_subcommand("analyze", "Inspect a trained run's risk predictor");
  sub->require_subcommand(1);
  CLI::App* att = add_attention(sub, a.get());
  add_sensitivity(sub, a.get());
  CLI::App* ev = add_risk_eval(sub, a.get());
  return [a, att, ev] {
    if (ev->parsed()) return run_risk_eval(*a);
    if (att->parsed()) return run_attention(*a);
    return run_sensitivity(*a);
  };
}

}  // namespace sacrwb::cli
