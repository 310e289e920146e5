#include "shielding.h"

#include <algorithm>

#include "sacrwb/core/error.h"

namespace sacrwb::experiment {

std::unique_ptr<control::ZoneGuard> make_kinematic_guard(const env::ShieldConfig& shield,
                                                         const control::ControlConfig& control) {
  if (!shield.uses_kinematic()) return nullptr;
  return std::make_unique<control::ZoneGuard>(
      control::ZoneGuard::Reservations{shield.margin_s, shield.horizon_s}, control.guard,
      control.human);
}

DecisionShield::DecisionShield(const env::ShieldConfig& cfg, double acc_max_mps2, RiskModel risk)
    : cfg_(cfg), acc_max_mps2_(acc_max_mps2), risk_(std::move(risk)) {
  cfg_.validate();
  if (cfg_.uses_risk() && !risk_)
    throw Error("shield.mode = \"" + std::string(env::to_string(cfg_.mode)) +
                "\" needs the run's risk predictor (variant full or no-bias, and a full "
                "checkpoint: an exported policy has none)");
}

void DecisionShield::apply(const sim::TrafficView& view, const std::vector<sim::VehicleId>& ids,
                           const float* obs, const std::vector<float>& actions,
                           const agents::TrajectoryLog& log, double interval_s) {
  const std::size_t n = ids.size();
  if (actions.size() != n)
    throw Error("DecisionShield: " + std::to_string(actions.size()) + " actions for " +
                std::to_string(n) + " agents");
  std::vector<double> acc(n);
  for (std::size_t k = 0; k < n; ++k)
    acc[k] = acc_max_mps2_ * std::clamp(static_cast<double>(actions[k]), -1.0, 1.0);
  changed_.assign(n, 0);

  if (cfg_.uses_risk() && risk_ready_ && n > 0) {
    // First every policy action, in one batch; then, in a second batch, the other candidates
    // of the agents whose action is above tau (usually few: the predictor is the costly part).
    const std::int64_t len = log.window_length(), d = log.dim(), sd = log.dim() - 1;
    auto score = [&](const std::vector<std::pair<std::size_t, double>>& rows) {
      windows_.resize(rows.size() * len * d);
      valid_.resize(rows.size() * len);
      for (std::size_t i = 0; i < rows.size(); ++i)
        log.window_with(ids[rows[i].first], obs + rows[i].first * sd,
                        static_cast<float>(rows[i].second / acc_max_mps2_),
                        windows_.data() + i * len * d, valid_.data() + i * len);
      return risk_(windows_.data(), valid_.data(), static_cast<std::int64_t>(rows.size()));
    };
    std::vector<std::pair<std::size_t, double>> rows;
    for (std::size_t k = 0; k < n; ++k) rows.push_back({k, acc[k]});
    const std::vector<float> p_policy = score(rows);
    std::vector<std::vector<double>> cands(n), probs(n);
    rows.clear();
    for (std::size_t k = 0; k < n; ++k) {
      if (p_policy[k] <= cfg_.risk_threshold) continue;
      cands[k] = env::risk_candidates_mps2(acc[k], acc_max_mps2_);
      probs[k] = {p_policy[k]};
      for (std::size_t c = 1; c < cands[k].size(); ++c) rows.push_back({k, cands[k][c]});
    }
    if (!rows.empty()) {
      const std::vector<float> p = score(rows);
      for (std::size_t i = 0; i < rows.size(); ++i) probs[rows[i].first].push_back(p[i]);
      for (std::size_t k = 0; k < n; ++k) {
        if (cands[k].empty()) continue;
        const int pick = env::choose_by_risk(cands[k], probs[k], 0, cfg_.risk_threshold);
        if (pick != 0) {
          acc[k] = cands[k][pick];
          changed_[k] = 1;
        }
      }
    }
  }

  // An action nobody changed is recorded as the policy gave it (the same bits as without a
  // shield); a replaced one as the acceleration applied.
  commands_.assign(n, sim::Command::free());
  recorded_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    commands_[k] = sim::Command::accel(acc[k]);
    recorded_[k] = changed_[k] ? static_cast<float>(acc[k] / acc_max_mps2_)
                               : std::clamp(actions[k], -1.0f, 1.0f);
  }
  decisions_ += static_cast<std::int64_t>(n);
  for (char c : changed_) interventions_ += c;
}

}  // namespace sacrwb::experiment
