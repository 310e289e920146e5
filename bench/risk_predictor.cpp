// Risk predictor cost (docs/training.md sizes: N = 10, d = 128, 4 heads, 2 blocks, FFN 512):
// inference for 32 agents, and one forward + backward + AdamW step at batch 128.
//   build/bench/risk_predictor
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "sacrwb/agents/risk.h"
#include "sacrwb/core/bool_buffer.h"
#include "sacrwb/experiment/policy.h"

namespace {

using namespace sacrwb;

agents::RiskPredictor& predictor() {
  static agents::RiskPredictor* p = [] {
    experiment::set_torch_threads(1);
    agents::RiskConfig c;
    auto* r = new agents::RiskPredictor(c, 98, 1);
    Rng rng(1, 0);
    std::vector<float> seq(10 * 99);
    for (int i = 0; i < 400; ++i) {
      for (auto& v : seq) v = static_cast<float>(rng.uniform());
      r->replay().add(seq.data(), 1 + i % 10, i % 2 == 0, rng);
    }
    return r;
  }();
  return *p;
}

void BM_RiskInference32(benchmark::State& state) {
  auto& p = predictor();
  std::vector<float> x(32 * 10 * 99, 0.2f);
  sacrwb::BoolBuffer valid(32 * 10);
  for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = true;
  for (auto _ : state) benchmark::DoNotOptimize(p.predict(x.data(), valid.data(), 32));
}
BENCHMARK(BM_RiskInference32)->Unit(benchmark::kMillisecond);

void BM_RiskTrainStep128(benchmark::State& state) {
  auto& p = predictor();
  const agents::SequenceBatch b = p.replay().sample_balanced(128, p.rng());
  for (auto _ : state) benchmark::DoNotOptimize(p.train_step(b));
}
BENCHMARK(BM_RiskTrainStep128)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
