// `sacrwb analyze attention|sensitivity|risk-eval --run RUN_DIR`.
#include "sacrwb/experiment/analyze.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>

#include "commands.h"
#include "output.h"
#include "sacrwb/core/error.h"

namespace sacrwb::cli {

constexpr long long kMaxSweepPoints = 1001;  // points of a sensitivity sweep
constexpr long long kMaxResamples = 1000;    // futures per decisive candidate of risk-eval
constexpr long long kMaxBootstrap = 100000;  // bootstrap draws of risk-eval's intervals
constexpr long long kMaxFitSteps = 1000000;  // batches of risk-eval's fit-on-half ceiling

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
  ev->add_flag("--kinematic", a->eval.kinematic,
               "Also rank the candidates by a kinematic scorer that knows the present exactly "
               "(docs/risk-eval.md)");
  ev->add_option("--fit-half", a->eval.fit_half_steps,
                 "The ceiling of fitting: train a fresh predictor this many batches on the "
                 "decisive situations of the even held-out episodes, judge it on the odd ones "
                 "(0: none)")
      ->capture_default_str()
      ->check(integer_in(0, kMaxFitSteps));
  ev->add_option("--bootstrap", a->eval.bootstrap,
                 "Bootstrap draws of whole held-out episodes for the 95 % intervals (0: none)")
      ->capture_default_str()
      ->check(integer_in(0, kMaxBootstrap));
  ev->add_option("--out", a->eval.out_dir, "Output directory (default: RUN/analysis)");
  ev->add_option("--format", a->format, "table | json")->capture_default_str();
  return ev;
}

// "0.648 [0.612, 0.683]": a measure and its interval (the value alone without one).
std::string with_interval(double v, const experiment::Interval& ci) {
  std::string s = format_number(v);
  if (std::isfinite(ci.lo)) s += " [" + format_number(ci.lo) + ", " + format_number(ci.hi) + "]";
  return s;
}

// The predictor's ranking beside the chance baselines' and the oracle's.
void print_ranking(std::ostream& out, const experiment::RiskEvalReport& r,
                   const experiment::RiskEvalOptions& o) {
  out << "\nranking the candidates of the " << r.decisive_situations << " decisive situations";
  if (o.bootstrap > 0)
    out << " (95 % intervals: " << o.bootstrap << " bootstrap draws of whole episodes)";
  out << ":\n";
  const experiment::Interval none{std::nan(""), std::nan("")};
  std::vector<std::array<std::string, 4>> rows = {
      {"predictor", with_interval(r.safe_ranked_lower, r.safe_ranked_lower_ci),
       with_interval(r.within_auc, r.within_auc_ci), with_interval(r.auc, r.auc_ci)}};
  for (const auto& b : r.scorers)
    rows.push_back({b.name, with_interval(b.safe_ranked_lower, b.safe_ranked_lower_ci),
                    with_interval(b.within_auc, b.within_auc_ci), with_interval(b.auc, b.auc_ci)});
  if (o.resamples > 0)
    rows.push_back({"oracle", with_interval(r.oracle_safe_ranked_lower, none),
                    with_interval(r.oracle_within_auc, none), with_interval(r.oracle_auc, none)});
  std::array<std::size_t, 4> w = {6, 17, 10, 10};
  for (const auto& row : rows)
    for (std::size_t c = 0; c < w.size(); ++c) w[c] = std::max(w[c], row[c].size());
  auto line = [&](const std::array<std::string, 4>& row) {
    out << std::left << std::setw(static_cast<int>(w[0])) << row[0];
    for (std::size_t c = 1; c < w.size(); ++c)
      out << "  " << std::left << std::setw(static_cast<int>(w[c])) << row[c];
    out << "\n";
  };
  line({"scorer", "safe_ranked_lower", "within_auc", "auc"});
  for (const auto& row : rows) line(row);
  if (o.fit_half_steps > 0)
    out << "fit_on_half: fitted on " << r.fit_half_situations
        << " situations of the even episodes (its auc there " << format_number(r.fit_half_train_auc)
        << "), judged on the " << r.fit_half_test_situations << " of the odd ones\n";
}

int run_risk_eval(const AnalyzeArgs& a) {
  if (a.format != "table" && a.format != "json")
    throw ConfigError("", "", "--format: '" + a.format + "' is not allowed; allowed: table, json");
  const auto r = experiment::analyze_risk_eval(a.run, a.eval);
  if (a.format == "json") {
    std::cout << to_json(experiment::risk_eval_numbers(r), {}) << "\n";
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
  print_ranking(std::cout, r, a.eval);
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
