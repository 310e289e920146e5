#include "shielding.h"

#include <algorithm>

#include "sacrwb/core/error.h"

namespace sacrwb::experiment {

DecisionShield::DecisionShield(const env::ShieldConfig& cfg, double acc_max_mps2, RiskModel risk)
    : cfg_(cfg), acc_max_mps2_(acc_max_mps2), risk_(std::move(risk)) {
  cfg_.validate();
  if (cfg_.uses_risk() && !risk_)
    throw Error("shield.mode = \"" + cfg_.mode +
                "\" needs the run's risk predictor (variant full or no-bias, and a full "
                "checkpoint: an exported policy has none)");
  if (cfg_.uses_kinematic()) kinematic_.emplace(cfg_, acc_max_mps2);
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
    // Every agent's candidates in one batch: windows ending with (s_t, candidate).
    const std::int64_t len = log.window_length(), d = log.dim(), sd = log.dim() - 1;
    std::vector<std::vector<double>> cands(n);
    std::size_t rows = 0;
    for (std::size_t k = 0; k < n; ++k) {
      cands[k] = env::risk_candidates_mps2(acc[k], acc_max_mps2_);
      rows += cands[k].size();
    }
    windows_.resize(rows * len * d);
    valid_.resize(rows * len);
    std::size_t row = 0;
    for (std::size_t k = 0; k < n; ++k)
      for (double a : cands[k]) {
        log.window_with(ids[k], obs + k * sd, static_cast<float>(a / acc_max_mps2_),
                        windows_.data() + row * len * d,
                        reinterpret_cast<bool*>(valid_.data()) + row * len);
        ++row;
      }
    const std::vector<float> p =
        risk_(windows_.data(), reinterpret_cast<const bool*>(valid_.data()),
              static_cast<std::int64_t>(rows));
    row = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::vector<double> probs(p.begin() + row, p.begin() + row + cands[k].size());
      row += cands[k].size();
      const int pick = env::choose_by_risk(cands[k], probs, 0, cfg_.risk_threshold);
      if (pick != 0) {
        acc[k] = cands[k][pick];
        changed_[k] = 1;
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
  if (kinematic_) {
    const std::vector<env::ShieldAction> act = kinematic_->apply(view, ids, acc, interval_s);
    for (std::size_t k = 0; k < n; ++k) {
      if (!act[k].changed) continue;
      commands_[k] = act[k].command;
      recorded_[k] = static_cast<float>(act[k].acc_mps2 / acc_max_mps2_);
      changed_[k] = 1;
    }
  }
  decisions_ += static_cast<std::int64_t>(n);
  for (char c : changed_) interventions_ += c;
}

}  // namespace sacrwb::experiment
