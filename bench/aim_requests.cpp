// Traces 'aim''s requests over one episode of the built-in simulator, every vehicle automated:
// one line per grant with the time the vehicle entered the control zone, how many times it
// asked, its speed and distance to the line when granted, and the span its plan reserves
// (first zone entry to last zone exit). docs/aim.md reads the request interval's effect from it.
//   build/bench/aim_requests INTERVAL_S SEED DEMAND [SCALE] [STEPS] [LAYOUT]
// prints CSV on stdout and a summary on stderr.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/config.h"
#include "sacrwb/sim/world.h"

namespace {

using namespace sacrwb;

// Runs 'aim' and, after each of its sub-steps, reads the grants it made in that sub-step.
class Traced final : public control::Controller {
 public:
  explicit Traced(const control::AimConfig& cfg) : aim_(cfg) {}
  std::string name() const override { return "aim"; }
  control::ZoneGuard* guard() override { return aim_.guard(); }
  void begin_episode() override { aim_.begin_episode(); }

  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    // The layer's last-moment grants of the sub-step before, then this sub-step's own.
    report(view, "layer");
    const std::int64_t before = aim_.guard()->counts().requests;
    aim_.command(view, sink);
    asked_ += aim_.guard()->counts().requests - before;
    report(view, "aim");
  }

  void finish() const {
    std::fprintf(stderr,
                 "grants %lld, requests %lld, mean speed at grant %.2f m/s, mean span %.2f s\n",
                 static_cast<long long>(grants_), static_cast<long long>(asked_),
                 grants_ ? speed_sum_ / static_cast<double>(grants_) : 0.0,
                 grants_ ? span_sum_ / static_cast<double>(grants_) : 0.0);
  }

 private:
  void report(const sim::TrafficView& view, const char* by) {
    for (const auto& [id, r] : aim_.granted()) {
      if (seen_.count(id)) continue;
      seen_[id] = true;
      const int i = view.index_of(id);
      if (i < 0) continue;
      const sim::ObservedVehicle& v = view.vehicles()[i];
      double first_in = r.windows.empty() ? 0.0 : r.windows.front().t_in_s, last_out = first_in;
      for (const auto& w : r.windows) {
        first_in = std::min(first_in, w.t_in_s);
        last_out = std::max(last_out, w.t_out_s);
      }
      const double span = last_out - first_in;
      const sim::Leader leader = view.leader(i);
      std::printf("%.1f,%lld,%s,%s,%.1f,%.2f,%.1f,%.1f,%.2f,%.2f,%.2f\n", view.time_s(),
                  static_cast<long long>(id), sim::movement_name(v.movement).c_str(), by,
                  v.zone_entered_s, v.speed_mps, v.d_m, std::min(leader.gap_m, 999.0),
                  leader.speed_mps, first_in - view.time_s(), span);
      ++grants_;
      speed_sum_ += v.speed_mps;
      span_sum_ += span;
    }
  }

  control::AimController aim_;
  std::map<sim::VehicleId, bool> seen_;
  std::int64_t grants_ = 0, asked_ = 0;
  double speed_sum_ = 0.0, span_sum_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s INTERVAL_S SEED DEMAND [SCALE] [STEPS] [LAYOUT]\n", argv[0]);
    return 2;
  }
  try {
    sim::ScenarioConfig cfg;
    cfg.demand.profile = argv[3];
    if (argc > 4) cfg.demand.scale = std::atof(argv[4]);
    if (argc > 6) cfg.layout.layout = config::parse_enum("layout", argv[6], sim::kLaneLayouts);
    control::AimConfig aim;
    aim.request_interval_s = std::atof(argv[1]);
    const std::int64_t steps = argc > 5 ? std::atoll(argv[5]) : 1000;
    sim::World world(cfg, std::strtoull(argv[2], nullptr, 10));
    Traced traced(aim);
    std::printf(
        "t_s,id,movement,by,zone_entered_s,speed_mps,d_m,leader_gap_m,leader_speed_mps,enters_in_s,"
        "span_s\n");
    const auto r = control::run_episode(world, traced, {}, {steps, "", {}});
    traced.finish();
    std::fprintf(stderr, "crossed %lld, delay %.2f s, collisions %lld\n",
                 static_cast<long long>(r.metrics.crossed), r.metrics.delay_s,
                 static_cast<long long>(r.metrics.collisions));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aim_requests: %s\n", e.what());
    return 1;
  }
  return 0;
}
