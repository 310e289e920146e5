// The training environment of a config: the trainer's, the C++ vector environment's
// (vector_env.h) and the Python module's. Torch-free, so that layers without LibTorch can step it.
// Times in s, accelerations in m/s^2 (env/environment.h).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sacrwb/control/human.h"
#include "sacrwb/control/zone_guard.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/demand.h"

namespace sacrwb::experiment {

class ManagerDrive;  // the experiment layer's own (src/experiment/manager_drive.h)

// The training environment of a config: built-in worlds sharing one layout, seeded per
// episode, with 'human' driving the vehicles the learner does not. With a curriculum, each
// episode draws its rv rate, demand and driver mix (from its seed); for safe-sac the safety
// layer asks ahead for reservations before every decision and the observation sees its grants.
// On a grid (network.rows x network.cols > 1) every intersection has its own safety layer and
// the policy is shared by the agents of all of them.
struct TrainingEnv {
  TrainingEnv(const TrainConfig& cfg, sim::BackendKind backend);
  ~TrainingEnv();
  TrainingEnv(const TrainingEnv&) = delete;
  TrainingEnv& operator=(const TrainingEnv&) = delete;

  // Starts an episode: the curriculum's draw, the environment's next world, and the safety
  // layers' empty tables.
  void reset(std::uint64_t seed);
  // The scenario of the current episode (the curriculum's draw applied).
  const sim::ScenarioConfig& scenario() const { return scenario_; }
  const control::HumanConfig& human_config() const { return human_cfg_; }

  // One decision with these actions of the current agents (the manager's blend set first), no
  // decision shield.
  const env::StepResult& step(const std::vector<float>& actions) {
    env.check_actions(actions);
    set_drive(actions);
    return env.step(actions);
  }
  // safe-sac with hold-to-full: this decision's actions of the current agents for the blend.
  void set_drive(const std::vector<float>& actions);

  bool guarded() const { return !guards.empty(); }
  // Distinct controlled vehicles the safety layers braked since the last call, and (before
  // the call) their agent ids, sorted.
  std::int64_t take_braked();
  std::vector<sim::VehicleId> braked_agents() const;

  // The state a branch copies: the environment with its world, the safety layer's table and the
  // manager's blend (one intersection: a network does not branch). The human model keeps no
  // state of its own. Copies of a snapshot share its (immutable) blend.
  struct Snapshot {
    env::Environment::Snapshot env;
    std::optional<control::ZoneGuard::State> guard;
    std::shared_ptr<const ManagerDrive> drive;
  };
  Snapshot snapshot() const;
  // Needs reset() with the seed of the snapshot's episode (the same curriculum draw).
  void restore(const Snapshot& s);

  std::shared_ptr<const sim::Layout> layout;
  control::HumanController human;
  // The safety layer of each intersection, applied last in every sub-step (safe-sac, or the
  // kinematic shield modes); empty otherwise.
  std::vector<std::unique_ptr<control::ZoneGuard>> guards;
  // safe-sac with manager.action = hold-to-full: the blend of each intersection's agents'
  // actions, every sub-step before the layer; empty otherwise.
  std::vector<std::unique_ptr<ManagerDrive>> drives;
  env::Environment env;
  int obs_dim;

 private:
  std::shared_ptr<const sim::DemandProfile> profile_of(const sim::DemandConfig& demand);
  void build_guards();

  TrainConfig cfg_;
  CurriculumConfig::Lists curriculum_;  // parsed once (cfg_.curriculum)
  sim::ScenarioConfig scenario_;
  control::HumanConfig human_cfg_;
  std::map<std::string, std::shared_ptr<const sim::DemandProfile>> profiles_;
  std::shared_ptr<const sim::DemandProfile> profile_;
  std::vector<std::unique_ptr<sim::CommandSource>> last_words_;  // the drive, then the layer
};

}  // namespace sacrwb::experiment
