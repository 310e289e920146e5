// The learned-algorithm registry (experiment/algorithms.h): the built-in table, what registers
// beside it, and `sacrwb train`'s dispatch to the run's algorithm.
#include "sacrwb/experiment/algorithms.h"

#include <deque>
#include <mutex>

#include "checkpoint.h"
#include "learned_controller.h"
#include "ordering_trainer.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/policy.h"
#include "trainer_common.h"

namespace sacrwb::experiment {
namespace {

// Wang's method has its own conflict rule and trains on one scenario: the SAC algorithms'
// shield, outcome credit, social tail and curriculum are not its.
void validate_wang(const TrainConfig& cfg) {
  if (cfg.env.shield.active())
    throw ConfigError("", "shield.mode",
                      "'" + std::string(env::to_string(cfg.env.shield.mode)) +
                          "' is for algorithm = \"sac\"; wang uses \"off\"");
  if (cfg.env.reward.outcome_penalty > 0)
    throw ConfigError("", "reward.outcome_penalty", "is for algorithm = \"sac\"; wang uses 0");
  if (cfg.env.reward.lambda_near_miss > 0)
    throw ConfigError("", "reward.lambda_near_miss", "is for the SAC algorithms; wang uses 0");
  if (cfg.curriculum.active())
    throw ConfigError("", "curriculum", "is for the SAC algorithms; wang trains on one scenario");
  if (cfg.env.reward.social_tail_steps > 0)
    throw ConfigError("", "reward.social_tail_steps", "is for the SAC algorithms");
}

void validate_safe_sac(const TrainConfig& cfg) {
  if (cfg.env.shield.active())
    throw ConfigError("", "shield.mode",
                      "'" + std::string(env::to_string(cfg.env.shield.mode)) +
                          "': safe-sac always drives behind the safety layer (its [manager] "
                          "section); use off");
}

std::deque<LearnedAlgorithm> built_in() {
  std::deque<LearnedAlgorithm> table;
  table.push_back({kSacRwb, "SAC-RWB, see variant", "a SAC actor", train_sac, load_sac_controller,
                   export_sac_actor, nullptr, true, true, true});
  table.push_back({kWangDqn,
                   "Wang et al. 2025 go/stop DQN with a rule-based conflict check and arbitration",
                   "a go/stop Q-network",
                   [](RunSetup& run, const TrainOptions& o) { return train_wang(run, o); },
                   load_wang_controller, export_q_network, validate_wang, false, false, false});
  table.push_back({kSafeSac,
                   "the learned intersection manager: SAC behind the safety layer, "
                   "docs/manager.md",
                   "a SAC actor", train_sac, load_manager_controller, export_sac_actor,
                   validate_safe_sac, true, true, true});
  table.push_back({kOrderingPolicy,
                   "the learned ordering policy: the lookahead manager's choices of who goes "
                   "first, imitated (behaviour cloning, DAgger), docs/ordering.md",
                   "an ordering policy", train_ordering_policy, load_ordering_controller,
                   export_ordering_policy, validate_ordering_policy, false, false, false});
  return table;
}

// A deque: references handed out stay valid while others register.
struct Registry {
  std::mutex mutex;
  std::deque<LearnedAlgorithm> table = built_in();
};
Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

const LearnedAlgorithm& learned_algorithm(const std::string& name) {
  Registry& r = registry();
  {
    const std::lock_guard<std::mutex> lock(r.mutex);
    for (const LearnedAlgorithm& a : r.table)
      if (a.name == name) return a;
  }
  config::throw_bad_choice("algorithm", name, learned_algorithm_names());
}

std::vector<std::string> learned_algorithm_names() {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const LearnedAlgorithm& a : r.table) names.push_back(a.name);
  return names;
}

void register_learned_algorithm(LearnedAlgorithm algorithm) {
  if (algorithm.name.empty() || !algorithm.train || !algorithm.controller)
    throw Error("register_learned_algorithm: an algorithm needs a name, train and controller");
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const LearnedAlgorithm& a : r.table)
    if (a.name == algorithm.name)
      throw Error("register_learned_algorithm: '" + algorithm.name + "' is taken");
  r.table.push_back(std::move(algorithm));
}

TrainSummary train(const TrainOptions& o) {
  RunSetup run = open_run(o);
  set_torch_threads(static_cast<int>(run.cfg.train.threads));
  check_blas();
  const LearnedAlgorithm& learner = learned_algorithm(run.cfg.algorithm);
  if (run.group && !learner.distributed)
    throw Error("distributed training does not run algorithm = \"" + learner.name +
                "\"; run it in one process");
  return learner.train(run, o);
}

}  // namespace sacrwb::experiment
