// The trained SAC policy as a controller, behind the run's shield, and the policy loader that
// `eval`, `compare` and `replay` use for every learned algorithm.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "adversary.h"
#include "checkpoint.h"
#include "learned_controller.h"
#include "manager_drive.h"
#include "sacrwb/agents/dqn.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/algorithms.h"
#include "sacrwb/experiment/policy.h"
#include "shielding.h"

namespace sacrwb::experiment {
namespace {

// The SAC policy, behind the run's shield (shield.mode; off = the paper): the risk rule scores
// candidate actions with the run's predictor on each agent's (state, applied action) history.
class SacPolicyController final : public LearnedController {
 public:
  // `sac` is null for a scripted adversary (manager.policy).
  SacPolicyController(std::unique_ptr<agents::Sac> sac, std::unique_ptr<agents::RiskPredictor> risk,
                      const TrainConfig& cfg)
      : LearnedController(cfg),
        sac_(std::move(sac)),
        adversary_(cfg.manager.policy),
        risk_(std::move(risk)),
        history_(cfg.risk.history, cfg.risk_state_dim()),
        shield_(cfg.env.shield, cfg.env.reward.acc_max_mps2,
                risk_ ? RiskModel([this](const float* x, const bool* valid, std::int64_t n) {
                  return risk_->predict(x, valid, n);
                })
                      : RiskModel()),
        guard_(make_kinematic_guard(cfg.env.shield, cfg.control)) {}
  std::string name() const override {
    return sac_ ? "sac" : std::string("sac-") + to_string(cfg_.manager.policy);
  }
  control::ZoneGuard* guard() override { return guard_.get(); }

  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    const AgentBatch& batch = observe(view, sink);
    const std::int64_t n = static_cast<std::int64_t>(batch.index.size());
    const std::vector<float> a =
        sac_ ? sac_->act(batch.obs.data(), n, true) : adversary_.act(view, batch.index);
    check_actions(a, batch, view);
    if (!shield_.active()) {
      for (std::int64_t k = 0; k < n; ++k)
        sink.set(batch.index[k], sim::Command::accel(cfg_.env.reward.acc_max_mps2 * a[k]));
      return;
    }
    std::vector<sim::VehicleId> ids;
    for (int i : batch.index) ids.push_back(view.vehicles()[i].id);
    if (guard_) shield_.add_interventions(guard_->take_braked());
    const float* states = risk_states(view, batch);
    shield_.apply(view, ids, states, a, history_, view.config().world.decision_interval_s);
    const std::int64_t dim = history_.dim() - 1;
    for (std::int64_t k = 0; k < n; ++k) {
      sink.set(batch.index[k], shield_.commands()[k]);
      if (risk_) history_.append(ids[k], states + k * dim, shield_.recorded()[k]);
    }
    // Agents are in the zone until they cross: histories of the others are complete.
    for (sim::VehicleId id : seen_)
      if (std::find(ids.begin(), ids.end(), id) == ids.end()) history_.forget(id);
    seen_ = ids;
  }

  void begin_episode() override {
    adversary_.begin_episode();
    shield_.reset_counts();
    if (guard_) guard_->reset();
    for (sim::VehicleId id : seen_) history_.forget(id);
    seen_.clear();
  }
  std::vector<std::pair<std::string, double>> episode_metrics() const override {
    std::vector<std::pair<std::string, double>> out{{"shield_rate", shield_.rate()}};
    if (guard_) {
      const control::ZoneGuard::Counts& c = guard_->counts();
      out.push_back({"guard_holds", static_cast<double>(c.holds)});
      out.push_back({"guard_cycle_breaks", static_cast<double>(c.cycle_breaks)});
    }
    return out;
  }

 private:
  // The predictor's states of the batch: the observations themselves (risk.input = paper) or
  // those with the conflicting movements' nearest vehicles (extended).
  const float* risk_states(const sim::TrafficView& view, const AgentBatch& batch) {
    const int dim = cfg_.risk_state_dim();
    if (dim == env::obs_dim(cfg_.env.obs)) return batch.obs.data();
    if (!risk_builder_ || risk_builder_layout_ != &view.layout()) {  // see observe()
      risk_builder_ = std::make_unique<env::ObservationBuilder>(
          cfg_.risk_observation(), cfg_.env.reward, view.config(), view.layout());
      risk_builder_layout_ = &view.layout();
    }
    risk_obs_.assign(batch.index.size() * static_cast<std::size_t>(dim), 0.0f);
    for (std::size_t k = 0; k < batch.index.size(); ++k)
      risk_builder_->write(batch.summary, view, batch.index[k], {}, risk_obs_.data() + k * dim);
    return risk_obs_.data();
  }

