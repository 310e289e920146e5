#include "sacrwb/env/environment.h"

#include <algorithm>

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
    : cfg_(cfg), factory_(std::move(factory)) {}

void Environment::set_risk_observation(const ObsConfig& risk_obs) {
  if (env::obs_dim(risk_obs) == env::obs_dim(cfg_.obs)) {
    risk_obs_cfg_.reset();  // the same states: the observation itself
  } else {
    risk_obs_cfg_ = risk_obs;
  }
  risk_builder_.reset();
}

sim::World& Environment::world(const char* what) const {
  auto* w = dynamic_cast<sim::World*>(backend_.get());
  if (!w)
    throw Error(std::string("Environment::") + what +
                ": only the built-in simulator can branch (SUMO cannot copy its state)");
  return *w;
}

Environment::Snapshot Environment::snapshot() const {
  return Snapshot{world("snapshot").snapshot(),
                  steps_,
                  agents_,
                  obs_,
                  risk_obs_,
                  ranks_,
                  conflicts_,
                  pos_m_,
                  near_box_,
                  summary_,
                  controlled_};
}

void Environment::restore(const Snapshot& s) {
  world("restore").restore(s.world);
  steps_ = s.steps;
  agents_ = s.agents;
  obs_ = s.obs;
  risk_obs_ = s.risk_obs;
  ranks_ = s.ranks;
  conflicts_ = s.conflicts;
  pos_m_ = s.pos_m;
  near_box_ = s.near_box;
  summary_ = s.summary;
  controlled_ = s.controlled;
}

void Environment::reset(std::uint64_t seed) {
  builder_.reset();
  risk_builder_.reset();
  backend_.reset();  // before the next one: SUMO holds one simulation per process
  backend_ = factory_(seed);
  builder_ = std::make_unique<ObservationBuilder>(cfg_.obs, cfg_.reward, backend_->config(),
                                                  backend_->layout());
  if (risk_obs_cfg_)
    risk_builder_ = std::make_unique<ObservationBuilder>(*risk_obs_cfg_, cfg_.reward,
                                                         backend_->config(), backend_->layout());
  steps_ = 0;
  controlled_.clear();
  backend_->clear_events();
  observe();
}

void Environment::observe() {
  const sim::TrafficView& view = *backend_;
  if (ask_) ask_(view);
  summary_ = builder_->summarize(view);
  const TrafficSummary& s = summary_;
  const double control = view.config().layout.control_distance_m;
  agents_.clear();
  ranks_.clear();
  conflicts_.clear();
  pos_m_.clear();
  near_box_.clear();
  for (const sim::ObservedVehicle& v : view.vehicles())
    if (v.d_m >= -control && !v.left_box) near_box_.push_back({v.id, v.pos_m});
  for (const sim::ObservedVehicle& v : view.vehicles())
    if (v.rl && v.movement < kDirections && v.in_control_zone(control)) agents_.push_back(v.id);
  std::sort(agents_.begin(), agents_.end());
  const int dim = builder_->dim();
  obs_.assign(agents_.size() * dim, 0.0f);
  if (risk_builder_) risk_obs_.assign(agents_.size() * risk_builder_->dim(), 0.0f);
  for (std::size_t k = 0; k < agents_.size(); ++k) {
    const int index = view.index_of(agents_[k]);
    const sim::ObservedVehicle& v = view.vehicles()[index];
    builder_->write(s, view, index, granted_, obs_.data() + k * dim);
    if (risk_builder_)
      risk_builder_->write(s, view, index, granted_, risk_obs_.data() + k * risk_builder_->dim());
    pos_m_.push_back(v.pos_m);
    ranks_.push_back(waiting_rank(s.mean_wait_s, v.movement));
    conflicts_.push_back(conflict_flag(view.layout(), s, v.movement));
    controlled_.insert(v.id);
  }
}

