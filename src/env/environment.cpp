#include "sacrwb/env/environment.h"

#include <algorithm>
#include <cmath>

#include "sacrwb/core/error.h"

namespace sacrwb::env {
namespace {

// Commands for the vehicles outside the agent set, every sub-step; agents keep theirs, unless
// the last word (the safety layer) changes them.
class Background final : public sim::CommandSource {
 public:
  Background(sim::CommandSource* others, sim::CommandSource* last_word)
      : others_(others), last_word_(last_word) {}
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    if (others_) {
      sim::CommandSink uncontrolled = sink.with(sim::CommandSink::Accept::kUncontrolled);
      others_->command(view, uncontrolled);
    }
    if (last_word_) last_word_->command(view, sink);
  }

 private:
  sim::CommandSource* others_;
  sim::CommandSource* last_word_;
};

}  // namespace

Environment::Environment(const EnvConfig& cfg, BackendFactory factory)
    : cfg_(cfg), factory_(std::move(factory)), nodes_(1) {}

Environment::Environment(const EnvConfig& cfg, NetworkFactory factory, int intersections)
    : cfg_(cfg),
      network_factory_(std::move(factory)),
      nodes_(static_cast<std::size_t>(intersections)) {
  if (intersections < 1) throw Error("Environment: a network needs at least one intersection");
}

void Environment::set_risk_observation(const ObsConfig& risk_obs) {
  if (env::obs_dim(risk_obs) == env::obs_dim(cfg_.obs)) {
    risk_obs_cfg_.reset();  // the same states: the observation itself
  } else {
    risk_obs_cfg_ = risk_obs;
  }
  risk_states_ = risk_obs_cfg_.has_value();
  for (Node& n : nodes_) n.risk_builder.reset();
}

sim::Backend& Environment::backend() {
  if (network_ || !backend_)
    throw Error(network_ ? "Environment::backend: a network has " +
                               std::to_string(intersections()) + " intersections (use node())"
                         : std::string("Environment::backend before reset"));
  return *backend_;
}

sim::Metrics Environment::metrics() const {
  if (network_) return network_->metrics().totals;
  if (!backend_) throw Error("Environment::metrics before reset");
  return backend_->metrics();
}

std::vector<std::pair<std::string, double>> Environment::metric_items() const {
  return network_ ? network_->metrics().items() : metrics().items();
}

sim::World& Environment::world(const char* what) const {
  auto* w = dynamic_cast<sim::World*>(backend_.get());
  if (!w)
    throw Error(std::string("Environment::") + what +
                (network_
                     ? ": a network cannot branch (one intersection only)"
                     : ": only the built-in simulator can branch (SUMO cannot copy its state)"));
  return *w;
}

Environment::Snapshot Environment::snapshot() const {
  const Node& n = nodes_.front();
  return Snapshot{world("snapshot").snapshot(),
                  steps_,
                  agents_,
                  obs_,
                  risk_obs_,
                  ranks_,
                  conflicts_,
                  pos_m_,
                  n.near_box,
                  n.summary,
                  n.controlled};
}

void Environment::restore(const Snapshot& s) {
  world("restore").restore(s.world);
  Node& n = nodes_.front();
  steps_ = s.steps;
  agents_ = s.agents;
  obs_ = s.obs;
  risk_obs_ = s.risk_obs;
  ranks_ = s.ranks;
  conflicts_ = s.conflicts;
  pos_m_ = s.pos_m;
  n.near_box = s.near_box;
  n.summary = s.summary;
  n.controlled = s.controlled;
}

void Environment::reset(std::uint64_t seed) {
  for (Node& n : nodes_) {
    n.builder.reset();
    n.risk_builder.reset();
    n.controlled.clear();
  }
  backend_.reset();  // before the next one: SUMO holds one simulation per process
  network_.reset();
  if (network_factory_) {
    network_ = network_factory_(seed);
    if (network_->size() != intersections())
      throw Error("Environment: the network has " + std::to_string(network_->size()) +
                  " intersections, not " + std::to_string(intersections()));
  } else {
    backend_ = factory_(seed);
  }
  for (int k = 0; k < intersections(); ++k) {
    Node& n = nodes_[static_cast<std::size_t>(k)];
    const sim::Backend& b = node(k);
    n.builder = std::make_unique<ObservationBuilder>(cfg_.obs, cfg_.reward, b.config(), b.layout());
    if (risk_states_)
      n.risk_builder =
          std::make_unique<ObservationBuilder>(*risk_obs_cfg_, cfg_.reward, b.config(), b.layout());
  }
  steps_ = 0;
  if (network_)
    network_->clear_events();
  else
    backend_->clear_events();
  observe();
}

