// The social reward after an agent's exit (not in the paper). An agent's trajectory ends when
// its vehicle leaves the box, and a terminal transition bootstraps from zero; with r_social
// (the intersection's lost time, every step <= 0) in the reward, leaving early then ends the
// penalty, so the critic learns that rushing through pays whatever it costs the vehicles left
// behind. With reward.social_tail_steps = N > 0 a terminal transition is held for N decision
// steps and goes on receiving its intersection's r_social, discounted (gamma^k r_social_t+k),
// and then the last value for ever in closed form (gamma^(N+1) / (1 - gamma) r_social_t+N):
// an agent's return no longer depends on when it leaves, only on what the intersection
// suffers. At most N steps; at the episode's end the closed form starts from the last value.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "sacrwb/env/outcome_credit.h"

namespace sacrwb::env {

class SocialTail {
 public:
  // `weight` is reward.lambda_social; active with steps > 0 and weight > 0.
  SocialTail(std::int64_t steps, double gamma, double weight);
  bool active() const { return steps_ > 0 && weight_ > 0.0; }

  // Holds the terminal transition of an agent of intersection `node`; its reward already holds
  // r_social of its last interval.
  void hold(int node, HeldTransition t);
  // One decision step later, `social[node]` the r_social of each intersection over it: every
  // held transition adds its share; those held N steps are released, oldest first.
  std::vector<HeldTransition> advance(const std::vector<double>& social);
  // The episode's end: every held transition gets the closed form from its intersection's
  // last r_social, oldest first.
  std::vector<HeldTransition> release_all(const std::vector<double>& social);
  std::size_t held() const { return held_.size(); }

 private:
  struct Held {
    int node;
    std::int64_t steps;  // decision steps added so far
    double discount;     // gamma^(steps + 1): the weight of the next step's r_social
    HeldTransition t;
  };
  void close(Held& h, double social) const;

  std::int64_t steps_;
  double gamma_, weight_;
  std::deque<Held> held_;  // in holding order
};

}  // namespace sacrwb::env
