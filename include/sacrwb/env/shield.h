// Safety shield between the policy's actions and the backend. The risk rule, at decision time,
// picks among candidate accelerations by the risk predictor's collision probability (the
// predictor runs in the torch layers; this is its pure rule); the kinematic rule is the safety
// layer of control/zone_guard.h, every sub-step. Units: m, s, m/s, m/s^2.
#pragma once

#include <string>
#include <vector>

#include "sacrwb/core/config.h"
#include "sacrwb/env/config.h"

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

// ---- Kinematic rule ----------------------------------------------------------------------

// The kinematic modes (kinematic, both) put the agents behind the safety layer
// (control/zone_guard.h), which acts every sub-step: an agent passes its last point of
// stopping before the line only on a reservation that no other controlled vehicle's and no
// human driver's possible occupancy of its conflict zones overlaps, and drives through on it.

}  // namespace sacrwb::env
