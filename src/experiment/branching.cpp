#include "branching.h"

#include <algorithm>

#include "sacrwb/core/error.h"

namespace sacrwb::experiment {

BranchOutcome run_branch(TrainingEnv& branch, const TrainingEnv::Snapshot& from, int agent,
                         float action, const std::vector<float>& chosen, const BranchPolicy& policy,
                         std::int64_t horizon) {
  const auto& agents = from.env.agents;
  if (agent < 0 || agent >= static_cast<int>(agents.size()) || chosen.size() != agents.size())
    throw Error("run_branch: agent " + std::to_string(agent) + " of " +
                std::to_string(agents.size()) + ", " + std::to_string(chosen.size()) +
                " chosen actions");
  branch.restore(from);
  const sim::VehicleId ego = agents[agent];
  std::vector<float> actions = chosen;
  actions[agent] = action;
  BranchOutcome out;
  while (out.decisions < horizon && !branch.env.done()) {
    if (out.decisions > 0)
      actions = branch.env.num_agents() > 0
                    ? policy(branch.env.observations().data(), branch.env.num_agents())
                    : std::vector<float>();
    const env::StepResult& r = branch.step(actions);
    ++out.decisions;
    for (const env::Outcome& o : r.outcomes)
      if (o.id == ego) {
        out.collision = o.collision;
        out.known = true;
        for (const sim::RemovalEvent& e : branch.env.backend().events().removed)
          if (e.id == ego) out.stopped_in_box = e.reason == sim::RemovalReason::kStoppedInBox;
        for (const sim::CollisionEvent& e : branch.env.backend().events().collisions)
          if (e.a == ego || e.b == ego) out.partner = e.a == ego ? e.b : e.a;
        return out;
      }
  }
  return out;
}

TrainingEnv::Snapshot with_resampled_future(const TrainingEnv::Snapshot& from, std::uint64_t seed,
                                            double speed_sd_mps, sim::VehicleId keep,
                                            double v_max_mps) {
  TrainingEnv::Snapshot s = from;
  sim::World::State& w = s.env.world;
  w.rng = Rng(seed, 1);
  w.demand.resample_after(w.time_s, derive_seed(seed, 2));
  if (speed_sd_mps > 0.0) {
    Rng noise(seed, 3);
    for (sim::Vehicle& v : w.vehicles)
      if (v.id != keep)
        v.speed_mps = std::clamp(v.speed_mps + speed_sd_mps * noise.normal(), 0.0, v_max_mps);
  }
  return s;
}

double simulated_risk(TrainingEnv& branch, const TrainingEnv::Snapshot& from, int agent,
                      float action, const std::vector<float>& chosen, const BranchPolicy& policy,
                      std::int64_t horizon, std::int64_t futures, std::uint64_t seed) {
  if (futures < 1) throw Error("simulated_risk: " + std::to_string(futures) + " futures");
  std::int64_t hits = 0;
  for (std::int64_t m = 0; m < futures; ++m) {
    const TrainingEnv::Snapshot alt =
        with_resampled_future(from, derive_seed(seed, static_cast<std::uint64_t>(m)));
    hits += run_branch(branch, alt, agent, action, chosen, policy, horizon).collision ? 1 : 0;
  }
  return static_cast<double>(hits) / static_cast<double>(futures);
}

int pick_branch_agent(const std::vector<char>& conflict_flags, double every, double conflict_weight,
                      Rng& rng) {
  if (conflict_flags.empty() || rng.uniform() * every >= 1.0) return -1;
  double total = 0.0;
  for (char c : conflict_flags) total += c ? conflict_weight : 1.0;
  double u = rng.uniform() * total;
  for (std::size_t k = 0; k < conflict_flags.size(); ++k) {
    u -= conflict_flags[k] ? conflict_weight : 1.0;
    if (u < 0.0) return static_cast<int>(k);
  }
  return static_cast<int>(conflict_flags.size()) - 1;
}

}  // namespace sacrwb::experiment
