// Runs a controller on a backend for an episode of decision steps: the loop shared by
// `simulate`, `eval` and the benchmarks. Vehicles the controller does not drive (penetration
// rate below 1) are driven by the 'human' model.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/human.h"
#include "sacrwb/sim/backend.h"
#include "sacrwb/sim/network.h"

namespace sacrwb::control {

// Commands from the controller for the vehicles it drives, from 'human' for the others.
class MixedTraffic final : public sim::CommandSource {
 public:
  MixedTraffic(Controller& primary, const HumanConfig& human) : primary_(primary), human_(human) {}
  // Rule controllers act every sub-step; learned ones only when a decision is due.
  void set_decision_due(bool due) { decision_due_ = due; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;
  bool concurrent() const override { return primary_.concurrent(); }

 private:
  Controller& primary_;
  HumanController human_;
  bool decision_due_ = true;
};

struct EpisodeOptions {
  std::int64_t decision_steps = 1000;
  std::string trace_path;  // empty: no trace
  // Called after every decision step (progress display); may be empty.
  std::function<void(std::int64_t step)> on_step;
};

struct EpisodeResult {
  sim::Metrics metrics;
  double wall_s = 0;  // wall time of the simulation loop
};

EpisodeResult run_episode(sim::Backend& backend, Controller& controller, const HumanConfig& human,
                          const EpisodeOptions& options);

// One controller of the kind `make` builds at every intersection of a network, each with its
// own state, behind a MixedTraffic like run_episode's.
class NetworkControllers {
 public:
  NetworkControllers(int intersections, const std::function<std::unique_ptr<Controller>()>& make,
                     const HumanConfig& human);
  // Borrows one controller per intersection (kept across episodes: `eval` loads a policy
  // once); begin_episode() is called on each.
  NetworkControllers(const std::vector<Controller*>& controllers, const HumanConfig& human);
  // One decision interval of sub-steps; `after_substep` (may be empty) runs after each.
  void decision(sim::Grid& network, const std::function<void()>& after_substep = {});

 private:
  void attach(Controller& controller, const HumanConfig& human);

  std::vector<std::unique_ptr<Controller>> owned_;
  std::vector<std::unique_ptr<MixedTraffic>> mixed_;
  std::vector<sim::CommandSource*> sources_;
};

struct NetworkEpisodeResult {
  sim::NetworkMetrics metrics;
  double wall_s = 0;
};

// The same loop on a network, with NetworkControllers.
NetworkEpisodeResult run_network_episode(sim::Grid& network,
                                         const std::function<std::unique_ptr<Controller>()>& make,
                                         const HumanConfig& human, const EpisodeOptions& options);
// ... with borrowed controllers, one per intersection.
NetworkEpisodeResult run_network_episode(sim::Grid& network,
                                         const std::vector<Controller*>& controllers,
                                         const HumanConfig& human, const EpisodeOptions& options);

}  // namespace sacrwb::control
