// Pieces shared by the SAC and Wang training loops: the training environment, the run
// directory a training process writes, and the per-episode sums behind each metrics.csv row.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "manager_drive.h"
#include "process_group.h"
#include "sacrwb/control/human.h"
#include "sacrwb/control/zone_guard.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/env/environment.h"
#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/demand.h"

namespace sacrwb::experiment {

// The training environment of a config: built-in worlds sharing one layout, seeded per
// episode, with 'human' driving the vehicles the learner does not. With a curriculum, each
// episode draws its rv rate, demand and driver mix (from its seed); for safe-sac the safety
// layer asks ahead for reservations before every decision and the observation sees its grants.
// On a grid (network.rows x network.cols > 1) every intersection has its own safety layer and
// the policy is shared by the agents of all of them.
struct TrainingEnv {
  TrainingEnv(const TrainConfig& cfg, sim::BackendKind backend);
  // Starts an episode: the curriculum's draw, the environment's next world, and the safety
  // layers' empty tables.
  void reset(std::uint64_t seed);
  // The scenario of the current episode (the curriculum's draw applied).
  const sim::ScenarioConfig& scenario() const { return scenario_; }
  const control::HumanConfig& human_config() const { return human_cfg_; }

  // One decision with these actions of the current agents (the manager's blend set first), no
  // decision shield.
  const env::StepResult& step(const std::vector<float>& actions) {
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
  // state of its own.
  struct Snapshot {
    env::Environment::Snapshot env;
    std::optional<control::ZoneGuard::State> guard;
    std::optional<ManagerDrive> drive;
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
  sim::ScenarioConfig scenario_;
  control::HumanConfig human_cfg_;
  std::map<std::string, std::shared_ptr<const sim::DemandProfile>> profiles_;
  std::shared_ptr<const sim::DemandProfile> profile_;
  std::vector<std::unique_ptr<sim::CommandSource>> last_words_;  // the drive, then the layer
};

// A training process's place in its run: the resolved config (rank 0 reads or checks it and
// hands it to the other ranks), its rank and the files it writes.
struct RunSetup {
  std::unique_ptr<ProcessGroup> group;  // null in a single process
  int rank = 0, world = 1;
  bool lead() const { return rank == 0; }
  TrainConfig cfg;
  std::filesystem::path dir, checkpoint, metrics;
  // --resume with a checkpoint: continue from it. A single-process run killed before its first
  // checkpoint has none: it starts over from its saved config.
  bool restore = false;
};

// Joins the process group (when distributed), then loads, checks and writes the run's config
// (rank 0) or receives it (the other ranks). Throws Error / ConfigError on bad input.
RunSetup open_run(const TrainOptions& o);

TrainSummary train_wang(const RunSetup& run, const TrainOptions& options);

}  // namespace sacrwb::experiment
