#include "sacrwb/env/shield.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sacrwb/core/error.h"

namespace sacrwb::env {

void ShieldConfig::visit(config::Visitor& v) {
  v.choice("mode", mode, kShieldModes,
           "Safety shield: off; risk = replace an action whose predicted collision probability "
           "exceeds risk_threshold; kinematic = the safety layer, every sub-step: an agent "
           "enters only on a reservation clear of every other vehicle; both; oracle = "
           "evaluation only, not deployable: each agent with a conflicting foe takes, of its "
           "action and risk.candidates, the one that collides least often over "
           "risk.signal_futures branches of the true world (eval and compare, one "
           "intersection, the built-in simulator).");
  v.real("risk_threshold", risk_threshold, 0.0, 1.0,
         "tau of the risk shield: actions with collision probability above it are replaced.");
  v.real("margin_s", margin_s, 0.0, 10.0,
         "Kinematic rule: buffer added on both sides of every reserved window of an agent, s "
         "(the safety layer's reservations, control/zone_guard.h).");
  v.real("horizon_s", horizon_s, 1.0, 120.0,
         "Kinematic rule: an agent's plan that does not clear its conflict zones within this "
         "time is not granted, s.");
}

void ShieldConfig::validate() const {
  config::check_ranges([this](config::Visitor& v) { const_cast<ShieldConfig*>(this)->visit(v); });
}

// ---- Risk rule ---------------------------------------------------------------------------

std::vector<double> risk_candidates_mps2(double policy_acc_mps2, double acc_max_mps2) {
  // Equal within rounding counts as the same candidate: scoring it twice gains nothing.
  constexpr double kSameAcc_mps2 = 1e-9;
  std::vector<double> out{policy_acc_mps2};
  for (double a : {0.0, -0.5 * acc_max_mps2, -acc_max_mps2}) {
    const bool seen = std::any_of(out.begin(), out.end(),
                                  [a](double b) { return std::fabs(a - b) <= kSameAcc_mps2; });
    if (!seen) out.push_back(a);
  }
  return out;
}

int choose_by_risk(const std::vector<double>& candidate_acc_mps2,
                   const std::vector<double>& collision_prob, int policy_index, double tau) {
  const int n = static_cast<int>(candidate_acc_mps2.size());
  if (static_cast<int>(collision_prob.size()) != n)
    throw Error("choose_by_risk: " + std::to_string(collision_prob.size()) + " probabilities for " +
                std::to_string(n) + " candidates");
  if (policy_index < 0 || policy_index >= n)
    throw Error("choose_by_risk: policy index " + std::to_string(policy_index) +
                " out of range [0, " + std::to_string(n) + ")");
  if (collision_prob[policy_index] <= tau) return policy_index;
  int strongest_safe = -1;
  for (int i = 0; i < n; ++i)
    if (collision_prob[i] <= tau &&
        (strongest_safe < 0 || candidate_acc_mps2[i] > candidate_acc_mps2[strongest_safe]))
      strongest_safe = i;
  if (strongest_safe >= 0) return strongest_safe;
  int least_risk = 0;
  for (int i = 1; i < n; ++i) {
    const double p = collision_prob[i], best = collision_prob[least_risk];
    if (p < best || (p == best && candidate_acc_mps2[i] > candidate_acc_mps2[least_risk]))
      least_risk = i;
  }
  return least_risk;
}

}  // namespace sacrwb::env
