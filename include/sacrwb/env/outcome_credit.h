// Outcome credit (not in the paper): an agent's episode ends at the stop line, before
// the box shows whether its entry was safe. With reward.outcome_penalty > 0 each terminal
// transition is held back until the vehicle's outcome arrives (it leaves the box, collides, or
// in training mode stops in the box), and a collision subtracts the penalty from its reward,
// so the critic sees the consequence of the entry decision. At most the time to leave the box.
// The red team's reward.lambda_near_miss holds them the same way and adds its weight times the
// closest pass the vehicle took part in after the line (Outcome::near_miss).
#pragma once

#include <cstddef>
#include <unordered_map>
#include <vector>

#include "sacrwb/env/environment.h"

namespace sacrwb::env {

// One SAC transition as the replay stores it.
struct HeldTransition {
  sim::VehicleId id = sim::kNoVehicle;
  std::vector<float> obs, next_obs;  // next_obs empty when terminated
  float action = 0;
  double reward = 0;
  bool terminated = true;
  bool penalised = false;  // the outcome was a collision and the penalty was applied
};

class OutcomeCredit {
 public:
  explicit OutcomeCredit(double penalty, double near_miss_weight = 0.0)
      : penalty_(penalty), near_miss_weight_(near_miss_weight) {}
  // False with a zero penalty and weight: transitions go to the replay at once, as in the paper.
  bool active() const { return penalty_ > 0.0 || near_miss_weight_ > 0.0; }

  // Holds a vehicle's terminal transition until its outcome is known.
  void hold(HeldTransition t);
  // The held transitions of the vehicles with an outcome in `outcomes`, in that order, the
  // penalty subtracted where the outcome is a collision and the weighted near miss added; they
  // are no longer held.
  std::vector<HeldTransition> resolve(const std::vector<Outcome>& outcomes);
  // Everything still held (episode end: outcomes never known), unchanged, oldest first.
  std::vector<HeldTransition> release_all();
  std::size_t held() const { return held_.size(); }

 private:
  double penalty_;
  double near_miss_weight_;
  std::unordered_map<sim::VehicleId, HeldTransition> held_;
  std::vector<sim::VehicleId> order_;  // holding order, for a deterministic release_all
};

}  // namespace sacrwb::env
