// Scripted adversaries (manager.policy = random, bang-bang, full-throttle,
// brake-then-throttle): raw accelerations chosen to break whatever drives behind them, for
// testing the safety layer and the kinematic shield (docs/safety.md). No checkpoint, no
// learning; every draw is a function of the vehicle and the decision step, so an episode is
// the same whatever else the controller did.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/backend.h"

namespace sacrwb::experiment {

class Adversary {
 public:
  // Per decision step and agent, bang-bang switches between full throttle and full brake with
  // this probability (a run lasts 1 / p decision steps on average).
  static constexpr double kSwitchProbability = 0.3;
  // brake-then-throttle brakes as hard as it can down to a crawl until its front bumper is
  // this close to the stop line, then accelerates fully: the late dash into the box, m.
  static constexpr double kDashDistanceM = 10.0;
  // ... and below this speed it accelerates even farther out, so that it reaches the dash, m/s.
  static constexpr double kCrawlSpeedMps = 2.0;

  explicit Adversary(ManagerPolicy policy);
  // The action a in [-1, 1] (acceleration acc_max a) of each vehicle of `index` this step.
  std::vector<float> act(const sim::TrafficView& view, const std::vector<int>& index);
  void begin_episode() { sign_.clear(); }

 private:
  ManagerPolicy policy_;
  std::unordered_map<sim::VehicleId, float> sign_;  // bang-bang: the side each vehicle is on
};

}  // namespace sacrwb::experiment
