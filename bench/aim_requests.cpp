// Traces 'aim''s (or 'aim_slots'') grants over one episode of the built-in simulator: one line
// per grant with the time the vehicle entered the control zone, its speed and distance to the
// line when granted, its leader, and the span its plan reserves (first zone entry to last zone
// exit). On stderr: every collision, every zone a granted vehicle entered before or left after
// its window, and a summary. docs/aim.md reads the request interval's effect from it.
//   build/bench/aim_requests INTERVAL_S SEED DEMAND [SCALE] [STEPS] [LAYOUT] [aim|slots]
//                            [BUFFER_S] [RV_RATE]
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
  Traced(const control::AimConfig& cfg, bool slots) : aim_(cfg, {}, {}, slots) {}
  std::string name() const override { return "aim"; }
  control::ZoneGuard* guard() override { return aim_.guard(); }
  void begin_episode() override { aim_.begin_episode(); }

  void watch(const sim::World* world) { world_ = world; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    if (world_) report_collisions(view);
    // The layer's last-moment grants of the sub-step before, then this sub-step's own.
    report(view, "layer");
    const std::int64_t before = aim_.guard()->counts().requests;
    aim_.command(view, sink);
    asked_ += aim_.guard()->counts().requests - before;
    report(view, "aim");
    check_windows(view);
  }

  // A granted vehicle's front crossing into or out of one of its zones outside its window.
  void check_windows(const sim::TrafficView& view) {
    for (const auto& [id, r] : aim_.granted()) {
      const int i = view.index_of(id);
      if (i < 0) continue;
      const sim::ObservedVehicle& v = view.vehicles()[i];
      const auto& zones = view.layout().zones(v.movement);
      const auto [it, fresh] = last_d_.try_emplace(id, v.d_m);
      for (std::size_t z = 0; !fresh && z < zones.size() && z < r.windows.size(); ++z) {
        const auto& w = r.windows[z];
        const bool in = it->second < zones[z].begin_m && v.d_m >= zones[z].begin_m;
        const bool out = it->second < zones[z].end_m && v.d_m >= zones[z].end_m;
        if ((in && view.time_s() < w.t_in_s - kTie_s) ||
            (out && view.time_s() > w.t_out_s + kTie_s)) {
          ++outside_;
          std::fprintf(stderr,
                       "outside its window: %lld %s zone with %s at %.1f s, window [%.2f, %.2f]\n",
                       static_cast<long long>(id), in ? "entered" : "left",
                       sim::movement_name(w.other).c_str(), view.time_s(), w.t_in_s, w.t_out_s);
        }
      }
      it->second = v.d_m;
    }
  }

  void finish() const {
    std::fprintf(stderr, "zone crossings outside their window %lld\n",
                 static_cast<long long>(outside_));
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

  // Collisions of the decision interval so far (the runner clears them after it), with what
  // the table held for the two vehicles.
  void report_collisions(const sim::TrafficView& view) {
    const auto& events = world_->events().collisions;
    if (events.size() < reported_) reported_ = 0;  // a new interval
    for (; reported_ < events.size(); ++reported_) {
      const sim::CollisionEvent& e = events[reported_];
      std::fprintf(stderr, "collision at %.1f s: %lld (%s) and %lld (%s), %s\n", e.time_s,
                   static_cast<long long>(e.a), sim::movement_name(e.movement_a).c_str(),
                   static_cast<long long>(e.b), sim::movement_name(e.movement_b).c_str(),
                   e.in_box ? "in the box" : "on a lane");
      for (sim::VehicleId id : {e.a, e.b}) {
        const int i = view.index_of(id);
        if (i >= 0) {
          const sim::ObservedVehicle& v = view.vehicles()[i];
          std::fprintf(stderr, "  %lld: d %.2f m, speed %.2f m/s, crossed %d\n",
                       static_cast<long long>(id), v.d_m, v.speed_mps, v.crossed ? 1 : 0);
        }
      }
    }
  }

  control::AimController aim_;
  const sim::World* world_ = nullptr;
  std::size_t reported_ = 0;
  static constexpr double kTie_s = 1e-9;  // sums of sub-steps
  std::map<sim::VehicleId, bool> seen_;
  std::map<sim::VehicleId, double> last_d_;  // front's box coordinate a sub-step ago
  std::int64_t outside_ = 0;
  std::int64_t grants_ = 0, asked_ = 0;
  double speed_sum_ = 0.0, span_sum_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s INTERVAL_S SEED DEMAND [SCALE] [STEPS] [LAYOUT] [slots]\n",
                 argv[0]);
    return 2;
  }
  try {
    sim::ScenarioConfig cfg;
    cfg.demand.profile = argv[3];
    if (argc > 4) cfg.demand.scale = std::atof(argv[4]);
    if (argc > 6) cfg.layout.layout = config::parse_enum("layout", argv[6], sim::kLaneLayouts);
    control::AimConfig aim;
    aim.request_interval_s = std::atof(argv[1]);
    if (argc > 8) aim.buffer_s = std::atof(argv[8]);
    if (argc > 9) cfg.world.rv_rate = std::atof(argv[9]);
    const std::int64_t steps = argc > 5 ? std::atoll(argv[5]) : 1000;
    sim::World world(cfg, std::strtoull(argv[2], nullptr, 10));
    Traced traced(aim, argc > 7 && std::string(argv[7]) == "slots");
    traced.watch(&world);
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
