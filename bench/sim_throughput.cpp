// Built-in simulator throughput: simulated vehicle-seconds per wall second for one 1000-step
// episode (0.1 s sub-steps) per demand preset and rule controller; 'aim' also with half the
// vehicles human drivers (the safety layer's cost around them).
//   build/bench/sim_throughput --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <memory>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/sim/world.h"

namespace {

using namespace sacrwb;

void BM_Episode(benchmark::State& state, const char* controller, const char* demand,
                double rv_rate = 1.0) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = demand;
  cfg.world.rv_rate = rv_rate;
  auto layout = std::make_shared<const sim::Layout>(cfg.layout);
  auto profile =
      std::make_shared<const sim::DemandProfile>(sim::DemandProfile::from_config(cfg.demand));
  auto c = control::make_rule_controller(controller, control::ControlConfig{});
  control::EpisodeOptions opt;
  opt.decision_steps = 1000;
  double vehicle_seconds = 0, substeps = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    sim::World world(cfg, layout, profile, seed++);
    c->begin_episode();  // vehicle ids start again: a reservation table starts empty
    const auto r = control::run_episode(world, *c, control::HumanConfig{}, opt);
    vehicle_seconds += r.metrics.vehicle_seconds;
    substeps += static_cast<double>(world.steps());
  }
  state.counters["veh_s_per_s"] = benchmark::Counter(vehicle_seconds, benchmark::Counter::kIsRate);
  state.counters["substeps_per_s"] = benchmark::Counter(substeps, benchmark::Counter::kIsRate);
  state.counters["mean_vehicles"] =
      benchmark::Counter(vehicle_seconds / (substeps * cfg.world.dt_s));
}

BENCHMARK_CAPTURE(BM_Episode, idm_low, "idm", "low")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, idm_medium, "idm", "medium")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, idm_high, "idm", "high")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, fcfs_low, "fcfs", "low")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, fcfs_medium, "fcfs", "medium")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, fcfs_high, "fcfs", "high")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, aim_medium, "aim", "medium")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, aim_medium_rv05, "aim", "medium", 0.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, aim_high, "aim", "high")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, aim_slots_medium, "aim_slots", "medium")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, aim_slots_high, "aim_slots", "high")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, aim_slots_medium_rv05, "aim_slots", "medium", 0.5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, human_medium, "human", "medium")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
