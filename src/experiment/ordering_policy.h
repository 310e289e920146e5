// The learned ordering policy (docs/ordering.md, "A learned ordering policy"): the lookahead
// manager with a network in its rollouts' place. At every decision the network reads the
// vehicles within reach (control/ordering_observation.h) and picks one of the manager's
// candidate orders; the manager's rollouts are its teacher. Here: the labels (decisions the
// rollouts scored, recorded while the manager or the policy drives: behaviour cloning and
// DAgger) and imitation of them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/control/lookahead.h"
#include "sacrwb/control/ordering_observation.h"
#include "sacrwb/sim/config.h"
#include "sacrwb/sim/metrics.h"

namespace torch::serialize {
class InputArchive;
class OutputArchive;
}  // namespace torch::serialize

namespace sacrwb::experiment {

// The policy sees the vehicles this close before their stop line, or in the box, m: the
// control zone (30 m) and the queues behind it.
inline constexpr double kOrderingReach_m = 100.0;

// One decision the rollouts scored: with two or more candidates, or with a human driver in
// view, where they also score their choice with the other approach (docs/ordering.md, step 5).
struct OrderingLabel {
  control::OrderingObservation observation;
  std::vector<double> scores;     // vehicle-seconds within reach per candidate (less is better)
  int chosen = 0;                 // the rollouts' choice: the first of the least scores
  bool approach_scored = false;   // the other approach was scored for the chosen candidate
  bool approach_blended = false;  // ... and scored less: the rollouts applied it
};

class OrderingPolicy;

// Runs `steps` decision steps of the built-in simulator's world `seed` under the lookahead
// manager of `control` and records every decision the rollouts scored (OrderingLabel). With
// `driver` the policy's choices (candidate and approach) are applied and the rollouts only
// label them (DAgger); without, the rollouts' own (behaviour cloning). `metrics`, when given,
// receives the world's metrics of the episode.
std::vector<OrderingLabel> collect_ordering_labels(const sim::ScenarioConfig& scenario,
                                                   const control::ControlConfig& control,
                                                   std::uint64_t seed, int steps,
                                                   OrderingPolicy* driver = nullptr,
                                                   sim::Metrics* metrics = nullptr);

struct ImitationOptions {
  std::int64_t epochs = 40;
  std::int64_t batch = 64;
  double learning_rate = 1e-3;
  // Targets: softmax(-(score - least) / temperature) over the candidates, vehicle-seconds;
  // 0: uniform over the least scores. A temperature spares the policy the teacher's noise
  // between candidates that score nearly the same.
  double temperature_vs = 0.0;
  // Instead of the cross-entropy: the expected regret of the policy's distribution, the sum
  // over candidates of p_k (score_k - least score), which weighs each candidate by what it
  // costs rather than by whether it is the best (near ties cost nearly nothing).
  bool expected_regret = false;
  std::uint64_t seed = 1;
};

// The network's size (nn/ordering_net.h).
struct OrderingPolicyShape {
  std::int64_t d_model = 64, heads = 4, layers = 2, ffn = 128;
  bool operator==(const OrderingPolicyShape& o) const {
    return d_model == o.d_model && heads == o.heads && layers == o.layers && ffn == o.ffn;
  }
};

class OrderingPolicy {
 public:
  explicit OrderingPolicy(std::uint64_t seed, OrderingPolicyShape shape = {});
  ~OrderingPolicy();
  OrderingPolicy(OrderingPolicy&&) noexcept;
  OrderingPolicy& operator=(OrderingPolicy&&) noexcept;

  struct Pick {
    int candidate = 0;   // the first of the largest order logits
    bool blend = false;  // with it, approach at the other blend (its approach logit > 0)
  };
  Pick pick(const control::OrderingObservation& observation);
  int choose(const control::OrderingObservation& observation) {
    return pick(observation).candidate;
  }
  // Cross-entropy toward the rollouts' best candidates (tied best share the target), plus
  // where the approach was scored the binary cross-entropy of the chosen candidate's approach
  // logit toward the rollouts' approach; returns the last epoch's mean loss.
  double imitate(const std::vector<OrderingLabel>& labels, const ImitationOptions& options);
  // Over the labels with two or more candidates: the share where the pick scores the least
  // (a tie with the rollouts' choice counts: equally good to the teacher).
  double agreement(const std::vector<OrderingLabel>& labels);
  // Over the labels with the approach scored: the share where the approach logit of the
  // rollouts' candidate agrees with their approach.
  double approach_agreement(const std::vector<OrderingLabel>& labels);
  // The network and its shape, in a checkpoint file (core/checkpoint_file.h) written
  // atomically; load throws InputError naming the file for one that is not such a policy.
  void save(const std::string& path) const;
  static OrderingPolicy load(const std::string& path);
  // The same two entries inside an archive of a run's checkpoint; read throws Error naming the
  // entry (call it inside read_checkpoint, which names the file).
  void write(torch::serialize::OutputArchive& archive) const;
  static OrderingPolicy read(torch::serialize::InputArchive& archive, const std::string& path);
  // An independent copy with the same parameters (one per labelling thread).
  OrderingPolicy clone() const;
  OrderingPolicyShape shape() const;

  // The mean of (pick's score - least score) over the labels with two or more candidates,
  // vehicle-seconds: what the policy's choices cost against the teacher's, in its own measure.
  double regret_vs(const std::vector<OrderingLabel>& labels);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The lookahead manager with `policy` choosing every decision's candidate in place of its
// rollouts (none run): the learned ordering policy as a controller. Its approach, as the
// manager's: aim.approach_blend, or lookahead.approach_blend where the policy says so while a
// human driver is in view.
class OrderingPolicyController final : public control::Controller {
 public:
  OrderingPolicyController(std::shared_ptr<OrderingPolicy> policy,
                           const control::ControlConfig& cfg);
  OrderingPolicyController(const OrderingPolicyController&) = delete;
  OrderingPolicyController& operator=(const OrderingPolicyController&) = delete;
  std::string name() const override { return "ordering_policy"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    manager_.command(view, sink);
  }
  control::ZoneGuard* guard() override { return manager_.guard(); }
  void begin_episode() override { manager_.begin_episode(); }
  std::vector<std::pair<std::string, double>> episode_metrics() const override {
    return manager_.episode_metrics();
  }
  std::int64_t decisions() const { return manager_.decisions(); }

 private:
  class Chooser final : public control::LookaheadController::Chooser {
   public:
    Chooser(std::shared_ptr<OrderingPolicy> policy, const control::ControlConfig& cfg)
        : policy_(std::move(policy)), cfg_(cfg) {}
    bool wants_label(const sim::TrafficView&) override { return false; }
    Choice choose(const sim::TrafficView& view, const control::ZoneGuard& guard,
                  const control::OrderingRules& rules,
                  const control::LookaheadController::Decision& planner, bool) override;

   private:
    std::shared_ptr<OrderingPolicy> policy_;
    control::ControlConfig cfg_;
  };
  Chooser chooser_;
  control::LookaheadController manager_;
};

}  // namespace sacrwb::experiment
