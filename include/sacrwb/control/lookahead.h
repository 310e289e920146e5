// 'lookahead': an intersection manager that plans the order of passage with the simulator
// (docs/ordering.md). Every decision step it builds a model of its intersection from what it
// observes (the view's vehicles and its own grants; never a vehicle's coin or a human driver's
// traits), draws futures (arrivals at rates it estimated online from the arrivals it saw, and
// every human driver's hidden draws afresh), rolls each candidate order (control/ordering.h)
// out over the horizon in every future under its base rule ('aim_slots'), and applies the
// order whose vehicles spend the least time within reach: the time-integral of vehicles present
// plus the insertion backlog, which by Little's law is their total delay.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/control/ordering.h"

namespace sacrwb::control {

// Arrival rates per movement from the vehicles a manager saw appear, and the share of them it
// drives; both start from a prior so that the first decisions have a model.
class ArrivalEstimator {
 public:
  void reset() { *this = ArrivalEstimator{}; }
  // Counts the vehicles seen for the first time.
  void observe(const sim::TrafficView& view);
  // Rates, veh/h: (arrivals + prior_vph x prior_s) / (time observed + prior_s).
  std::array<double, sim::kNumMovements> rates_vph(double prior_vph, double prior_s) const;
  // The share of arrivals that the manager drives (prior: half, weighted as kPriorVehicles).
  double controlled_share() const;

 private:
  std::vector<char> seen_;  // by vehicle id
  std::array<std::int64_t, sim::kNumMovements> arrivals_{};
  std::int64_t controlled_ = 0, total_ = 0;
  double start_s_ = -1.0, last_s_ = 0.0;
};

class LookaheadController final : public Controller {
 public:
  explicit LookaheadController(const ControlConfig& cfg);
  std::string name() const override { return "lookahead"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;
  ZoneGuard* guard() override { return base_.guard(); }
  void begin_episode() override;
  std::vector<std::pair<std::string, double>> episode_metrics() const override;

  // One decision: the candidates scored (vehicle-seconds within reach, mean over futures) and
  // the one chosen, with the approach it is applied with. Changes nothing but the controller's
  // own decision count.
  struct Decision {
    std::vector<OrderCandidate> candidates;
    std::vector<double> scores;
    int chosen = 0;
    ZoneGuard::Ordering ordering;
    // aim.approach_blend, or lookahead.approach_blend where the chosen order scored less with
    // it (approach_score: that score; NaN where it was not scored).
    double approach_blend = 0.0;
    double approach_score = 0.0;
  };
  Decision decide(const sim::TrafficView& view) { return decide(view, true); }
  // The decision's candidates alone (scored = false: no rollout, scores empty, the first
  // candidate chosen with aim.approach_blend), or scored as above.
  Decision decide(const sim::TrafficView& view, bool scored);

  // A policy in the rollouts' place (a learned ordering policy): at every decision it picks the
  // candidate to apply and its approach; the rollouts run only where it asks for a label.
  class Chooser {
   public:
    virtual ~Chooser() = default;
    // Whether this decision is also scored by the rollouts (a label for the chooser).
    virtual bool wants_label(const sim::TrafficView& view) = 0;
    struct Choice {
      int candidate = 0;
      double approach_blend = 0.0;
    };
    // `planner` is decide(view, labelled): its candidates, and where labelled its scores.
    virtual Choice choose(const sim::TrafficView& view, const ZoneGuard& guard,
                          const OrderingRules& rules, const Decision& planner, bool labelled) = 0;
  };
  // Whether the manager of `cfg` scores the other approach at a decision now: one is
  // configured (lookahead.approach_blend differs from aim.approach_blend) and a human driver
  // is in view.
  static bool scores_other_approach(const sim::TrafficView& view, const ControlConfig& cfg);
  // Not owned; nullptr: the rollouts decide (the lookahead manager).
  void set_chooser(Chooser* chooser) { chooser_ = chooser; }
  const ControlConfig& config() const { return cfg_; }
  const ArrivalEstimator& arrivals() const { return arrivals_; }
  std::int64_t decisions() const { return decisions_; }

 private:
  struct Model;
  bool asking(const sim::TrafficView& view) const;
  // Vehicle-seconds within reach over the horizon in one future, candidate c applied with
  // ungranted controlled vehicles approaching at `approach` for lookahead.commit_s.
  double rollout(Model& model, int future, const OrderCandidate& c, double approach);
  double score(Model& model, const OrderCandidate& c, double approach);

  ControlConfig cfg_;
  std::vector<OrderRule> rules_;
  AimController base_;  // the real controller; its layer is the intersection's
  ArrivalEstimator arrivals_;
  std::shared_ptr<const OrderingRules> ordering_;  // immutable: copies share it
  const sim::Layout* ordering_layout_ = nullptr;
  std::int64_t decisions_ = 0, reordered_ = 0, candidates_ = 0, blended_ = 0;
  Chooser* chooser_ = nullptr;
};

}  // namespace sacrwb::control
