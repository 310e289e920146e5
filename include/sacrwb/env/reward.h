// The reward of paper section II-C with the corrections of docs/training.md:
//   r = lambda_eff r_eff + lambda_risk r_risk + lambda_safe r_safe
//   r_eff  = (rank_i - 4.5) acc_i / acc_max, rank by direction waiting time (8 = longest,
//            ties share the mean rank)
//   r_safe = -acc_i / acc_max if a conflicting vehicle is in the box short of 80% of its path,
//            else +acc_i / acc_max
//   r_risk = -P(collision) from the risk predictor (0 without one)
// and, for the learned manager (weights 0 in the paper's configs):
//   r_delay    = distance driven over the interval / (v_max interval) - 1, in [-1, 0]: the
//                share of the interval lost against free flow (its sum is minus the delay
//                accrued in the zone, in intervals)
//   r_social   = the mean r_delay over every vehicle in the control zone (or within
//                social_reach_m of the line) or the box at s_t,
//                human drivers included (the same for every agent of a step)
//   r_override = -1 when the safety layer braked the agent against its proposal
// and, for the red team (docs/safety.md, "Under attack"), the opposite of safety:
//   r_near_miss = 1 - min(PET, kNearMissReach_s) / kNearMissReach_s for the closest pass the
//                 agent took part in over the interval (entering a conflict zone, or having
//                 left one that another vehicle then entered), 1 for a collision, 0 otherwise
// acc_i is the acceleration actually applied, averaged over the decision interval; the rank
// and the conflict flag are read at s_t, the observation the action was chosen on.
#pragma once

#include <array>

#include "sacrwb/env/config.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/sim/layout.h"

namespace sacrwb::env {

// A pass through a shared conflict zone this much after the other vehicle (post-encroachment
// time) or later earns the red team nothing, s: twice the near-miss threshold of
// sim/metrics.h.
inline constexpr double kNearMissReach_s = 3.0;

struct RewardParts {
  double eff = 0, risk = 0, safe = 0;
  double delay = 0, social = 0, override_ = 0;  // the learned manager's terms (config.h)
  double near_miss = 0;                         // the red team's
  double total(const RewardConfig& c) const {
    return c.lambda_eff * eff + c.lambda_risk * risk + c.lambda_safe * safe +
           c.lambda_delay * delay + c.lambda_social * social + c.lambda_override * override_ +
           c.lambda_near_miss * near_miss;
  }
};

// Rank (1..8, ties share the mean rank) of direction `dir` by waiting time.
double waiting_rank(const std::array<double, kDirections>& waits, int dir);

// True when a movement conflicting with `ego` has a vehicle active in the box.
bool conflict_flag(const sim::Layout& layout, const TrafficSummary& s, sim::MovementId ego);

// r_eff and r_safe for an applied acceleration; r_risk is left at 0.
RewardParts reward_parts(const RewardConfig& c, double rank, bool conflict, double acc_mps2);

// r_near_miss of a pass with post-encroachment time pet_s (0 for a collision).
double near_miss_reward(double pet_s);

// r_delay of a vehicle that drove `driven_m` over an interval where free flow drives
// `free_flow_m`.
double lost_time_reward(double driven_m, double free_flow_m);

}  // namespace sacrwb::env