void Environment::observe() {
  agents_.clear();
  ranks_.clear();
  conflicts_.clear();
  pos_m_.clear();
  for (int k = 0; k < intersections(); ++k) {
    Node& n = nodes_[static_cast<std::size_t>(k)];
    const sim::TrafficView& view = node(k);
    if (n.ask) n.ask(view);
    n.summary = n.builder->summarize(view);
    const double control = view.config().layout.control_distance_m;
    const double reach = cfg_.reward.social_reach_m > 0.0 ? cfg_.reward.social_reach_m : control;
    n.near_box.clear();
    for (const sim::ObservedVehicle& v : view.vehicles())
      if (v.d_m >= -reach && !v.left_box) n.near_box.push_back({v.id, v.pos_m});
    for (const sim::ObservedVehicle& v : view.vehicles())
      if (v.controlled && v.movement < kDirections && v.in_control_zone(control))
        agents_.push_back(agent_id(k, v.id));
  }
  std::sort(agents_.begin(), agents_.end());
  const int dim = obs_dim();
  obs_.assign(agents_.size() * dim, 0.0f);
  if (risk_states_) risk_obs_.assign(agents_.size() * risk_dim(), 0.0f);
  for (std::size_t k = 0; k < agents_.size(); ++k) {
    const int at = node_of(agents_[k]);
    Node& n = nodes_[static_cast<std::size_t>(at)];
    const sim::TrafficView& view = node(at);
    const int index = view.index_of(local_id(agents_[k]));
    const sim::ObservedVehicle& v = view.vehicles()[index];
    n.builder->write(n.summary, view, index, n.granted, obs_.data() + k * dim);
    if (risk_states_)
      n.risk_builder->write(n.summary, view, index, n.granted, risk_obs_.data() + k * risk_dim());
    pos_m_.push_back(v.pos_m);
    ranks_.push_back(waiting_rank(n.summary.mean_wait_s, v.movement));
    conflicts_.push_back(conflict_flag(view.layout(), n.summary, v.movement));
    n.controlled.emplace(v.id, 0.0);
  }
}

void Environment::check_actions(const std::vector<float>& actions) const {
  if (actions.size() != agents_.size())
    throw Error("Environment::step: " + std::to_string(actions.size()) + " actions for " +
                std::to_string(agents_.size()) + " agents");
  // std::clamp passes NaN through, and the simulator's limits then read it as full throttle.
  for (std::size_t k = 0; k < actions.size(); ++k)
    if (!std::isfinite(actions[k]))
      throw InputError("the action of agent " + std::to_string(agents_[k]) + " is " +
                       (std::isnan(actions[k]) ? "NaN" : "infinite") +
                       "; actions are finite numbers in [-1, 1]");
}

const StepResult& Environment::step(const std::vector<float>& actions) {
  const double acc_max = cfg_.reward.acc_max_mps2;
  std::vector<sim::Command> commands;
  std::vector<float> recorded;
  check_actions(actions);
  for (float a : actions) {
    recorded.push_back(std::clamp(a, -1.0f, 1.0f));
    commands.push_back(sim::Command::accel(acc_max * recorded.back()));
  }
  return step_commands(commands, recorded);
}

// One decision interval of every intersection, each behind its own last word.
void Environment::advance() {
  if (!network_) {
    backend_->clear_events();
    backend_->begin_decision_interval();
    Background background(background_, nodes_.front().last_word);
    backend_->advance_decision(background);
    return;
  }
  network_->clear_events();
  network_->begin_decision_interval();
  std::vector<Background> backgrounds;
  backgrounds.reserve(nodes_.size());
  std::vector<sim::CommandSource*> sources;
  for (const Node& n : nodes_) {
    backgrounds.emplace_back(background_, n.last_word);
    sources.push_back(&backgrounds.back());
  }
  const int substeps = network_->config().world.substeps_per_decision();
  for (int i = 0; i < substeps; ++i) network_->substep(sources);
}

