// Cost of the lookahead manager's decisions (docs/performance.md): runs one episode of the
// built-in simulator under 'lookahead' and times every sub-step in which it decided (its base
// rule's own work in that sub-step included). Prints the median, p99 and mean per
// intersection-decision, the mean number of candidates scored, and the episode's delay.
//   build/bench/lookahead_cost LAYOUT DEMAND [SCALE] [RV_RATE] [STEPS] [HORIZON_S] [FUTURES]
//                              [SEED]
// On one core: the simulator runs single-threaded, and so does this program.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "sacrwb/control/lookahead.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/config.h"
#include "sacrwb/sim/world.h"

namespace {

using namespace sacrwb;

// Times the lookahead manager's command() in the sub-steps where it decided.
class Timed final : public control::Controller {
 public:
  explicit Timed(const control::ControlConfig& cfg) : lookahead_(cfg) {}
  std::string name() const override { return "lookahead"; }
  control::ZoneGuard* guard() override { return lookahead_.guard(); }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    const std::int64_t before = lookahead_.decisions();
    const auto start = std::chrono::steady_clock::now();
    lookahead_.command(view, sink);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (lookahead_.decisions() > before) decision_ms.push_back(ms);
  }
  std::vector<std::pair<std::string, double>> episode_metrics() const override {
    return lookahead_.episode_metrics();
  }
  std::vector<double> decision_ms;

 private:
  control::LookaheadController lookahead_;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 3) {
      std::fprintf(stderr,
                   "usage: lookahead_cost LAYOUT DEMAND [SCALE] [RV_RATE] [STEPS] [HORIZON_S] "
                   "[FUTURES] [SEED]\n");
      return 2;
    }
    sim::ScenarioConfig cfg;
    cfg.layout.layout = config::parse_enum("layout", argv[1], sim::kLaneLayouts);
    cfg.demand.profile = argv[2];
    cfg.demand.scale = argc > 3 ? std::atof(argv[3]) : 1.0;
    cfg.world.rv_rate = argc > 4 ? std::atof(argv[4]) : 1.0;
    const int steps = argc > 5 ? std::atoi(argv[5]) : 1000;
    control::ControlConfig cc;
    if (argc > 6) cc.lookahead.horizon_s = std::atof(argv[6]);
    if (argc > 7) cc.lookahead.futures = std::atoi(argv[7]);
    const std::uint64_t seed = argc > 8 ? std::strtoull(argv[8], nullptr, 10) : 1001;
    Timed timed(cc);
    sim::World world(cfg, seed);
    control::EpisodeOptions opt;
    opt.decision_steps = steps;
    const control::EpisodeResult r = control::run_episode(world, timed, cc.human, opt);
    double candidates = 0;
    for (const auto& [key, value] : timed.episode_metrics())
      if (key == "lookahead_candidates_mean") candidates = value;
    double sum = 0;
    for (double ms : timed.decision_ms) sum += ms;
    const auto n = static_cast<double>(std::max<std::size_t>(1, timed.decision_ms.size()));
    std::printf(
        "layout=%s demand=%s scale=%g rv=%g horizon_s=%g futures=%lld decisions=%zu "
        "candidates_mean=%.2f median_ms=%.2f p99_ms=%.2f mean_ms=%.2f max_ms=%.2f delay_s=%.2f "
        "collisions=%lld wall_s=%.1f\n",
        argv[1], argv[2], cfg.demand.scale, cfg.world.rv_rate, cc.lookahead.horizon_s,
        static_cast<long long>(cc.lookahead.futures), timed.decision_ms.size(), candidates,
        quantile(timed.decision_ms, 0.5), quantile(timed.decision_ms, 0.99), sum / n,
        quantile(timed.decision_ms, 1.0), r.metrics.delay_s,
        static_cast<long long>(r.metrics.collisions), r.wall_s);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lookahead_cost: %s\n", e.what());
    return 2;
  }
}
