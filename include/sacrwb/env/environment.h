// The multi-agent intersection environment (docs/training.md) over any sim::Backend. Every
// vehicle the controller drives becomes an agent at the first decision step after it enters
// the control zone; all agents share one policy. step() takes one action per agent, advances
// one decision interval and returns one transition per agent with its reward components.
// An agent terminates when it crosses the stop line or is removed; the end of the episode is a
// truncation (bootstrap there). Outcome labels arrive later: 0 when a vehicle that was an
// agent leaves the box, 1 when it collides (or, in training mode, stops inside the box).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <unordered_set>
#include <vector>

#include "sacrwb/env/config.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/env/reward.h"
#include "sacrwb/sim/backend.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::env {

struct Transition {
  sim::VehicleId id;
  int obs_row;      // row of s_t in StepResult::prev_obs
  int next_row;     // row of s_t+1 in Environment::observations(), -1 when terminated
  float action;     // in [-1, 1]
  double acc_mps2;  // applied, averaged over the interval
  RewardParts parts;
  bool terminated;
};

struct Outcome {
  sim::VehicleId id;
  bool collision;  // 1 = collided (or stopped in the box in training mode), 0 = left safely
};

struct StepResult {
  std::vector<float> prev_obs;  // the observations the actions were chosen on (n x dim)
  // The risk predictor's states at the same instant (n x risk_dim), when they differ from
  // prev_obs (Environment::set_risk_observation); empty otherwise.
  std::vector<float> prev_risk_obs;
  std::vector<Transition> transitions;
  std::vector<Outcome> outcomes;
  bool truncated = false;
};

class Environment {
 public:
  using BackendFactory = std::function<std::unique_ptr<sim::Backend>(std::uint64_t seed)>;

  Environment(const EnvConfig& cfg, BackendFactory factory);

  // Starts an episode on a fresh backend and observes the first agents.
  void reset(std::uint64_t seed);
  // One action per current agent, in agent order.
  const StepResult& step(const std::vector<float>& actions);
  // The same with one command per agent (discrete controllers); `recorded` is what each
  // transition stores as its action.
  const StepResult& step_commands(const std::vector<sim::Command>& commands,
                                  const std::vector<float>& recorded);
  // The summary the current agents' observations were built from.
  const TrafficSummary& summary() const { return summary_; }

  int obs_dim() const { return builder_->dim(); }
  int num_agents() const { return static_cast<int>(agents_.size()); }
  const std::vector<sim::VehicleId>& agent_ids() const { return agents_; }
  const std::vector<float>& observations() const { return obs_; }  // num_agents x obs_dim
  std::int64_t steps() const { return steps_; }
  bool done() const { return steps_ >= cfg_.episode_steps; }

  // Drives the vehicles the controller does not drive (rv_rate < 1), every sub-step.
  void set_background(sim::CommandSource* others) { background_ = others; }
  // Runs last in every sub-step over every vehicle's command (the safety layer of the
  // kinematic shield modes); nullptr: none.
  void set_last_word(sim::CommandSource* last) { last_word_ = last; }
  // The learned manager: `ask` runs on the world at every decision step (at reset too), before
  // the agents are observed (the manager asking ahead for reservations); `granted` tells the
  // observation which vehicles hold one. Either may be empty.
  void set_manager(std::function<void(const sim::TrafficView&)> ask, GrantLookup granted) {
    ask_ = std::move(ask);
    granted_ = std::move(granted);
  }

  // The risk predictor sees `risk_obs` (a superset of the observation: foe features on)
  // instead of the observation; set before reset.
  void set_risk_observation(const ObsConfig& risk_obs);
  int risk_dim() const { return risk_builder_ ? risk_builder_->dim() : obs_dim(); }
  // num_agents x risk_dim: the risk predictor's states of the current agents.
  const std::vector<float>& risk_observations() const { return risk_builder_ ? risk_obs_ : obs_; }
  // Row `row` of a step's risk states.
  const float* prev_risk_row(const StepResult& r, int row) const {
    const std::vector<float>& m = risk_builder_ ? r.prev_risk_obs : r.prev_obs;
    return m.data() + static_cast<std::size_t>(row) * risk_dim();
  }
  // Per current agent: a foe of a conflicting movement is inside the box (the conflict flag of
  // the reward).
  const std::vector<char>& conflict_flags() const { return conflicts_; }

  // Everything an episode has changed, for branching (built-in simulator only: SUMO cannot
  // copy its state). restore() needs an environment reset on the same scenario.
  struct Snapshot {
    sim::World::Snapshot world;
    std::int64_t steps = 0;
    std::vector<sim::VehicleId> agents;
    std::vector<float> obs, risk_obs;
    std::vector<double> ranks;
    std::vector<char> conflicts;
    std::vector<double> pos_m;
    std::vector<std::pair<sim::VehicleId, double>> near_box;
    TrafficSummary summary;
    std::unordered_set<sim::VehicleId> controlled;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& snap);

  sim::Backend& backend() { return *backend_; }
  const EnvConfig& config() const { return cfg_; }
  const ObservationBuilder& builder() const { return *builder_; }

 private:
  void observe();
  sim::World& world(const char* what) const;

  EnvConfig cfg_;
  BackendFactory factory_;
  std::unique_ptr<sim::Backend> backend_;
  std::unique_ptr<ObservationBuilder> builder_;
  std::optional<ObsConfig> risk_obs_cfg_;
  std::unique_ptr<ObservationBuilder> risk_builder_;
  std::vector<float> risk_obs_;  // num_agents x risk_dim, when risk_builder_ is set
  sim::CommandSource* background_ = nullptr;
  sim::CommandSource* last_word_ = nullptr;
  std::int64_t steps_ = 0;

  std::vector<sim::VehicleId> agents_;
  std::vector<float> obs_;
  std::vector<double> ranks_;    // per agent, read at s_t
  std::vector<char> conflicts_;  // per agent, read at s_t
  std::vector<double> pos_m_;    // per agent, route position at s_t (r_delay)
  // Every vehicle in the control zone or the box at s_t and its route position (r_social).
  std::vector<std::pair<sim::VehicleId, double>> near_box_;
  std::function<void(const sim::TrafficView&)> ask_;
  GrantLookup granted_;
  TrafficSummary summary_;
  std::unordered_set<sim::VehicleId> controlled_;  // were agents, outcome pending
  StepResult result_;
};

}  // namespace sacrwb::env