  std::unique_ptr<agents::Sac> sac_;
  Adversary adversary_;
  std::unique_ptr<agents::RiskPredictor> risk_;
  std::unique_ptr<env::ObservationBuilder> risk_builder_;
  const sim::Layout* risk_builder_layout_ = nullptr;
  std::vector<float> risk_obs_;
  agents::TrajectoryLog history_;
  std::vector<sim::VehicleId> seen_;
  DecisionShield shield_;
  std::unique_ptr<control::ZoneGuard> guard_;
};

// The learned intersection manager (algorithm safe-sac, docs/manager.md): before each decision
// it asks the safety layer for reservations for every controlled lane head (as 'aim' does);
// the policy then picks every agent's acceleration, which the layer overrides where a
// reservation or a hold decides. manager.policy = fixed drives one constant action instead,
// manager.fixed_action (1: full acceleration).
class ManagerController final : public LearnedController {
 public:
  // `sac` is null for the fixed policy and the scripted adversaries.
  ManagerController(std::unique_ptr<agents::Sac> sac, const TrainConfig& cfg)
      : LearnedController(cfg),
        sac_(std::move(sac)),
        adversary_(cfg.manager.policy),
        guard_({cfg.manager.buffer_s, cfg.manager.max_plan_s}, cfg.control.guard,
               cfg.control.human),
        drive_(cfg.env.reward.acc_max_mps2, sac_ ? cfg.manager.action_offset : 0.0,
               sac_ ? cfg.manager.action_scale : 1.0),
        fixed_action_(static_cast<float>(cfg.manager.fixed_action)),
        // Full acceleration is commanded directly (the blend's end, without its rounding); an
        // adversary's accelerations are raw.
        blend_((sac_ || (cfg.manager.policy == ManagerPolicy::kFixed && fixed_action_ < 1.0f)) &&
               cfg.manager.action == ManagerAction::kHoldToFull) {}
  std::string name() const override {
    return sac_ ? "safe-sac" : std::string("safe-sac-") + to_string(cfg_.manager.policy);
  }
  control::ZoneGuard* guard() override { return &guard_; }
  // The blend follows the vehicle every sub-step; the policy still decides once per interval.
  bool every_substep() const override { return blend_; }

  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    if (blend_) {
      if (control::rules::decision_due(view)) decide(view, sink);
      drive_.command(view, sink);
      return;
    }
    decide(view, sink);
  }

 private:
  void decide(const sim::TrafficView& view, sim::CommandSink& sink) {
    overrides_ += guard_.take_braked();  // during the interval that ends now
    guard_.ask_ahead(view);
    const AgentBatch& batch =
        observe(view, sink, [this](sim::VehicleId id) { return guard_.is_granted(id); });
    const std::int64_t n = static_cast<std::int64_t>(batch.index.size());
    decisions_ += n;
    const double acc_max = cfg_.env.reward.acc_max_mps2;
    const std::vector<float> a = sac_ ? sac_->act(batch.obs.data(), n, true)
                                 : cfg_.manager.policy == ManagerPolicy::kFixed
                                     ? std::vector<float>(n, fixed_action_)
                                     : adversary_.act(view, batch.index);
    check_actions(a, batch, view);
    if (blend_) {
      std::vector<sim::VehicleId> ids;
      for (int i : batch.index) ids.push_back(view.vehicles()[i].id);
      drive_.set(ids, a);
      return;
    }
    for (std::int64_t k = 0; k < n; ++k)
      sink.set(batch.index[k], sim::Command::accel(acc_max * a[k]));
  }

 public:
  void begin_episode() override {
    adversary_.begin_episode();
    guard_.reset();
    drive_.clear();
    decisions_ = overrides_ = 0;
  }
  std::vector<std::pair<std::string, double>> episode_metrics() const override {
    const control::ZoneGuard::Counts& c = guard_.counts();
    return {{"shield_rate", decisions_ ? static_cast<double>(overrides_) / decisions_ : 0.0},
            {"guard_grants", static_cast<double>(c.grants)},
            {"guard_holds", static_cast<double>(c.holds)},
            {"guard_withdrawn", static_cast<double>(c.withdrawn)},
            {"guard_cycle_breaks", static_cast<double>(c.cycle_breaks)}};
  }

 private:
  std::unique_ptr<agents::Sac> sac_;
  Adversary adversary_;
  control::ZoneGuard guard_;
  ManagerDrive drive_;
  const float fixed_action_;  // the fixed policy's action
  const bool blend_;          // manager.action = hold-to-full, unless fixed at full acceleration
  std::int64_t decisions_ = 0, overrides_ = 0;  // agent decisions; of them braked by the layer
};

}  // namespace

