#include "sacrwb/experiment/training_env.h"

#include <algorithm>
#include <cstdlib>

#include "manager_drive.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/experiment/algorithms.h"
#include "sacrwb/sim/network.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/backends.h"
#include "shielding.h"
#include "tables.h"

namespace sacrwb::experiment {
namespace {
// The random stream of an episode's seed that draws its curriculum scenario.
constexpr std::uint64_t kCurriculumStream = 9001;

// Training on a grid: the SAC algorithms on the built-in simulator, labels from what happened,
// no decision shield (each of those works on one intersection's view or branches its world).
void check_network_training(const TrainConfig& cfg, sim::BackendKind backend) {
  const sim::NetworkConfig& net = cfg.scenario.network;
  if (net.nodes() <= 1) return;
  const std::string grid =
      "a " + std::to_string(net.rows) + " x " + std::to_string(net.cols) + " network";
  if (backend == sim::BackendKind::kSumo)
    throw ConfigError("", "network.rows", grid + " trains on the built-in simulator");
  if (!learned_algorithm(cfg.algorithm).network) {
    std::string on_grids;
    for (const std::string& name : learned_algorithm_names())
      if (learned_algorithm(name).network) on_grids += (on_grids.empty() ? "" : " or ") + name;
    throw ConfigError(
        "", "algorithm",
        "'" + cfg.algorithm + "' trains on one intersection; " + grid + " trains " + on_grids);
  }
  if (cfg.uses_risk() && cfg.risk.labels == agents::RiskLabels::kCounterfactual)
    throw ConfigError(
        "", "risk.labels",
        "'counterfactual' branches one intersection; " + grid + " trains with observed labels");
  if (cfg.uses_risk() && cfg.risk.signal == agents::RiskSignal::kSimulated)
    throw ConfigError("", "risk.signal",
                      "'simulated' branches one intersection; " + grid + " trains with predictor");
  if (cfg.env.shield.uses_risk())
    throw ConfigError("", "shield.mode",
                      std::string("'") + env::to_string(cfg.env.shield.mode) +
                          "' scores one intersection's agents; " + grid +
                          " trains with shield.mode off or kinematic");
}

}  // namespace

TrainingEnv::TrainingEnv(const TrainConfig& cfg, sim::BackendKind backend)
    : layout(std::make_shared<const sim::Layout>(cfg.scenario.layout)),
      human(cfg.control.human),
      env(cfg.scenario.network.nodes() > 1
              ? env::Environment(cfg.env,
                                 env::Environment::NetworkFactory(
                                     [this](std::uint64_t s) -> std::unique_ptr<sim::Network> {
                                       return std::make_unique<sim::Network>(scenario_, s);
                                     }),
                                 static_cast<int>(cfg.scenario.network.nodes()))
              : env::Environment(
                    cfg.env, env::Environment::BackendFactory(
                                 [this, backend](std::uint64_t s) -> std::unique_ptr<sim::Backend> {
                                   if (backend == sim::BackendKind::kSumo)
                                     return sumo::make_backend(backend, scenario_, s);
                                   return std::make_unique<sim::World>(scenario_, layout, profile_,
                                                                       s);
                                 }))),
      obs_dim(env::obs_dim(cfg.env.obs)),
      cfg_(cfg),
      curriculum_(cfg.curriculum.lists()),
      scenario_(cfg.scenario),
      human_cfg_(cfg.control.human) {
  check_network_training(cfg, backend);
  if (cfg.env.shield.uses_oracle())
    throw ConfigError("", "shield.mode",
                      "'oracle' filters a trained policy in `eval` and `compare` (it reads the "
                      "true world's futures); train with off, risk, kinematic or both");
  if (backend == sim::BackendKind::kSumo && cfg.curriculum.active())
    throw ConfigError("", "curriculum",
                      "is for the built-in simulator; SUMO trains on one scenario");
  if (backend == sim::BackendKind::kSumo && cfg.uses_risk() &&
      cfg.risk.labels == agents::RiskLabels::kCounterfactual)
    throw ConfigError("", "risk.labels",
                      "'counterfactual' branches the built-in simulator; a SUMO world cannot be "
                      "copied (use observed)");
  if (backend == sim::BackendKind::kSumo && cfg.uses_risk() &&
      cfg.risk.signal == agents::RiskSignal::kSimulated)
    throw ConfigError("", "risk.signal",
                      "'simulated' branches the built-in simulator; a SUMO world cannot be "
                      "copied (use predictor)");
  env.set_risk_observation(cfg.risk_observation());
  profile_ = profile_of(scenario_.demand);
  // The human model drives nobody at rv_rate 1; the curriculum may lower the rate.
  if (cfg.scenario.world.rv_rate < 1.0 || cfg.curriculum.active()) env.set_background(&human);
  build_guards();
}

std::shared_ptr<const sim::DemandProfile> TrainingEnv::profile_of(const sim::DemandConfig& demand) {
  auto& p = profiles_[demand.profile];
  if (!p) p = std::make_shared<const sim::DemandProfile>(sim::DemandProfile::from_config(demand));
  return p;
}

namespace {
// Two command sources in turn, every sub-step.
class Both final : public sim::CommandSource {
 public:
  Both(sim::CommandSource* first, sim::CommandSource* second) : first_(first), second_(second) {}
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    first_->command(view, sink);
    second_->command(view, sink);
  }

