// Cost of grids of intersections (sim/network.h): vehicle-seconds simulated per wall second and
// heap bytes per vehicle for 1x1 to 16x16 grids at medium demand with fcfs and aim. Each run
// warms up (trips of a big grid take minutes to cross it), then measures a 1000 s window and
// checks that the network flows in it: exited >= 0.8 x inserted and the insertion backlog at
// most 5 % of the arrivals, so a gridlocked network cannot look cheap.
//   build/bench/network_scale [REPETITIONS] [LARGEST_SIDE]
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/controller.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/sim/network.h"

namespace {

using namespace sacrwb;

constexpr double kWarmup_s = 1000.0;
constexpr double kWindow_s = 1000.0;
constexpr double kMinExitedShare = 0.8;
constexpr double kMaxBacklogShare = 0.05;

std::size_t heap_bytes() { return mallinfo2().uordblks; }

struct Totals {
  std::int64_t inserted = 0, exited = 0, backlog = 0;
  double vehicle_seconds = 0;
};

Totals totals(const sim::Network& net) {
  Totals t;
  t.inserted = net.inserted();
  t.exited = net.exited();
  for (int k = 0; k < net.size(); ++k) {
    t.vehicle_seconds += net.node(k).recorder().vehicle_seconds;
    t.backlog += net.node(k).metrics().backlog;
  }
  return t;
}

struct Run {
  double veh_s_per_s = 0, bytes_per_vehicle = 0, mean_vehicles = 0, exited_share = 0;
  double backlog_share = 0;
  std::int64_t collisions = 0;
  bool flows = false;
};

Run run(int side, const std::string& controller, std::uint64_t seed) {
  sim::ScenarioConfig cfg;
  cfg.network.rows = cfg.network.cols = side;
  cfg.demand.profile = "medium";
  const control::ControlConfig control_cfg;
  sim::Network net(cfg, seed);
  control::NetworkControllers controllers(
      net.size(), [&] { return control::make_rule_controller(controller, control_cfg); },
      control_cfg.human);
  const std::size_t heap_empty = heap_bytes();
  auto advance = [&](double seconds) {
    const auto steps = static_cast<std::int64_t>(seconds / cfg.world.decision_interval_s);
    for (std::int64_t s = 0; s < steps; ++s) controllers.decision(net);
  };
  advance(kWarmup_s);
  const Totals a = totals(net);
  const auto start = std::chrono::steady_clock::now();
  advance(kWindow_s);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Totals b = totals(net);
  Run r;
  const double vehicle_s = b.vehicle_seconds - a.vehicle_seconds;
  r.veh_s_per_s = vehicle_s / wall_s;
  r.mean_vehicles = vehicle_s / kWindow_s;
  const double present = static_cast<double>(net.present());
  r.bytes_per_vehicle =
      present > 0 ? (static_cast<double>(heap_bytes()) - static_cast<double>(heap_empty)) / present
                  : 0.0;
  const double inserted = static_cast<double>(b.inserted - a.inserted);
  r.exited_share = inserted > 0 ? static_cast<double>(b.exited - a.exited) / inserted : 0.0;
  const double arrivals = inserted + static_cast<double>(b.backlog - a.backlog);
  r.backlog_share = arrivals > 0 ? static_cast<double>(b.backlog) / arrivals : 0.0;
  r.collisions = net.metrics().totals.collisions;
  r.flows = r.exited_share >= kMinExitedShare && r.backlog_share <= kMaxBacklogShare;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const int largest = argc > 2 ? std::max(1, std::atoi(argv[2])) : 16;
  std::printf(
      "grid  controller  vehicles  veh-s/s (median of %d)  cost vs 1x1  bytes/vehicle  "
      "exited/inserted  backlog  collisions  flows\n",
      repetitions);
  for (const char* controller : {"fcfs", "aim"}) {
    double base_cost = 0;
    for (int side = 1; side <= largest; side *= 2) {
      std::vector<Run> runs;
      for (int i = 0; i < repetitions; ++i)
        runs.push_back(run(side, controller, static_cast<std::uint64_t>(i + 1)));
      std::sort(runs.begin(), runs.end(),
                [](const Run& x, const Run& y) { return x.veh_s_per_s < y.veh_s_per_s; });
      const Run& m = runs[runs.size() / 2];
      const double cost = 1.0 / m.veh_s_per_s;
      if (side == 1) base_cost = cost;
      bool flows = true;
      std::int64_t collisions = 0;
      for (const Run& r : runs) {
        flows = flows && r.flows;
        collisions += r.collisions;
      }
      std::printf(
          "%2dx%-2d %-10s  %8.0f  %10.2f M            %5.2fx       %8.0f       %5.3f          "
          "%5.3f  %6lld      %s\n",
          side, side, controller, m.mean_vehicles, m.veh_s_per_s / 1e6, cost / base_cost,
          m.bytes_per_vehicle, m.exited_share, m.backlog_share, static_cast<long long>(collisions),
          flows ? "yes" : "NO");
      std::fflush(stdout);
    }
  }
  return 0;
}
