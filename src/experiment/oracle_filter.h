// The oracle filter (shield.mode = "oracle"; docs/risk-eval.md, "The oracle filter"): the
// simulated risk signal (branching.h) used at test time. At every decision each agent with a
// possible foe (a vehicle on a crossing or merging movement, in the control zone or on its
// path through the box; an agent with none keeps its action) takes, among its policy's
// action and risk.candidates, the one that collides in the fewest of risk.signal_futures
// branches of the true world from the present (each future resampled; the same futures for
// every candidate of an agent; ties to the candidate nearest the policy's action). It reads
// the whole true world and its future draws, which no vehicle or manager could: a measurement
// of what a perfect risk signal buys at test time, not a deployable shield. `eval` and
// `compare` run it on one intersection of the built-in simulator.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/training_env.h"
#include "sacrwb/sim/metrics.h"

namespace sacrwb::experiment {

// Throws ConfigError unless `cfg` (an evaluation's) can run the oracle filter: a SAC policy
// (algorithm sac, no manager), one intersection, the built-in simulator.
void check_oracle_filter(const TrainConfig& cfg, sim::BackendKind backend);

class OracleFilter {
 public:
  // `cfg`: the evaluation's config (test mode, episode_steps = the evaluation's steps).
  OracleFilter(const TrainConfig& cfg, PolicyFunction policy);

  struct Episode {
    sim::Metrics metrics;
    std::vector<std::pair<std::string, double>> figures;  // shield_rate, oracle_* counts
  };
  // One episode on the world of `world_seed` (the seed eval's controllers' worlds get).
  Episode run(std::uint64_t world_seed);

  // The candidate an agent takes: the lowest collision share, ties to the one nearest
  // `policy_action` (the policy's own action is candidates[0] by convention, share[0] its).
  static int choose(const std::vector<float>& candidates, const std::vector<double>& share,
                    float policy_action);

 private:
  std::vector<float> filter(const std::vector<float>& actions, std::uint64_t step_seed);

  TrainConfig cfg_;
  PolicyFunction policy_;
  std::unique_ptr<TrainingEnv> main_, branch_;
  std::vector<float> candidates_;
  std::int64_t judged_ = 0, changed_ = 0, branches_ = 0, decisions_ = 0;
};

}  // namespace sacrwb::experiment