std::unique_ptr<control::Controller> load_sac_controller(const std::string& run_dir,
                                                         const TrainConfig& cfg) {
  // A scripted adversary reads the checkpoint only for a risk shield's predictor.
  if (cfg.env.shield.uses_oracle())
    throw ConfigError("", "shield.mode",
                      "'oracle' runs in `eval` and `compare` on one intersection of the "
                      "built-in simulator, which branch its true world");
  const bool adversary = is_adversary(cfg.manager.policy);
  const bool needs_risk = cfg.env.shield.uses_risk() && cfg.uses_risk();
  if (adversary && !needs_risk) return std::make_unique<SacPolicyController>(nullptr, nullptr, cfg);
  const std::string path = (std::filesystem::path(run_dir) / kCheckpointFile).string();
  return read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
    // The risk shield needs the run's predictor, which only a full checkpoint holds.
    std::unique_ptr<agents::RiskPredictor> risk;
    if (needs_risk) {
      agents::RiskConfig rc = cfg.risk_for_variant();
      rc.buffer_size = 64;  // the smallest: evaluation never trains it
      risk = std::make_unique<agents::RiskPredictor>(rc, cfg.risk_state_dim(), 0);
      torch::serialize::InputArchive risk_in;
      if (!in.try_read("risk", risk_in))
        throw InputError(run_dir + ": shield.mode = \"" + env::to_string(cfg.env.shield.mode) +
                         "\" needs the risk predictor, and this checkpoint has none (an "
                         "exported policy? evaluate the training run)");
      risk->load_model(risk_in);
    }
    auto c = std::make_unique<SacPolicyController>(
        adversary ? nullptr : load_actor(in, run_dir, cfg), std::move(risk), cfg);
    c->set_source(run_dir);
    return std::unique_ptr<control::Controller>(std::move(c));
  });
}

std::unique_ptr<control::Controller> load_manager_controller(const std::string& run_dir,
                                                             const TrainConfig& cfg) {
  if (cfg.manager.policy != ManagerPolicy::kLearned)
    return std::make_unique<ManagerController>(nullptr, cfg);
  const std::string path = (std::filesystem::path(run_dir) / kCheckpointFile).string();
  return read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
    auto c = std::make_unique<ManagerController>(load_actor(in, run_dir, cfg), cfg);
    c->set_source(run_dir);
    return std::unique_ptr<control::Controller>(std::move(c));
  });
}

std::unique_ptr<control::Controller> load_wang_controller(const std::string& run_dir,
                                                          const TrainConfig& cfg) {
  const std::string path = (std::filesystem::path(run_dir) / kCheckpointFile).string();
  return read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
    std::unique_ptr<control::Controller> c =
        make_wang_controller(load_q_network(in, run_dir, cfg), cfg);
    static_cast<LearnedController&>(*c).set_source(run_dir);
    return c;
  });
}

std::unique_ptr<control::Controller> load_policy_controller(const std::string& run_dir,
                                                            const TrainConfig& cfg) {
  return learned_algorithm(cfg.algorithm).controller(run_dir, cfg);
}

PolicyFunction load_policy_function(const std::string& run_dir, const TrainConfig& cfg) {
  if (const LearnedAlgorithm& learner = learned_algorithm(cfg.algorithm); !learner.sac_actor)
    throw InputError(run_dir + ": a " + learner.name + " run holds " + learner.holds +
                     ", not a SAC actor");
  if (cfg.manager.policy != ManagerPolicy::kLearned)
    throw InputError(run_dir + ": manager.policy = \"" + to_string(cfg.manager.policy) +
                     "\" has no actor");
  const std::string path = (std::filesystem::path(run_dir) / kCheckpointFile).string();
  std::shared_ptr<agents::Sac> sac = read_checkpoint(
      path, [&](torch::serialize::InputArchive& in) -> std::shared_ptr<agents::Sac> {
        return load_actor(in, run_dir, cfg);
      });
  const int dim = env::obs_dim(cfg.env.obs);
  return {dim, [sac, dim, run_dir](const float* obs, std::int64_t n) {
            for (std::int64_t i = 0; i < n * dim; ++i)
              if (!std::isfinite(obs[i]))
                throw InputError(run_dir + ": observation " + std::to_string(i / dim) + ", value " +
                                 std::to_string(i % dim) +
                                 " is not finite; the policy reads finite numbers only");
            std::vector<float> a = sac->act(obs, n, true);
            for (std::int64_t i = 0; i < n; ++i)
              if (!std::isfinite(a[static_cast<std::size_t>(i)]))
                throw Error(run_dir + ": the policy's action for observation " + std::to_string(i) +
                            " is not finite");
            return a;
          }};
}

}  // namespace sacrwb::experiment
