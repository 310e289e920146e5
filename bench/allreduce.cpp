// All-reduce cost of data-parallel training (docs/distributed.md): two ranks on loopback, as
// threads of this process, average the gradients of our networks exactly as an update does
// (one flat bucket per network) and report the time per call and per update.
//   build/bench/allreduce [iterations]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "process_group.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/experiment/policy.h"

namespace {

using namespace sacrwb;
using Clock = std::chrono::steady_clock;

struct Bucket {
  const char* name;
  std::vector<torch::Tensor> params;
};

// Parameters shaped like the paper's networks, gradients filled with ones.
std::vector<Bucket> buckets() {
  agents::SacConfig sc;
  sc.replay_capacity = 1000;
  agents::Sac sac(98, sc, 1);
  agents::RiskPredictor risk(agents::RiskConfig{}, 98, 1);
  std::vector<Bucket> out = {{"critic (twin)", sac.critic()->parameters()},
                             {"actor", sac.actor()->parameters()},
                             {"risk predictor", risk.model()->parameters()}};
  for (auto& b : out)
    for (auto& p : b.params) {
      p = p.detach().clone().set_requires_grad(true);
      p.mutable_grad() = torch::ones_like(p);
    }
  return out;
}

std::int64_t numel(const std::vector<torch::Tensor>& ps) {
  std::int64_t n = 0;
  for (const auto& p : ps) n += p.numel();
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 500;
  experiment::set_torch_threads(1);
  const std::vector<Bucket> proto = buckets();
  std::vector<double> seconds(proto.size(), 0.0);
  double gate_s = 0;
  const int port = 23000 + static_cast<int>(getpid() % 5000);
  auto rank_main = [&](int r) {
    experiment::DistributedOptions o;
    o.enabled = true;
    o.rank = r;
    o.world_size = 2;
    o.master_port = port;
    experiment::ProcessGroup group(o);
    std::vector<Bucket> mine = buckets();
    for (int warm = 0; warm < 20; ++warm)
      for (auto& b : mine) group.average_gradients(b.params);
    for (std::size_t i = 0; i < mine.size(); ++i) {
      const auto start = Clock::now();
      for (int k = 0; k < iterations; ++k) group.average_gradients(mine[i].params);
      const double s = std::chrono::duration<double>(Clock::now() - start).count();
      if (r == 0) seconds[i] = s / iterations;
    }
    std::vector<double> flag{1.0};
    const auto start = Clock::now();
    for (int k = 0; k < iterations; ++k) group.sum(flag);
    if (r == 0) gate_s = std::chrono::duration<double>(Clock::now() - start).count() / iterations;
  };
  std::printf("%-16s %9s %13s\n", "bucket", "floats", "per call");
  std::thread other(rank_main, 1);
  rank_main(0);
  other.join();
  for (std::size_t i = 0; i < proto.size(); ++i)
    std::printf("%-16s %9lld %10.1f us\n", proto[i].name,
                static_cast<long long>(numel(proto[i].params)), 1e6 * seconds[i]);
  std::printf("%-16s %9d %10.1f us\n", "gate (1 double)", 1, 1e6 * gate_s);
  std::printf("SAC update (critic + actor + temperature buckets): %.1f us\n",
              1e6 * (seconds[0] + seconds[1]));
  return 0;
}