const StepResult& Environment::step_commands(const std::vector<sim::Command>& commands,
                                             const std::vector<float>& recorded) {
  if (!backend_ && !network_) throw Error("Environment::step before reset");
  if (commands.size() != agents_.size() || recorded.size() != agents_.size())
    throw Error("Environment::step: " + std::to_string(commands.size()) + " commands for " +
                std::to_string(agents_.size()) + " agents");
  for (std::size_t k = 0; k < agents_.size(); ++k) {
    sim::Backend& b = node(node_of(agents_[k]));
    sim::CommandSink sink = b.command_sink();
    sink.set(b.index_of(local_id(agents_[k])), commands[k]);
  }
  advance();
  ++steps_;

  result_.prev_obs.swap(obs_);
  result_.prev_risk_obs.swap(risk_obs_);
  const std::vector<sim::VehicleId> prev_agents = agents_;
  const std::vector<double> prev_ranks = ranks_;
  const std::vector<char> prev_conflicts = conflicts_;
  const std::vector<double> prev_pos = pos_m_;
  const sim::ScenarioConfig& scenario = node(0).config();
  const double free_flow_m = scenario.world.v_max_mps * scenario.world.decision_interval_s;
  const double interval = scenario.world.decision_interval_s;
  result_.transitions.clear();
  result_.outcomes.clear();
  result_.truncated = done();
  for (int k = 0; k < intersections(); ++k) {
    Node& n = nodes_[static_cast<std::size_t>(k)];
    const sim::Backend& b = node(k);
    // r_social: over the vehicles near the box at s_t that are still at the intersection.
    double social = 0.0;
    int counted = 0;
    for (const auto& [id, pos] : n.near_box) {
      const int i = b.index_of(id);
      if (i < 0) continue;
      social += lost_time_reward(b.vehicles()[i].pos_m - pos, free_flow_m);
      ++counted;
    }
    const double scale = cfg_.reward.social_scale_veh;
    n.social = scale > 0.0 ? social / scale : counted > 0 ? social / counted : 0.0;
    const sim::StepEvents& ev = b.events();
    n.near_miss.clear();
    if (cfg_.reward.lambda_near_miss != 0.0) {
      // A pass goes to the transition of this step's agent, or waits for the outcome of a
      // vehicle past its stop line.
      auto closest = [&](sim::VehicleId id, double r) {
        double* best = nullptr;
        if (std::binary_search(prev_agents.begin(), prev_agents.end(), agent_id(k, id)))
          best = &n.near_miss[id];
        else if (const auto it = n.controlled.find(id); it != n.controlled.end())
          best = &it->second;
        if (best) *best = std::max(*best, r);
      };
      for (const sim::PetEvent& e : ev.pet) {
        closest(e.id, near_miss_reward(e.pet_s));
        closest(e.other, near_miss_reward(e.pet_s));
      }
      for (const sim::CollisionEvent& c : ev.collisions) {
        closest(c.a, 1.0);
        closest(c.b, 1.0);
      }
    }
    auto outcome = [&](sim::VehicleId id, bool collision) {
      const auto it = n.controlled.find(id);
      if (it == n.controlled.end()) return;
      result_.outcomes.push_back({agent_id(k, id), collision, it->second});
      n.controlled.erase(it);
    };
    for (const auto& r : ev.removed) outcome(r.id, true);
    for (const auto& e : ev.left_box) outcome(e.id, false);
  }

  observe();  // the next agents and their observations s_t+1
  for (std::size_t k = 0; k < prev_agents.size(); ++k) {
    const sim::VehicleId id = prev_agents[k];
    const int at = node_of(id);
    const sim::Backend& b = node(at);
    Transition t{id, static_cast<int>(k), -1, recorded[k], 0.0, {}, true};
    const int idx = b.index_of(local_id(id));
    double acc_integral = 0, driven_m = 0;
    if (idx >= 0) {
      acc_integral = b.vehicle_records()[idx].acc_integral;
      driven_m = b.vehicles()[idx].pos_m - prev_pos[k];
      const auto it = std::lower_bound(agents_.begin(), agents_.end(), id);
      if (it != agents_.end() && *it == id) {
        t.next_row = static_cast<int>(it - agents_.begin());
        t.terminated = false;
      }
    } else {
      for (const auto& r : b.events().removed)
        if (r.id == local_id(id)) acc_integral = r.acc_integral;
    }
    t.acc_mps2 = acc_integral / interval;
    t.parts = reward_parts(cfg_.reward, prev_ranks[k], prev_conflicts[k] != 0, t.acc_mps2);
    t.parts.delay = lost_time_reward(driven_m, free_flow_m);
    const Node& n = nodes_[static_cast<std::size_t>(at)];
    t.parts.social = n.social;
    if (const auto it = n.near_miss.find(local_id(id)); it != n.near_miss.end())
      t.parts.near_miss = it->second;
    result_.transitions.push_back(t);
  }
  return result_;
}

}  // namespace sacrwb::env
