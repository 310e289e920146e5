// What the learned controllers share: one batched observation of the controlled vehicles in
// the control zone per decision step.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::agents {
class Dqn;
}

namespace sacrwb::experiment {

// The controlled vehicles in the zone and their observations, for one batched forward pass.
struct AgentBatch {
  env::TrafficSummary summary;
  std::vector<int> index;
  std::vector<sim::MovementId> movement;
  std::vector<float> obs;
};

// Fills `out` with the controlled vehicles in the zone; right turns (uncontrolled) are told
// to drive on. `granted` feeds the manager features (empty: no vehicle holds a reservation).
void collect_agents(const sim::TrafficView& view, const env::ObservationBuilder& builder,
                    sim::CommandSink& sink, AgentBatch& out, const env::GrantLookup& granted = {});

// A learned policy acting once per decision step on the observations of its agents.
class LearnedController : public control::Controller {
 public:
  explicit LearnedController(const TrainConfig& cfg) : cfg_(cfg) {}
  bool every_substep() const override { return false; }
  // The intersections of a grid share one policy network: their commands run one at a time.
  bool concurrent() const override { return false; }
  // The run the policy was loaded from, which a non-finite action's error names.
  void set_source(std::string run_dir) { source_ = std::move(run_dir); }

 protected:
  // Builds this step's agent batch (the builder is made from the view's layout on first use
  // and again whenever the layout is another one: a network is made anew every episode).
  const AgentBatch& observe(const sim::TrafficView& view, sim::CommandSink& sink,
                            const env::GrantLookup& granted = {});
  // Throws Error naming the run, the decision step and the vehicle of the first action in `a`
  // (one per agent of `batch`) that is not finite: a clamp would pass NaN on as full throttle.
  void check_actions(const std::vector<float>& a, const AgentBatch& batch,
                     const sim::TrafficView& view) const;
  TrainConfig cfg_;

 private:
  std::string source_ = "the policy";
  std::unique_ptr<env::ObservationBuilder> builder_;
  const sim::Layout* builder_layout_ = nullptr;  // the layout builder_ reads
  AgentBatch batch_;
};

// The trained Wang et al. baseline as a controller (wang_policy.cpp).
std::unique_ptr<control::Controller> make_wang_controller(std::unique_ptr<agents::Dqn> dqn,
                                                          const TrainConfig& cfg);

// A trained run of each built-in algorithm (experiment/algorithms.h) as a controller, read
// from RUN_DIR/checkpoint.pt (sac_policy.cpp): SAC-RWB behind its shield, the learned manager
// behind its safety layer (manager.policy = fixed needs no checkpoint), Wang's DQN.
std::unique_ptr<control::Controller> load_sac_controller(const std::string& run_dir,
                                                         const TrainConfig& cfg);
std::unique_ptr<control::Controller> load_manager_controller(const std::string& run_dir,
                                                             const TrainConfig& cfg);
std::unique_ptr<control::Controller> load_wang_controller(const std::string& run_dir,
                                                          const TrainConfig& cfg);

}  // namespace sacrwb::experiment
