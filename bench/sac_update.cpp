// Cost of one SAC update at batch 256 with the paper's networks (98 -> 256 -> 256), and of
// batched policy inference for 1 and 32 agents.
//   build/bench/sac_update --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "sacrwb/agents/sac.h"
#include "sacrwb/experiment/policy.h"

namespace {

using namespace sacrwb;

// FLOPs of one update per sample: multiply-adds of the forward passes (actor 91 k, each
// critic 91 k) and their backward passes (2x, critic weights skipped in the actor step), x2.
constexpr double kFlopsPerSample = 2.0 * 1.456e6;

agents::Sac& filled_agent() {
  static agents::Sac* sac = [] {
    experiment::set_torch_threads(1);
    agents::SacConfig c;
    c.replay_capacity = 20000;
    auto* s = new agents::Sac(98, c, 1);
    Rng rng(1, 0);
    std::vector<float> o(98);
    for (int i = 0; i < 20000; ++i) {
      for (auto& x : o) x = static_cast<float>(rng.uniform());
      s->replay().add(o.data(), static_cast<float>(rng.uniform(-1, 1)), 1.0f, o.data(), i % 5 == 0);
    }
    return s;
  }();
  return *sac;
}

void BM_SacUpdate(benchmark::State& state) {
  auto& sac = filled_agent();
  for (auto _ : state) benchmark::DoNotOptimize(sac.update_from_replay());
  state.counters["GFLOP_per_update"] = kFlopsPerSample * 256 / 1e9;
  state.counters["GFLOP_per_s"] = benchmark::Counter(
      kFlopsPerSample * 256 * state.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SacUpdate)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_PolicyInference(benchmark::State& state) {
  auto& sac = filled_agent();
  const int n = static_cast<int>(state.range(0));
  const bool deterministic = state.range(1) != 0;
  std::vector<float> obs(static_cast<std::size_t>(n) * 98, 0.3f);
  for (auto _ : state) benchmark::DoNotOptimize(sac.act(obs.data(), n, deterministic));
}
BENCHMARK(BM_PolicyInference)
    ->ArgsProduct({{1, 32}, {0, 1}})
    ->ArgNames({"agents", "deterministic"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
