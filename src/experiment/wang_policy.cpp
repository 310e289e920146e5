// The trained Wang et al. baseline: greedy go/stop from the DQN, then the conflict rule and the
// arbitration, once per decision step.
#include "learned_controller.h"
#include "sacrwb/agents/dqn.h"
#include "sacrwb/env/wang.h"

namespace sacrwb::experiment {
namespace {

class WangPolicyController final : public LearnedController {
 public:
  WangPolicyController(std::unique_ptr<agents::Dqn> dqn, const TrainConfig& cfg)
      : LearnedController(cfg), dqn_(std::move(dqn)) {}
  std::string name() const override { return "wang"; }

  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    const AgentBatch& batch = observe(view, sink);
    const std::vector<int> choice =
        dqn_->act(batch.obs.data(), static_cast<std::int64_t>(batch.index.size()), 0.0);
    const env::WangDecision d = env::wang_decide(view.layout(), batch.summary, batch.movement,
                                                 choice, cfg_.env.reward.acc_max_mps2);
    for (std::size_t k = 0; k < batch.index.size(); ++k) sink.set(batch.index[k], d.commands[k]);
  }

 private:
  std::unique_ptr<agents::Dqn> dqn_;
};

}  // namespace

std::unique_ptr<control::Controller> make_wang_controller(std::unique_ptr<agents::Dqn> dqn,
                                                          const TrainConfig& cfg) {
  return std::make_unique<WangPolicyController>(std::move(dqn), cfg);
}

}  // namespace sacrwb::experiment
