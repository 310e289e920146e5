// Safety shield at decision time: a check between the policy's actions and the
// backend that replaces unsafe ones. The risk rule picks among candidate accelerations by the
// risk predictor's collision probability (the predictor runs in the torch layers; this is its
// pure rule); the kinematic shield needs no learning. Units: m, s, m/s, m/s^2.
#pragma once

#include <string>
#include <vector>

#include "sacrwb/core/config.h"
#include "sacrwb/env/config.h"
#include "sacrwb/sim/backend.h"

namespace sacrwb::env {

// ---- Risk rule ---------------------------------------------------------------------------

// The candidates the risk shield scores for one agent, policy first: {policy, 0,
// -acc_max / 2, -acc_max} (with acc_max = 3: {policy, 0, -1.5, -3}), keep, coast-down and two
// braking levels. A value equal to an earlier one is dropped, so the policy's index is 0.
std::vector<double> risk_candidates_mps2(double policy_acc_mps2, double acc_max_mps2);

// The index of the candidate to apply, given each candidate's collision probability:
//  - the policy's own candidate if its P <= tau;
//  - else the strongest acceleration among the candidates with P <= tau (the least braking
//    that the predictor deems safe);
//  - else, none being safe, the lowest P (ties: the larger acceleration).
// Throws Error on mismatched sizes or a policy index out of range.
int choose_by_risk(const std::vector<double>& candidate_acc_mps2,
                   const std::vector<double>& collision_prob, int policy_index, double tau);

// ---- Kinematic shield --------------------------------------------------------------------

struct ShieldAction {
  sim::Command command;
  double acc_mps2;  // what learning records: the proposal, or for a hold the representative
                    // deceleration -v^2 / (2 (distance to line - hold jam gap)), in [-acc_max, 0]
  bool changed;     // the shield replaced the proposal (one intervention)
};

// Keeps an agent from committing to the box while a conflicting vehicle is predicted to use a
// shared conflict zone at the same time. Rule, per decision:
//  - Commit: an agent commits in this interval if, driving its proposal for the interval, it
//    crosses the stop line or ends unable to stop before it at the comfortable deceleration b
//    (v^2 / 2b + hold jam gap > distance to line). An agent that cannot stop even now
//    (v^2 / 2b > distance) is committed already: never changed, its plan is a reservation.
//  - Prediction: the agent's front-bumper track under its proposal for the interval, then the
//    free-road IDM term (what the simulator applies with no leader), up to horizon_s, on the
//    simulator's sub-step. Its occupancy of a zone runs from the front reaching begin_m to the
//    front passing end_m (zone intervals are front positions and include the vehicle length).
//  - Foes on each zone, from the conflicting movement z.other on [other_begin_m, other_end_m):
//    (a) vehicles past their line at constant speed; one slower than 0.1 m/s blocks the whole
//    horizon unless past the zone; (b) non-agents before their line that are moving, at
//    constant speed, when they reach the zone within the horizon (controlled vehicles outside
//    the control zone only once they cannot stop at their line any more: until then they are
//    shielded agents before they get there); (c) reservations: agents
//    committed already and agents allowed to commit earlier in this call.
//  - Order: committing agents closest to the line first, ties by id. Every interval is widened
//    by margin_s on both sides; on any overlap the agent gets Command::hold() (changed) and
//    makes no reservation, otherwise it keeps Command::accel(proposal) and reserves its plan.
// Callers count interventions as the actions with `changed` set.
class KinematicShield {
 public:
  // acc_max_mps2: the action range (EnvConfig::reward.acc_max_mps2), bounds a hold's acc_mps2.
  KinematicShield(const ShieldConfig& cfg, double acc_max_mps2);

  // One action per agent, in the order of `agents`. Ids not in the view, and vehicles past
  // their line, keep their proposal.
  std::vector<ShieldAction> apply(const sim::TrafficView& view,
                                  const std::vector<sim::VehicleId>& agents,
                                  const std::vector<double>& proposed_acc_mps2,
                                  double interval_s) const;

 private:
  ShieldConfig cfg_;
  double acc_max_mps2_;
};

}  // namespace sacrwb::env
