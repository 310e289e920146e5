#include "oracle_filter.h"

#include <cmath>

#include "branching.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/experiment/algorithms.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
namespace {
// The random streams of a decision's futures: one per (episode seed, decision step).
constexpr std::uint64_t kFutureStream = 70000;

// A vehicle on a movement whose path crosses or merges with `ego`'s, between the control
// zone's start and the end of its own path through the box: someone the ego could meet.
bool has_possible_foe(const sim::Backend& b, const sim::ObservedVehicle& ego, double control_m) {
  for (const sim::ConflictZone& z : b.layout().zones(ego.movement))
    for (const sim::ObservedVehicle& v : b.vehicles())
      if (v.id != ego.id && v.movement == z.other && v.d_m >= -control_m &&
          v.d_m < b.layout().route(v.movement).box_length_m)
        return true;
  return false;
}
}  // namespace

void check_oracle_filter(const TrainConfig& cfg, sim::BackendKind backend) {
  const std::string what = "'oracle' branches the built-in simulator's world";
  if (backend != sim::BackendKind::kBuiltin)
    throw ConfigError("", "shield.mode", what + "; a SUMO world cannot be copied");
  if (cfg.scenario.network.nodes() > 1)
    throw ConfigError("", "shield.mode",
                      what + " on one intersection; this is a " +
                          std::to_string(cfg.scenario.network.rows) + " x " +
                          std::to_string(cfg.scenario.network.cols) + " network");
  if (cfg.algorithm != kSacRwb)
    throw ConfigError("", "shield.mode",
                      "'oracle' filters a SAC-RWB policy's actions (algorithm = \"sac\"), not " +
                          cfg.algorithm + "'s");
}

OracleFilter::OracleFilter(const TrainConfig& cfg, PolicyFunction policy)
    : cfg_(cfg), policy_(std::move(policy)), candidates_(cfg.risk.candidate_actions()) {
  TrainConfig plain = cfg_;
  // The environments step the filter's choices; no other shield sits between.
  plain.env.shield.mode = env::ShieldMode::kOff;
  main_ = std::make_unique<TrainingEnv>(plain, sim::BackendKind::kBuiltin);
  branch_ = std::make_unique<TrainingEnv>(plain, sim::BackendKind::kBuiltin);
}

int OracleFilter::choose(const std::vector<float>& candidates, const std::vector<double>& share,
                         float policy_action) {
  if (candidates.empty() || share.size() != candidates.size())
    throw Error("OracleFilter::choose: " + std::to_string(share.size()) + " shares for " +
                std::to_string(candidates.size()) + " candidates");
  int best = 0;
  for (int c = 1; c < static_cast<int>(candidates.size()); ++c) {
    const double d = std::fabs(candidates[c] - policy_action);
    const double d_best = std::fabs(candidates[best] - policy_action);
    if (share[c] < share[best] || (share[c] == share[best] && d < d_best)) best = c;
  }
  return best;
}

std::vector<float> OracleFilter::filter(const std::vector<float>& actions,
                                        std::uint64_t step_seed) {
  std::vector<float> chosen = actions;
  const sim::Backend& world = main_->env.backend();
  const double control_m = cfg_.scenario.layout.control_distance_m;
  std::vector<char> judge(actions.size(), 0);
  bool any = false;
  for (std::size_t k = 0; k < actions.size(); ++k) {
    const int i = world.index_of(main_->env.agent_ids()[k]);
    judge[k] = i >= 0 && has_possible_foe(world, world.vehicles()[i], control_m) ? 1 : 0;
    any |= judge[k] != 0;
  }
  if (!any) return chosen;
  const TrainingEnv::Snapshot from = main_->snapshot();
  const BranchPolicy branch_policy = [this](const float* obs, int n) {
    return policy_.act(obs, n);
  };
  const std::int64_t futures = cfg_.risk.signal_futures, horizon = cfg_.risk.branch_horizon;
  for (std::size_t k = 0; k < actions.size(); ++k) {
    if (!judge[k]) continue;
    ++judged_;
    // The same futures for every candidate of this agent: the shares differ by the action.
    const std::uint64_t seed = derive_seed(step_seed, static_cast<std::uint64_t>(k));
    auto share_of = [&](float action) {
      branches_ += futures;
      return simulated_risk(*branch_, from, static_cast<int>(k), action, actions, branch_policy,
                            horizon, futures, seed);
    };
    // The policy's own action first: at share 0 it is the choice (nearest to itself).
    std::vector<float> cands{actions[k]};
    std::vector<double> share{share_of(actions[k])};
    if (share[0] == 0.0) continue;
    for (float c : candidates_) {
      if (c == actions[k]) continue;
      cands.push_back(c);
      share.push_back(share_of(c));
    }
    const int pick = choose(cands, share, actions[k]);
    if (pick != 0) {
      chosen[k] = cands[static_cast<std::size_t>(pick)];
      ++changed_;
    }
  }
  return chosen;
}

OracleFilter::Episode OracleFilter::run(std::uint64_t world_seed) {
  main_->reset(world_seed);
  branch_->reset(world_seed);
  judged_ = changed_ = branches_ = decisions_ = 0;
  while (!main_->env.done()) {
    const int n = main_->env.num_agents();
    std::vector<float> actions;
    if (n > 0) {
      actions = policy_.act(main_->env.observations().data(), n);
      actions = filter(
          actions,
          derive_seed(world_seed, kFutureStream + static_cast<std::uint64_t>(main_->env.steps())));
    }
    decisions_ += n;
    main_->step(actions);
  }
  Episode e;
  e.metrics = main_->env.backend().metrics();
  const double per = decisions_ > 0 ? 1.0 / static_cast<double>(decisions_) : 0.0;
  e.figures = {{"shield_rate", static_cast<double>(changed_) * per},
               {"oracle_judged", static_cast<double>(judged_)},
               {"oracle_branches", static_cast<double>(branches_)}};
  return e;
}

}  // namespace sacrwb::experiment
