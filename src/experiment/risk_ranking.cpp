#include "sacrwb/experiment/risk_ranking.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/experiment/analyze.h"

namespace sacrwb::experiment {
namespace {

constexpr std::uint64_t kBootstrapStream = 43;  // the bootstrap's own random stream

void check(const RankedSituation& s) {
  if (s.score.size() != s.collision.size() || s.score.empty())
    throw Error("risk ranking: " + std::to_string(s.score.size()) + " scores for " +
                std::to_string(s.collision.size()) + " outcomes");
}

// One front bumper moving at a constant acceleration for `hold_s`, then at the speed reached.
struct Motion {
  double d0, v0, a, hold_s, v_max;
  // The speed after the hold and the position then.
  double v1() const { return std::clamp(v0 + a * hold_s, 0.0, v_max); }
  double d1() const { return d0 + travelled(hold_s); }
  // Distance covered in the first t <= hold_s seconds (stopping at 0, capped at v_max).
  double travelled(double t) const {
    const double v_end = std::clamp(v0 + a * t, 0.0, v_max);
    if (a == 0.0) return v0 * t;
    const double t_limit = std::clamp((v_end - v0) / a, 0.0, t);  // time to reach the clamp
    return (v0 + v_end) / 2.0 * t_limit + v_end * (t - t_limit);
  }
  // The first time the front reaches box coordinate x (0 if it is there already, infinity if
  // it never does).
  double time_at(double x) const {
    if (x <= d0) return 0.0;
    if (x <= d1()) {  // during the hold: bisection on the monotone position
      double lo = 0.0, hi = hold_s;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (d0 + travelled(mid) < x ? lo : hi) = mid;
      }
      return hi;
    }
    const double v = v1();
    return v > 0.0 ? hold_s + (x - d1()) / v : std::numeric_limits<double>::infinity();
  }
};

}  // namespace

std::vector<float> kinematic_scores(const KinematicScene& scene,
                                    const std::vector<double>& candidate_acc_mps2, double v_max_mps,
                                    double hold_s, double horizon_s) {
  const sim::ObservedVehicles& vs = scene.vehicles;
  if (scene.ego < 0 || static_cast<std::size_t>(scene.ego) >= vs.size())
    throw Error("kinematic_scores: no vehicle " + std::to_string(scene.ego));
  const sim::ObservedVehicle& ego = vs[static_cast<std::size_t>(scene.ego)];
  std::vector<float> scores;
  for (double a : candidate_acc_mps2) {
    const Motion me{ego.d_m, ego.speed_mps, a, hold_s, v_max_mps};
    double least = horizon_s;
    for (std::size_t j = 0; j < vs.size(); ++j) {
      const sim::ObservedVehicle& foe = vs[j];
      if (static_cast<int>(j) == scene.ego) continue;
      const sim::ConflictZone* z = scene.layout->zone(ego.movement, foe.movement);
      if (z == nullptr || ego.d_m > z->end_m || foe.d_m > z->other_end_m) continue;
      const Motion them{foe.d_m, foe.speed_mps, 0.0, hold_s, v_max_mps};
      const double me_in = me.time_at(z->begin_m), me_out = me.time_at(z->end_m);
      const double them_in = them.time_at(z->other_begin_m),
                   them_out = them.time_at(z->other_end_m);
      if (me_in > horizon_s || them_in > horizon_s) continue;
      least = std::min(least, std::max(them_in - me_out, me_in - them_out));
    }
    scores.push_back(static_cast<float>(-least));
  }
  return scores;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) throw Error("percentile: no values");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double safe_ranked_lower(const std::vector<RankedSituation>& situations) {
  if (situations.empty()) return std::nan("");
  double safe = 0.0;
  for (const RankedSituation& s : situations) {
    check(s);
    const float low = *std::min_element(s.score.begin(), s.score.end());
    int tied = 0, tied_safe = 0;
    for (std::size_t c = 0; c < s.score.size(); ++c)
      if (s.score[c] == low) {
        ++tied;
        tied_safe += s.collision[c] ? 0 : 1;
      }
    safe += static_cast<double>(tied_safe) / static_cast<double>(tied);
  }
  return safe / static_cast<double>(situations.size());
}

