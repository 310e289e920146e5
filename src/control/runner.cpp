#include "sacrwb/control/runner.h"

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/zone_guard.h"
#include "sacrwb/core/error.h"
#include "sacrwb/sim/trace.h"

namespace sacrwb::control {

void MixedTraffic::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  const bool mixed = view.config().world.rv_rate < 1.0;
  if (mixed) {
    sim::CommandSink others = sink.with(sim::CommandSink::Accept::kUncontrolled);
    human_.command(view, others);
  }
  if (primary_.every_substep() || decision_due_) {
    sim::CommandSink mine =
        sink.with(mixed ? sim::CommandSink::Accept::kControlled : sim::CommandSink::Accept::kAll);
    primary_.command(view, mine);
  }
  // The safety layer runs last, every sub-step, over every controller's commands.
  if (ZoneGuard* guard = primary_.guard()) guard->apply(view, sink);
}

EpisodeResult run_episode(sim::Backend& backend, Controller& controller, const HumanConfig& human,
                          const EpisodeOptions& options) {
  std::unique_ptr<sim::TraceWriter> trace;
  if (!options.trace_path.empty()) trace = std::make_unique<sim::TraceWriter>(options.trace_path);
  MixedTraffic source(controller, human);
  const int substeps = backend.config().world.substeps_per_decision();
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t step = 0; step < options.decision_steps; ++step) {
    if (trace) trace->write(backend);
    backend.begin_decision_interval();
    for (int k = 0; k < substeps; ++k) {
      source.set_decision_due(k == 0);
      backend.substep(source);
    }
    backend.clear_events();
    if (options.on_step) options.on_step(step + 1);
  }
  EpisodeResult result;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.metrics = backend.metrics();
  return result;
}

NetworkControllers::NetworkControllers(int intersections,
                                       const std::function<std::unique_ptr<Controller>()>& make,
                                       const HumanConfig& human) {
  for (int k = 0; k < intersections; ++k) {
    owned_.push_back(make());
    attach(*owned_.back(), human);
  }
}

NetworkControllers::NetworkControllers(const std::vector<Controller*>& controllers,
                                       const HumanConfig& human) {
  for (Controller* c : controllers) attach(*c, human);
}

void NetworkControllers::attach(Controller& controller, const HumanConfig& human) {
  controller.begin_episode();
  mixed_.push_back(std::make_unique<MixedTraffic>(controller, human));
  sources_.push_back(mixed_.back().get());
}

void NetworkControllers::decision(sim::Grid& network, const std::function<void()>& after_substep) {
  const int substeps = network.config().world.substeps_per_decision();
  network.begin_decision_interval();
  for (int k = 0; k < substeps; ++k) {
    for (auto& m : mixed_) m->set_decision_due(k == 0);
    network.substep(sources_);
    if (after_substep) after_substep();
  }
  network.clear_events();
}

namespace {

NetworkEpisodeResult run_network(sim::Grid& network, NetworkControllers& controllers,
                                 const EpisodeOptions& options) {
  if (!options.trace_path.empty())
    throw ConfigError(
        "", "",
        "--trace: traces record one intersection; a network has " + std::to_string(network.size()));
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t step = 0; step < options.decision_steps; ++step) {
    controllers.decision(network);
    if (options.on_step) options.on_step(step + 1);
  }
  NetworkEpisodeResult result;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.metrics = network.metrics();
  return result;
}

}  // namespace

NetworkEpisodeResult run_network_episode(sim::Grid& network,
                                         const std::function<std::unique_ptr<Controller>()>& make,
                                         const HumanConfig& human, const EpisodeOptions& options) {
  NetworkControllers controllers(network.size(), make, human);
  return run_network(network, controllers, options);
}

NetworkEpisodeResult run_network_episode(sim::Grid& network,
                                         const std::vector<Controller*>& controllers,
                                         const HumanConfig& human, const EpisodeOptions& options) {
  if (static_cast<int>(controllers.size()) != network.size())
    throw Error("run_network_episode: " + std::to_string(controllers.size()) + " controllers for " +
                std::to_string(network.size()) + " intersections");
  NetworkControllers borrowed(controllers, human);
  return run_network(network, borrowed, options);
}

}  // namespace sacrwb::control
