// Analyses of a trained run's risk predictor (paper section IV-E), torch-free interface:
// the attention maps of one stored sequence and the risk as the last action is swept.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/experiment/risk_ranking.h"

namespace sacrwb::experiment {

struct AttentionReport {
  std::string out_dir;
  std::int64_t sample = 0, valid_steps = 0, layers = 0, heads = 0;
  double risk = 0;
  // Mean weight the last query gives each key, per layer (averaged over heads).
  std::vector<std::vector<double>> last_query_weights;
};

// Writes RUN/analysis/attention_l{L}_h{H}_{raw,bias,biased,weights}.csv (N x N, row = query)
// for stored risk sequence `sample` (< 0: the first one with a full history).
AttentionReport analyze_attention(const std::string& run_dir, std::int64_t sample);

struct SensitivityReport {
  std::string path;
  std::vector<std::pair<double, double>> curve;  // (last acceleration m/s^2, P(collision))
};

// Takes the stored risk sequence the predictor rates riskiest among those where the ego is
// still at least 15 m before the line (any, if none is), sweeps its last action from -3 to
// +3 m/s^2 and writes RUN/analysis/sensitivity.csv.
SensitivityReport analyze_sensitivity(const std::string& run_dir, std::int64_t points = 13);

// ---- Ground-truth evaluation of the predictor (docs/risk-eval.md) ----------------------------

// ROC AUC of scores p against labels y (1 = collision): the probability that a random positive
// scores above a random negative, ties counting half. NaN when either class is empty.
double roc_auc(const std::vector<float>& p, const std::vector<char>& y);

struct ReliabilityBin {
  double lo = 0, hi = 0;  // [lo, hi), the last bin closed
  std::int64_t count = 0;
  double mean_p = 0, collision_share = 0;  // 0 when empty
};
// `bins` equal-width bins of [0, 1] and the expected calibration error over them:
// sum over bins of count / n * |mean_p - collision_share|.
struct Reliability {
  std::vector<ReliabilityBin> bins;
  double ece = 0;
};
Reliability reliability(const std::vector<float>& p, const std::vector<char>& y, int bins = 10);

struct RiskEvalOptions {
  std::int64_t episodes = 20;  // held-out episodes
  std::int64_t steps = 0;      // decision steps per episode (0: the run's episode length)
  std::uint64_t seed = 7001;   // held-out seeds derive from this (training uses the run's seed)
  double branch_every = 1.0;   // mean decision steps between branched situations
  std::int64_t points = 13;    // of the sensitivity sweep
  // Branches of each decisive (situation, candidate) from the same present with another future
  // (with_resampled_future): 0 skips the oracle below.
  std::int64_t resamples = 0;
  // ... and every other vehicle's speed known only to this deviation (m/s; 0: exactly).
  double resample_speed_sd_mps = 0.0;
  // Bootstrap draws of whole held-out episodes for the 95 % intervals (0: none).
  std::int64_t bootstrap = 1000;
  // Also score every candidate with kinematic_scores (risk_ranking.h).
  bool kinematic = false;
  // The ceiling of fitting: this many balanced batches of a fresh predictor fitted on the
  // decisive situations of the even held-out episodes, judged on the odd ones (0: none).
  std::int64_t fit_half_steps = 0;
  std::string out_dir;   // empty: RUN/analysis
  bool progress = true;  // progress lines on stderr
};

struct RiskEvalReport {
  // The decisive situations: at least one candidate collides and at least one does not.
  double auc = 0, safe_ranked_lower = 0, ece = 0;
  std::int64_t decisive_situations = 0, situations = 0, episodes = 0, candidates = 0;
  // Context: the AUC over every branched (situation, candidate), decisive or not; and of the
  // candidates that collide, the share whose partner was out of the observation's reach
  // (beyond the control zone or not yet in the world) when the decision was taken.
  // And the share of those that are a stop inside the box rather than a contact.
  double auc_all = 0, unseen_partner_share = 0, stopped_in_box_share = 0;
  std::int64_t candidate_collisions = 0;
  // With resamples: the oracle that knows the whole present world and the policy and scores a
  // candidate by the share of resampled futures in which it collides. Its `auc` and
  // `safe_ranked_lower` over the decisive situations bound what any predictor of that present
  // can reach; `outcome_agreement` is the share of resampled outcomes equal to the label.
  double oracle_auc = std::nan(""), oracle_safe_ranked_lower = std::nan("");
  double outcome_agreement = std::nan(""), oracle_within_auc = std::nan("");
  // The mean over decisive situations of each one's AUC (its colliding candidates against its
  // safe ones): `auc` pools pairs across situations, so it also rewards a score that tracks
  // how many of a situation's candidates collide.
  double within_auc = std::nan("");
  // 95 % intervals from RiskEvalOptions::bootstrap draws of whole episodes (NaN without).
  Interval auc_ci{std::nan(""), std::nan("")}, safe_ranked_lower_ci = auc_ci,
                                               within_auc_ci = auc_ci;
  // Other scorers of the same situations: the chance baselines (chance_rules(), rules that
  // never look at the world), then, with RiskEvalOptions::kinematic, the kinematic scorer.
  struct Scorer {
    std::string name;
    double safe_ranked_lower, within_auc, auc;
    Interval safe_ranked_lower_ci, within_auc_ci, auc_ci;
  };
  std::vector<Scorer> scorers;
  // With RiskEvalOptions::fit_half_steps: the fresh predictor's pooled AUC on the situations it
  // was fitted on (the scorer "fit_on_half" holds its measures on the other half).
  double fit_half_train_auc = std::nan("");
  std::int64_t fit_half_situations = 0, fit_half_test_situations = 0;
  std::vector<ReliabilityBin> bins;
  // Over the decisive situations, the last action swept: (acc m/s^2, mean, 10th, 90th pct).
  std::vector<std::array<double, 4>> sensitivity;
  std::string reliability_path, sensitivity_path, json_path;
};

// Runs the run's policy (deterministic, no shield) on held-out seeds in the training world (a
// stop in the box counts as a collision, as in the labels), branches sampled decision points
// over the run's risk.candidates and scores each (history, candidate) with the predictor.
// Writes OUT/risk_eval.json, risk_eval_reliability.csv and risk_eval_sensitivity.csv.
RiskEvalReport analyze_risk_eval(const std::string& run_dir, const RiskEvalOptions& o);

// The report's numbers as risk_eval.json and `--format json` give them: auc, safe_ranked_lower,
// ece and decisive_situations first, then within_auc, the intervals (KEY_lo, KEY_hi), each
// other scorer's (NAME_safe_ranked_lower, NAME_within_auc, NAME_auc and their intervals) and,
// with fit_half_steps, fit_half_train_auc and the two halves' situations.
std::vector<std::pair<std::string, double>> risk_eval_numbers(const RiskEvalReport& r);

}  // namespace sacrwb::experiment