double within_situation_auc(const std::vector<RankedSituation>& situations) {
  double sum = 0.0;
  std::int64_t counted = 0;
  for (const RankedSituation& s : situations) {
    check(s);
    const double auc = roc_auc(s.score, s.collision);
    if (std::isnan(auc)) continue;
    sum += auc;
    ++counted;
  }
  return counted ? sum / static_cast<double>(counted) : std::nan("");
}

double pooled_auc(const std::vector<RankedSituation>& situations) {
  std::vector<float> p;
  std::vector<char> y;
  for (const RankedSituation& s : situations) {
    check(s);
    p.insert(p.end(), s.score.begin(), s.score.end());
    y.insert(y.end(), s.collision.begin(), s.collision.end());
  }
  return roc_auc(p, y);
}

const std::vector<ChanceRule>& chance_rules() {
  static const std::vector<ChanceRule> rules = {ChanceRule::kRandom, ChanceRule::kStrongestBrake,
                                                ChanceRule::kMiddle, ChanceRule::kNearestPolicy};
  return rules;
}

std::string chance_rule_name(ChanceRule rule) {
  switch (rule) {
    case ChanceRule::kRandom:
      return "random_pick";
    case ChanceRule::kStrongestBrake:
      return "strongest_brake";
    case ChanceRule::kMiddle:
      return "middle_candidate";
    case ChanceRule::kNearestPolicy:
      return "nearest_policy_action";
  }
  return "";
}

std::vector<RankedSituation> scored_by(ChanceRule rule,
                                       const std::vector<RankedSituation>& situations,
                                       const std::vector<float>& candidates,
                                       const std::vector<float>& policy_action) {
  if (policy_action.size() != situations.size())
    throw Error("risk ranking: " + std::to_string(policy_action.size()) + " policy actions for " +
                std::to_string(situations.size()) + " situations");
  std::vector<RankedSituation> out = situations;
  for (std::size_t i = 0; i < out.size(); ++i) {
    RankedSituation& s = out[i];
    if (s.collision.size() != candidates.size())
      throw Error("risk ranking: " + std::to_string(candidates.size()) + " candidates for " +
                  std::to_string(s.collision.size()) + " outcomes");
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const float a = candidates[c];
      switch (rule) {
        case ChanceRule::kRandom:
          s.score[c] = 0.0f;
          break;
        case ChanceRule::kStrongestBrake:
          s.score[c] = a;
          break;
        case ChanceRule::kMiddle:
          s.score[c] = std::fabs(a);
          break;
        case ChanceRule::kNearestPolicy:
          s.score[c] = std::fabs(a - policy_action[i]);
          break;
      }
    }
  }
  return out;
}

Interval bootstrap_episodes(
    const std::vector<RankedSituation>& situations, std::int64_t episodes, std::int64_t resamples,
    std::uint64_t seed, const std::function<double(const std::vector<RankedSituation>&)>& measure) {
  const Interval none{std::nan(""), std::nan("")};
  if (resamples <= 0 || episodes <= 0) return none;
  std::vector<std::vector<std::size_t>> of_episode(static_cast<std::size_t>(episodes));
  for (std::size_t i = 0; i < situations.size(); ++i) {
    const std::int64_t ep = situations[i].episode;
    if (ep < 0 || ep >= episodes)
      throw Error("risk ranking: episode " + std::to_string(ep) + " of " +
                  std::to_string(episodes));
    of_episode[static_cast<std::size_t>(ep)].push_back(i);
  }
  Rng rng(seed, kBootstrapStream);
  std::vector<double> values;
  std::vector<RankedSituation> draw;
  for (std::int64_t b = 0; b < resamples; ++b) {
    draw.clear();
    for (std::int64_t e = 0; e < episodes; ++e) {
      const auto pick =
          static_cast<std::size_t>(rng.next_u64() % static_cast<std::uint64_t>(episodes));
      for (std::size_t i : of_episode[pick]) draw.push_back(situations[i]);
    }
    const double v = measure(draw);
    if (!std::isnan(v)) values.push_back(v);
  }
  if (values.empty()) return none;
  return {percentile(values, 0.025), percentile(values, 0.975)};
}

}  // namespace sacrwb::experiment
