// Counterfactual branching (docs/training.md, "Counterfactual labels"): from a snapshot of the
// training environment, one agent's action is replaced by a candidate held for one decision
// while every other agent keeps the action it chose; then `policy` drives every agent until the
// ego's outcome is known (it leaves the box, or collides / stops in the box) or the horizon
// ends. The built-in simulator only: a SUMO world cannot be copied.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "sacrwb/core/rng.h"
#include "trainer_common.h"

namespace sacrwb::experiment {

// Actions in [-1, 1] for n agents' observations (n x obs_dim).
using BranchPolicy = std::function<std::vector<float>(const float* obs, int n)>;

struct BranchOutcome {
  bool collision = false;       // the ego collided (or, in training mode, stopped in the box)
  bool known = false;           // the ego's outcome arrived within the horizon (else: safe)
  bool stopped_in_box = false;  // the collision is a stop inside the box (training mode)
  sim::VehicleId partner = sim::kNoVehicle;  // whom the ego collided with
  std::int64_t decisions = 0;                // decision steps the branch ran
};

// Runs one branch on `branch` (reset with the seed of the snapshot's episode): agent `agent`
// of the snapshot takes `action`, the others `chosen` (one per agent), for one decision.
BranchOutcome run_branch(TrainingEnv& branch, const TrainingEnv::Snapshot& from, int agent,
                         float action, const std::vector<float>& chosen, const BranchPolicy& policy,
                         std::int64_t horizon);

// The simulated risk signal (docs/training.md, "A simulated risk signal"): the share of
// `futures` branches, each from another future of `from` (with_resampled_future, seeds derived
// from `seed`), in which agent `agent` taking `action` (the others `chosen`) collides within
// `horizon` decisions. Privileged by design: it reads the whole true world.
double simulated_risk(TrainingEnv& branch, const TrainingEnv::Snapshot& from, int agent,
                      float action, const std::vector<float>& chosen, const BranchPolicy& policy,
                      std::int64_t horizon, std::int64_t futures, std::uint64_t seed);

inline constexpr double kNoSpeedLimit = std::numeric_limits<double>::infinity();

// `from` with another future: the arrivals after its time and every later random draw of its
// world (a new vehicle's tie-break and driver type) come from streams seeded with `seed`; what
// is in the world or already due is kept. Branching from several such copies estimates the
// probability of an outcome given everything the present holds (docs/risk-eval.md). With
// speed_sd_mps > 0 the present is also known only that well: every vehicle but `keep` has
// normal noise of that deviation added to its speed (kept within [0, v_max_mps]).
TrainingEnv::Snapshot with_resampled_future(const TrainingEnv::Snapshot& from, std::uint64_t seed,
                                            double speed_sd_mps = 0.0,
                                            sim::VehicleId keep = sim::kNoVehicle,
                                            double v_max_mps = kNoSpeedLimit);

// The agent to branch at this decision step, or -1 (none this step): a step is branched with
// probability 1 / every; its ego is drawn with weight `conflict_weight` where a conflicting foe
// is active (conflict flag), else 1.
int pick_branch_agent(const std::vector<char>& conflict_flags, double every, double conflict_weight,
                      Rng& rng);

}  // namespace sacrwb::experiment