 private:
  sim::CommandSource *first_, *second_;
};
}  // namespace

void TrainingEnv::build_guards() {
  guards.clear();
  last_words_.clear();
  const bool blend =
      cfg_.algorithm == kSafeSac && cfg_.manager.action == ManagerAction::kHoldToFull;
  if (!blend) drives.clear();
  for (int k = 0; k < env.intersections(); ++k) {
    std::unique_ptr<control::ZoneGuard> g =
        cfg_.algorithm == kSafeSac
            ? std::make_unique<control::ZoneGuard>(
                  control::ZoneGuard::Reservations{cfg_.manager.buffer_s, cfg_.manager.max_plan_s},
                  cfg_.control.guard, cfg_.control.human)
            : make_kinematic_guard(cfg_.env.shield, cfg_.control);
    if (!g) {
      env.set_last_word(nullptr, k);
      continue;
    }
    control::ZoneGuard* layer = g.get();
    guards.push_back(std::move(g));
    if (blend) {
      if (static_cast<int>(drives.size()) <= k)
        drives.push_back(std::make_unique<ManagerDrive>(
            cfg_.env.reward.acc_max_mps2, cfg_.manager.action_offset, cfg_.manager.action_scale));
      last_words_.push_back(
          std::make_unique<Both>(drives[static_cast<std::size_t>(k)].get(), layer));
      env.set_last_word(last_words_.back().get(), k);
    } else {
      env.set_last_word(layer, k);
    }
    if (cfg_.algorithm == kSafeSac)
      env.set_manager([layer](const sim::TrafficView& view) { layer->ask_ahead(view); },
                      [layer](sim::VehicleId id) { return layer->is_granted(id); }, k);
  }
}

void TrainingEnv::set_drive(const std::vector<float>& actions) {
  if (drives.empty()) return;
  const std::vector<sim::VehicleId>& agents = env.agent_ids();
  std::vector<std::vector<sim::VehicleId>> ids(drives.size());
  std::vector<std::vector<float>> mine(drives.size());
  for (std::size_t k = 0; k < agents.size(); ++k) {
    const auto node = static_cast<std::size_t>(env.node_of(agents[k]));
    ids[node].push_back(env.local_id(agents[k]));
    mine[node].push_back(actions[k]);
  }
  for (std::size_t n = 0; n < drives.size(); ++n) drives[n]->set(ids[n], mine[n]);
}

std::int64_t TrainingEnv::take_braked() {
  std::int64_t n = 0;
  for (auto& g : guards) n += g->take_braked();
  return n;
}

std::vector<sim::VehicleId> TrainingEnv::braked_agents() const {
  std::vector<sim::VehicleId> out;
  for (std::size_t k = 0; k < guards.size(); ++k)
    for (sim::VehicleId id : guards[k]->braked())
      out.push_back(env.agent_id(static_cast<int>(k), id));
  std::sort(out.begin(), out.end());
  return out;
}

TrainingEnv::~TrainingEnv() = default;

void TrainingEnv::reset(std::uint64_t seed) {
  if (cfg_.curriculum.active()) {
    // Its own stream of the episode's seed: the world's draws stay those of a plain run.
    Rng draw(seed, kCurriculumStream);
    // One draw per non-empty list, in this order.
    auto pick = [&draw](const auto& items) {
      const auto k = static_cast<std::size_t>(draw.uniform() * static_cast<double>(items.size()));
      return items[std::min(k, items.size() - 1)];
    };
    const CurriculumConfig::Lists& c = curriculum_;
    if (!c.rv_rates.empty()) scenario_.world.rv_rate = pick(c.rv_rates);
    if (!c.demands.empty()) scenario_.demand.profile = pick(c.demands);
    profile_ = profile_of(scenario_.demand);
    if (!c.drivers.empty()) {
      const control::DriverMix mix = pick(c.drivers);
      if (mix != human_cfg_.drivers) {
        human_cfg_.drivers = mix;
        cfg_.control.human = human_cfg_;
        human = control::HumanController(human_cfg_);
        build_guards();
      }
    }
  }
  for (auto& g : guards) g->reset();
  for (auto& d : drives) d->clear();
  env.reset(seed);
}

TrainingEnv::Snapshot TrainingEnv::snapshot() const {
  Snapshot s{env.snapshot(), std::nullopt, nullptr};
  if (!guards.empty()) s.guard = guards.front()->snapshot();
  if (!drives.empty()) s.drive = std::make_shared<const ManagerDrive>(*drives.front());
  return s;
}

void TrainingEnv::restore(const Snapshot& s) {
  env.restore(s.env);
  if (!guards.empty() && s.guard) guards.front()->restore(*s.guard);
  if (!drives.empty() && s.drive) *drives.front() = *s.drive;
}

}  // namespace sacrwb::experiment
