// The same scenario on both backends: one 1000-step episode (0.1 s sub-steps) per controller
// at medium demand, simulated vehicle-seconds per wall second on the built-in simulator and on
// SUMO through libsumo (network generation and SUMO's start included). The ratio built-in /
// SUMO is the quotient of the two veh_s_per_s counters.
//   build/bench/backend_compare --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/sumo/backends.h"

namespace {

using namespace sacrwb;

void BM_Backend(benchmark::State& state, const char* backend, const char* controller) {
  sim::ScenarioConfig cfg;
  cfg.demand.profile = "medium";
  auto c = control::make_rule_controller(controller, control::ControlConfig{});
  control::EpisodeOptions opt;
  opt.decision_steps = 1000;
  double vehicle_seconds = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const auto world = sumo::make_backend(sim::parse_backend(backend), cfg, seed++);
    vehicle_seconds +=
        control::run_episode(*world, *c, control::HumanConfig{}, opt).metrics.vehicle_seconds;
  }
  state.counters["veh_s_per_s"] = benchmark::Counter(vehicle_seconds, benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_Backend, builtin_fcfs, "builtin", "fcfs")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Backend, sumo_fcfs, "sumo", "fcfs")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Backend, builtin_idm, "builtin", "idm")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Backend, sumo_idm, "sumo", "idm")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
