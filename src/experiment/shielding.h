// The shield between a SAC policy's actions and the vehicles, shared by training and
// evaluation: the risk rule on the predictor's probabilities for candidate actions (one batched
// forward pass for every agent and candidate). The kinematic rule is the safety layer
// (control/zone_guard.h), which the runner applies every sub-step: make_kinematic_guard.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "sacrwb/agents/risk.h"
#include "sacrwb/control/zone_guard.h"
#include "sacrwb/core/bool_buffer.h"
#include "sacrwb/env/shield.h"

namespace sacrwb::experiment {

// P(collision) for n windows (n x N x D floats, n x N validity): RiskPredictor::predict or a
// stub in tests.
using RiskModel =
    std::function<std::vector<float>(const float* x, const bool* valid, std::int64_t n)>;

// The safety layer for the kinematic modes (shield.mode kinematic or both), nullptr otherwise:
// reservations widened by shield.margin_s, plans up to shield.horizon_s.
std::unique_ptr<control::ZoneGuard> make_kinematic_guard(const env::ShieldConfig& shield,
                                                         const control::ControlConfig& control);

class DecisionShield {
 public:
  // `acc_max_mps2` maps actions in [-1, 1] to accelerations; `risk` may be empty when the
  // mode has no risk rule.
  DecisionShield(const env::ShieldConfig& cfg, double acc_max_mps2, RiskModel risk);

  bool active() const { return cfg_.active(); }
  // While false (the predictor has not trained yet) the risk rule lets every action pass.
  void set_risk_ready(bool ready) { risk_ready_ = ready; }

  // The commands for the agents `ids` (observations `obs`, n x dim) whose policy chose
  // `actions`; `log` holds their histories up to the previous decision.
  void apply(const sim::TrafficView& view, const std::vector<sim::VehicleId>& ids, const float* obs,
             const std::vector<float>& actions, const agents::TrajectoryLog& log,
             double interval_s);
  const std::vector<sim::Command>& commands() const { return commands_; }
  // The applied actions in [-1, 1] (a hold: its representative deceleration), for learning.
  const std::vector<float>& recorded() const { return recorded_; }
  const std::vector<char>& changed() const { return changed_; }

  // Decisions seen and changed since the last reset (one per agent and decision step).
  std::int64_t decisions() const { return decisions_; }
  std::int64_t interventions() const { return interventions_; }
  double rate() const {
    return decisions_ ? static_cast<double>(interventions_) / static_cast<double>(decisions_) : 0.0;
  }
  void reset_counts() { decisions_ = interventions_ = 0; }
  // Interventions of the safety layer between decisions (the kinematic rule).
  void add_interventions(std::int64_t n) { interventions_ += n; }

 private:
  env::ShieldConfig cfg_;
  double acc_max_mps2_;
  RiskModel risk_;
  bool risk_ready_ = true;
  std::vector<sim::Command> commands_;
  std::vector<float> recorded_;
  std::vector<char> changed_;
  std::vector<float> windows_;
  BoolBuffer valid_;
  std::int64_t decisions_ = 0, interventions_ = 0;
};

}  // namespace sacrwb::experiment
