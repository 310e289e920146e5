// Traces 'aim''s requests over one episode of the built-in simulator, every vehicle automated:
// one line per grant with the time the vehicle entered the control zone, how many times it
// asked, its speed and distance to the line when granted, and the span its plan reserves
// (first zone entry to last zone exit). docs/aim.md reads the request interval's effect from it.
//   build/bench/aim_requests INTERVAL_S SEED DEMAND [SCALE] [STEPS] [LAYOUT] [slots]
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
    check_plans(view);
  }
  void check_plans(const sim::TrafficView& view) {
    for (const auto& [id, r] : aim_.granted()) {
      auto& t = track_[id];
      if (t.windows_in != r.windows.front().t_in_s || t.cruise != r.cruise_mps) {
        const int i = view.index_of(id);
        if (i < 0) continue;
        t.windows_in = r.windows.front().t_in_s;
        t.cruise = r.cruise_mps;
        t.p = aim_.guard()->plan(view, i, r.cruise_mps);
        t.start = view.time_s();
        t.warned = false;
        t.regrants++;
      }
    }
    for (const auto& [id, r] : aim_.granted()) {
      const int i = view.index_of(id);
      if (i < 0) continue;
      const sim::ObservedVehicle& v = view.vehicles()[i];
      const auto& zones = view.layout().zones(v.movement);
      auto& last = last_d_[id];
      for (std::size_t z = 0; z < zones.size() && z < r.windows.size(); ++z) {
        const auto& w = r.windows[z];
        if (last < zones[z].begin_m && v.d_m >= zones[z].begin_m && view.time_s() < w.t_in_s - 1e-9)
          std::fprintf(stderr, "EARLY entry %lld zone with %s at %.1f, window in %.2f (cruise %.1f)\n", (long long)id, sim::movement_name(w.other).c_str(), view.time_s(), w.t_in_s, r.cruise_mps);
        if (last < zones[z].end_m && v.d_m >= zones[z].end_m && view.time_s() > w.t_out_s + 1e-9)
          { const auto& rec = world_->vehicle_records()[i]; const int li = view.index_of(rec.leader);
          std::fprintf(stderr, "LATE exit %lld zone with %s at %.1f, window out %.2f (cruise %.1f) leader %lld %s gap %.1f speed %.2f granted %d\n", (long long)id, sim::movement_name(w.other).c_str(), view.time_s(), w.t_out_s, r.cruise_mps, (long long)rec.leader, li >= 0 ? sim::movement_name(view.vehicles()[li].movement).c_str() : "-", rec.gap_m, rec.leader_speed_mps, (int)aim_.guard()->is_granted(rec.leader)); }
      }
      last = v.d_m;
    }
    for (auto& [id, t] : track_) {
      const int i = view.index_of(id);
      if (i < 0 || t.warned || t.p.fast.empty()) continue;
      const auto k = static_cast<std::size_t>(std::lround((view.time_s() - t.start) / 0.1));
      if (k >= t.p.fast.size() || k >= t.p.slow.size()) continue;
      const double d = view.vehicles()[i].d_m;
      if (id == 16 && view.time_s() > 57.9 && view.time_s() < 58.7) {
        const sim::Leader L = view.leader(i);
        const auto& rec = world_->vehicle_records()[i];
        std::fprintf(stderr, "  leader %lld gap %.3f speed %.3f | world leader %lld gap %.3f speed %.3f yielding %d\n", (long long)L.id, L.gap_m, L.speed_mps, (long long)rec.leader, rec.gap_m, rec.leader_speed_mps, (int)rec.yielding);
      }
      if (id == 16 && view.time_s() > 57.9 && view.time_s() < 58.7)
        std::fprintf(stderr, "  16 t %.1f d %.4f v %.4f acc %.3f cmd %d/%d/%.3f crossed %d | fast d %.4f v %.4f a %.3f | slow d %.4f v %.4f\n", view.time_s(), d, view.vehicles()[i].speed_mps, view.vehicles()[i].acc_mps2, (int)view.vehicles()[i].command.kind, (int)view.vehicles()[i].command.reserved, view.vehicles()[i].command.acc_mps2, (int)view.vehicles()[i].crossed, t.p.fast[k].d_m, t.p.fast[k].v_mps, t.p.fast[k].a_mps2, t.p.slow[k].d_m, t.p.slow[k].v_mps);
      if (d > t.p.fast[k].d_m + 1e-6 || d < t.p.slow[k].d_m - 1e-6) {
        std::fprintf(stderr, "off plan: %lld at %.1f (k %zu, regrants %d, cruise %.1f): d %.3f fast %.3f slow %.3f speed %.2f fast %.2f slow %.2f\n",
          (long long)id, view.time_s(), k, t.regrants, t.cruise, d, t.p.fast[k].d_m, t.p.slow[k].d_m, view.vehicles()[i].speed_mps, t.p.fast[k].v_mps, t.p.slow[k].v_mps);
        t.warned = true;
      }
    }
  }
  struct Track { double windows_in = -1, cruise = -2, start = 0; control::ZoneGuard::Plan p; bool warned = false; int regrants = 0; };
  std::map<sim::VehicleId, Track> track_;
  std::map<sim::VehicleId, double> last_d_;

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
  std::map<sim::VehicleId, bool> seen_;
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