const StepResult& Environment::step(const std::vector<float>& actions) {
  if (actions.size() != agents_.size())
    throw Error("Environment::step: " + std::to_string(actions.size()) + " actions for " +
                std::to_string(agents_.size()) + " agents");
  const double acc_max = cfg_.reward.acc_max_mps2;
  std::vector<sim::Command> commands;
  std::vector<float> recorded;
  for (float a : actions) {
    recorded.push_back(std::clamp(a, -1.0f, 1.0f));
    commands.push_back(sim::Command::accel(acc_max * recorded.back()));
  }
  return step_commands(commands, recorded);
}

const StepResult& Environment::step_commands(const std::vector<sim::Command>& commands,
                                             const std::vector<float>& recorded) {
  if (!backend_) throw Error("Environment::step before reset");
  if (commands.size() != agents_.size() || recorded.size() != agents_.size())
    throw Error("Environment::step: " + std::to_string(commands.size()) + " commands for " +
                std::to_string(agents_.size()) + " agents");
  {
    sim::CommandSink sink = backend_->command_sink();
    for (std::size_t k = 0; k < agents_.size(); ++k)
      sink.set(backend_->index_of(agents_[k]), commands[k]);
  }
  backend_->clear_events();
  backend_->begin_decision_interval();
  Background background(background_, last_word_);
  backend_->advance_decision(background);
  ++steps_;

  result_.prev_obs.swap(obs_);
  result_.prev_risk_obs.swap(risk_obs_);
  const std::vector<sim::VehicleId> prev_agents = agents_;
  const std::vector<double> prev_ranks = ranks_;
  const std::vector<char> prev_conflicts = conflicts_;
  const std::vector<double> prev_pos = pos_m_;
  const double free_flow_m =
      backend_->config().world.v_max_mps * backend_->config().world.decision_interval_s;
  // r_social: over the vehicles near the box at s_t that are still in the world.
  double social = 0.0;
  int counted = 0;
  for (const auto& [id, pos] : near_box_) {
    const int i = backend_->index_of(id);
    if (i < 0) continue;
    social += lost_time_reward(backend_->vehicles()[i].pos_m - pos, free_flow_m);
    ++counted;
  }
  if (counted > 0) social /= counted;
  const sim::StepEvents& ev = backend_->events();
  const double interval = backend_->config().world.decision_interval_s;

  result_.transitions.clear();
  result_.outcomes.clear();
  result_.truncated = done();
  for (const auto& r : ev.removed)
    if (controlled_.erase(r.id)) result_.outcomes.push_back({r.id, true});
  for (const auto& e : ev.left_box)
    if (controlled_.erase(e.id)) result_.outcomes.push_back({e.id, false});

  observe();  // the next agents and their observations s_t+1
  for (std::size_t k = 0; k < prev_agents.size(); ++k) {
    const sim::VehicleId id = prev_agents[k];
    Transition t{id, static_cast<int>(k), -1, recorded[k], 0.0, {}, true};
    const int idx = backend_->index_of(id);
    double acc_integral = 0, driven_m = 0;
    if (idx >= 0) {
      acc_integral = backend_->vehicle_records()[idx].acc_integral;
      driven_m = backend_->vehicles()[idx].pos_m - prev_pos[k];
      const auto it = std::lower_bound(agents_.begin(), agents_.end(), id);
      if (it != agents_.end() && *it == id) {
        t.next_row = static_cast<int>(it - agents_.begin());
        t.terminated = false;
      }
    } else {
      for (const auto& r : ev.removed)
        if (r.id == id) acc_integral = r.acc_integral;
    }
    t.acc_mps2 = acc_integral / interval;
    t.parts = reward_parts(cfg_.reward, prev_ranks[k], prev_conflicts[k] != 0, t.acc_mps2);
    t.parts.delay = lost_time_reward(driven_m, free_flow_m);
    t.parts.social = social;
    result_.transitions.push_back(t);
  }
  return result_;
}

}  // namespace sacrwb::env
