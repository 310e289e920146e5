// Configuration of the multi-agent environment (docs/training.md): observation options,
// reward weights (paper section IV: lambda = 1, 3, 10) and the episode length.
#pragma once

#include <cstdint>
#include <string>

#include "sacrwb/core/config.h"

namespace sacrwb::env {

struct ObsConfig {
  double waiting_norm_s = 300.0;  // T_max of U_S (paper)
  double occupancy_floor = 0.05;  // an occupied block shows at least this (docs/training.md)
  bool movement_onehot = false;   // append (GS, GL) of the ego movement
  // Append the intersection manager's features (observation.h: kManagerFeatures floats).
  bool manager_features = false;
  // Append the nearest foes of each conflicting movement, beyond the control zone too
  // (observation.h: kFoeFeatures floats; the risk predictor's extended input).
  bool foe_features = false;

  void visit(config::Visitor& v);
};

struct RewardConfig {
  double lambda_eff = 1.0;
  double lambda_risk = 3.0;
  double lambda_safe = 10.0;
  double acc_max_mps2 = 3.0;       // action a in [-1, 1] means 3 a m/s^2 (paper)
  double conflict_progress = 0.8;  // a foe counts as a conflict until it passed 80% of its path
  // Outcome credit (not in the paper): subtracted from the last transition of a
  // controlled vehicle that collides (or, in training mode, stops in the box); 0 = the paper.
  double outcome_penalty = 0.0;
  // The learned manager's terms (not in the paper; 0 = the paper; reward.h): the agent's own
  // time lost against free flow over the interval, the same averaged over every vehicle near
  // the box (human drivers included), and -1 when the safety layer braked it.
  double lambda_delay = 0.0;
  double lambda_social = 0.0;
  double lambda_override = 0.0;
  // The red team's (reward.h): how close to another vehicle the agent passed (0 = off).
  double lambda_near_miss = 0.0;
  // r_social counts the vehicles this far before the stop line, m (0: the control zone).
  double social_reach_m = 0.0;
  // > 0: r_social is the sum over those vehicles divided by this many, not their mean, so that
  // a longer queue costs more (0: the mean).
  double social_scale_veh = 0.0;
  // > 0: an agent's terminal transition goes on receiving r_social for this many decision
  // steps and then in closed form (social_tail.h), so that leaving early does not end it.
  std::int64_t social_tail_steps = 0;

  void visit(config::Visitor& v);
};

// Safety shield at decision time (not in the paper; include/sacrwb/env/shield.h has the rules):
// none, the risk rule, the kinematic rule, both, or the oracle filter (an evaluation-only
// measurement that branches the true world: not deployable; src/experiment/oracle_filter.h).
enum class ShieldMode : std::uint8_t { kOff, kRisk, kKinematic, kBoth, kOracle };
inline constexpr config::EnumNames<ShieldMode, 5> kShieldModes{
    {{ShieldMode::kOff, "off"},
     {ShieldMode::kRisk, "risk"},
     {ShieldMode::kKinematic, "kinematic"},
     {ShieldMode::kBoth, "both"},
     {ShieldMode::kOracle, "oracle"}}};
inline const char* to_string(ShieldMode m) { return config::name_of(m, kShieldModes); }

struct ShieldConfig {
  ShieldMode mode = ShieldMode::kOff;
  double risk_threshold = 0.7;  // tau: an action with collision probability P > tau is replaced
  double margin_s = 1.0;        // kinematic: buffer on both sides of every reserved window
  double horizon_s = 15.0;      // kinematic: a plan must clear its zones within this

  void visit(config::Visitor& v);
  void validate() const;  // ranges and choices, for values set in code
  bool uses_risk() const { return mode == ShieldMode::kRisk || mode == ShieldMode::kBoth; }
  bool uses_kinematic() const {
    return mode == ShieldMode::kKinematic || mode == ShieldMode::kBoth;
  }
  bool uses_oracle() const { return mode == ShieldMode::kOracle; }
  bool active() const { return mode != ShieldMode::kOff; }
};

struct EnvConfig {
  ObsConfig obs;
  RewardConfig reward;
  ShieldConfig shield;
  std::int64_t episode_steps = 1000;  // decision steps; the end is a truncation

  void visit(config::Visitor& v);
};

}  // namespace sacrwb::env
