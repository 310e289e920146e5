// The multi-agent intersection environment (docs/training.md) over any sim::Backend. Every
// vehicle the controller drives becomes an agent at the first decision step after it enters
// the control zone; all agents share one policy. step() takes one action per agent, advances
// one decision interval and returns one transition per agent with its reward components.
// An agent terminates when it crosses the stop line or is removed; the end of the episode is a
// truncation (bootstrap there). Outcome labels arrive later: 0 when a vehicle that was an
// agent leaves the box, 1 when it collides (or, in training mode, stops inside the box).
// On a grid of intersections (sim::Network) every intersection has its own agents, each
// observing its own intersection, and one step advances the whole network; agent ids are then
// network-wide (agent_id()).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "sacrwb/env/config.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/env/reward.h"
#include "sacrwb/sim/backend.h"
#include "sacrwb/sim/network.h"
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
  // r_near_miss of the closest pass after its terminal transition (0 unless
  // reward.lambda_near_miss is set): what OutcomeCredit adds to that transition.
  double near_miss = 0;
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
  using NetworkFactory = std::function<std::unique_ptr<sim::Network>(std::uint64_t seed)>;

  Environment(const EnvConfig& cfg, BackendFactory factory);
  // A network of `intersections` (the factory's networks must have that many).
  Environment(const EnvConfig& cfg, NetworkFactory factory, int intersections);

  int intersections() const { return static_cast<int>(nodes_.size()); }
  bool on_network() const { return static_cast<bool>(network_factory_); }
  // The network-wide agent id of vehicle `id` of intersection `node` (the vehicle's own id on
  // one intersection), and back.
  sim::VehicleId agent_id(int node, sim::VehicleId id) const { return id * intersections() + node; }
  int node_of(sim::VehicleId agent) const { return agent % intersections(); }
  sim::VehicleId local_id(sim::VehicleId agent) const { return agent / intersections(); }
  // Intersection `node` of the current episode (the backend itself on one intersection).
  sim::Backend& node(int k) { return network_ ? network_->node(k) : *backend_; }
  const sim::Backend& node(int k) const { return network_ ? network_->node(k) : *backend_; }
  // The episode's metrics so far: the backend's, or the network's totals.
  sim::Metrics metrics() const;
  // The same as named values; on a network the totals followed by the network's own figures
  // (travel time, trip delay, crossings: sim::NetworkMetrics).
  std::vector<std::pair<std::string, double>> metric_items() const;

  // Starts an episode on a fresh backend and observes the first agents.
  void reset(std::uint64_t seed);
  // One action per current agent, in agent order.
  const StepResult& step(const std::vector<float>& actions);
  // The same with one command per agent (discrete controllers); `recorded` is what each
  // transition stores as its action.
  const StepResult& step_commands(const std::vector<sim::Command>& commands,
                                  const std::vector<float>& recorded);
  // Throws InputError naming the first agent whose action is not finite (NaN or infinite), and
  // Error for a count other than one action per agent.
  void check_actions(const std::vector<float>& actions) const;
  // The summary the current agents' observations were built from (intersection 0's).
  const TrafficSummary& summary() const { return nodes_.front().summary; }
  // r_social of intersection `node` over the last step.
  double social_reward(int node) const { return nodes_.at(static_cast<std::size_t>(node)).social; }

  int obs_dim() const { return env::obs_dim(cfg_.obs); }
  int num_agents() const { return static_cast<int>(agents_.size()); }
  const std::vector<sim::VehicleId>& agent_ids() const { return agents_; }
  const std::vector<float>& observations() const { return obs_; }  // num_agents x obs_dim
  std::int64_t steps() const { return steps_; }
  bool done() const { return steps_ >= cfg_.episode_steps; }

  // Drives the vehicles the controller does not drive (rv_rate < 1), every sub-step.
  void set_background(sim::CommandSource* others) { background_ = others; }
  // Runs last in every sub-step over every vehicle's command of intersection `node` (the
  // safety layer of the kinematic shield modes); nullptr: none.
  void set_last_word(sim::CommandSource* last, int node = 0) { nodes_.at(node).last_word = last; }
  // The learned manager: `ask` runs on intersection `node` at every decision step (at reset
  // too), before the agents are observed (the manager asking ahead for reservations);
  // `granted` tells the observation which of its vehicles hold one. Either may be empty.
  void set_manager(std::function<void(const sim::TrafficView&)> ask, GrantLookup granted,
                   int node = 0) {
    nodes_.at(node).ask = std::move(ask);
    nodes_.at(node).granted = std::move(granted);
  }

  // The risk predictor sees `risk_obs` (a superset of the observation: foe features on)
  // instead of the observation; set before reset.
  void set_risk_observation(const ObsConfig& risk_obs);
  int risk_dim() const { return risk_states_ ? env::obs_dim(*risk_obs_cfg_) : obs_dim(); }
  // num_agents x risk_dim: the risk predictor's states of the current agents.
  const std::vector<float>& risk_observations() const { return risk_states_ ? risk_obs_ : obs_; }
  // Row `row` of a step's risk states.
  const float* prev_risk_row(const StepResult& r, int row) const {
    const std::vector<float>& m = risk_states_ ? r.prev_risk_obs : r.prev_obs;
    return m.data() + static_cast<std::size_t>(row) * risk_dim();
  }
  // Per current agent: a foe of a conflicting movement is inside the box (the conflict flag of
  // the reward).
  const std::vector<char>& conflict_flags() const { return conflicts_; }

  // Everything an episode has changed, for branching (one intersection of the built-in
  // simulator only: SUMO cannot copy its state). restore() needs an environment reset on the
  // same scenario.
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
    std::unordered_map<sim::VehicleId, double> controlled;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& snap);

  // The one intersection's backend; throws on a network (use node()).
  sim::Backend& backend();
  const EnvConfig& config() const { return cfg_; }
  const ObservationBuilder& builder() const { return *nodes_.front().builder; }

 private:
  // What the environment keeps of one intersection; vehicle ids are the intersection's own.
  struct Node {
    std::unique_ptr<ObservationBuilder> builder, risk_builder;
    sim::CommandSource* last_word = nullptr;
    std::function<void(const sim::TrafficView&)> ask;
    GrantLookup granted;
    TrafficSummary summary;
    // Every vehicle in the control zone or the box at s_t and its route position (r_social).
    std::vector<std::pair<sim::VehicleId, double>> near_box;
    // Were agents, outcome pending: each with r_near_miss of the closest pass since its last
    // transition (Outcome::near_miss).
    std::unordered_map<sim::VehicleId, double> controlled;
    double social = 0;  // r_social of the last step
    // r_near_miss of the last step's agents by local vehicle id (when its weight is not 0).
    std::unordered_map<sim::VehicleId, double> near_miss;
  };
  void observe();
  void advance();
  sim::World& world(const char* what) const;

  EnvConfig cfg_;
  BackendFactory factory_;
  NetworkFactory network_factory_;
  std::unique_ptr<sim::Backend> backend_;  // one intersection
  std::unique_ptr<sim::Network> network_;  // or a grid
  std::vector<Node> nodes_;
  std::optional<ObsConfig> risk_obs_cfg_;
  bool risk_states_ = false;     // the risk predictor has its own states (risk_obs_cfg_ set)
  std::vector<float> risk_obs_;  // num_agents x risk_dim, when risk_states_
  sim::CommandSource* background_ = nullptr;
  std::int64_t steps_ = 0;

  std::vector<sim::VehicleId> agents_;
  std::vector<float> obs_;
  std::vector<double> ranks_;    // per agent, read at s_t
  std::vector<char> conflicts_;  // per agent, read at s_t
  std::vector<double> pos_m_;    // per agent, route position at s_t (r_delay)
  StepResult result_;
};

}  // namespace sacrwb::env
