// How well a score ranks the candidate actions of decisive situations (docs/risk-eval.md): the
// measures of `analyze risk-eval`, the chance baselines beside them, and their intervals by
// bootstrapping whole episodes. Torch-free.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sacrwb/sim/backend.h"
#include "sacrwb/sim/layout.h"

namespace sacrwb::experiment {

// One decisive situation as the ranking measures see it.
struct RankedSituation {
  std::vector<float> score;     // per candidate; higher: riskier
  std::vector<char> collision;  // the simulated outcome per candidate (1: collides)
  std::int64_t episode = 0;     // the held-out episode it came from (the bootstrap's unit)
};

// The share of situations whose lowest-scored candidate is safe. A tie at the lowest counts as
// a pick at random among the tied (its expectation). NaN without situations.
double safe_ranked_lower(const std::vector<RankedSituation>& situations);

// The mean over situations of each one's ROC AUC (its colliding candidates against its safe
// ones, ties counting half): whether the score orders the candidates of one situation,
// whatever that situation's own risk. NaN without a situation that has both kinds.
double within_situation_auc(const std::vector<RankedSituation>& situations);

// The ROC AUC over every (situation, candidate) pair pooled (roc_auc of analyze.h).
double pooled_auc(const std::vector<RankedSituation>& situations);

// The same situations scored by a rule that knows no more than the candidates' actions (in
// [-1, 1], evenly spaced) and the policy's own action in each situation: the chance baselines.
enum class ChanceRule {
  kRandom,          // every candidate alike: a pick at random
  kStrongestBrake,  // the hardest braking lowest
  kMiddle,          // the candidate nearest 0 lowest
  kNearestPolicy,   // the candidate nearest the policy's action lowest
};
const std::vector<ChanceRule>& chance_rules();
std::string chance_rule_name(ChanceRule rule);  // "random_pick", "strongest_brake", ...
std::vector<RankedSituation> scored_by(ChanceRule rule,
                                       const std::vector<RankedSituation>& situations,
                                       const std::vector<float>& candidates,
                                       const std::vector<float>& policy_action);

// The kinematic scorer: a rule that knows the present exactly but not how vehicles will react.
// For each candidate acceleration (m/s^2) the ego holds it for `hold_s` and then keeps its
// speed (within [0, v_max]); every other vehicle keeps its speed. The score is minus the
// smallest time separation, within `horizon_s`, between the ego's front and a conflicting
// foe's front in the intervals of a zone they share (negative separation: both inside at
// once), so the riskier candidate scores higher; -horizon_s when no foe meets the ego.
struct KinematicScene {
  const sim::Layout* layout;
  sim::ObservedVehicles vehicles;
  int ego;  // index into vehicles
};
std::vector<float> kinematic_scores(const KinematicScene& scene,
                                    const std::vector<double>& candidate_acc_mps2, double v_max_mps,
                                    double hold_s = 1.0, double horizon_s = 20.0);

// The q-quantile (q in [0, 1]) of v, interpolating linearly between order statistics.
double percentile(std::vector<double> v, double q);

struct Interval {
  double lo, hi;
};
// The 2.5th and 97.5th percentiles of `measure` over `resamples` bootstrap draws of whole
// episodes (`episodes` of them, drawn with replacement; a situation enters as often as its
// episode is drawn). Draws whose measure is NaN are left out; both ends NaN with no draw left
// or resamples = 0. The same seed gives the same interval.
Interval bootstrap_episodes(
    const std::vector<RankedSituation>& situations, std::int64_t episodes, std::int64_t resamples,
    std::uint64_t seed, const std::function<double(const std::vector<RankedSituation>&)>& measure);

}  // namespace sacrwb::experiment
