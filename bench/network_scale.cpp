// Cost of grids of intersections (sim/network.h): vehicle-seconds simulated per wall second and
// heap bytes per vehicle for 1x1 to 16x16 grids at medium demand with fcfs and aim. Each run
// warms up (trips of a big grid take minutes to cross it), then measures a 1000 s window and
// checks that the network flows in it: exited >= 0.8 x inserted and the insertion backlog at
// most 5 % of the arrivals, so a gridlocked network cannot look cheap. With `sumo` it also runs
// fcfs on the same grids in SUMO (sumo/sumo_grid.h: same demand, routes and 0.1 s step) up to
// 4x4, and prints the built-in simulator's speed over SUMO's.
// `ns/node-step` is the wall time per intersection and sub-step; a demand SCALE (< 1: fewer
// vehicles per intersection) compares a single intersection with a grid at equal load.
// THREADS sets network.threads (a single intersection always runs on one); `cpu cost` is the
// process's CPU time per vehicle-second against the single intersection's wall time per
// vehicle-second, a waiting thread's spinning included.
//   build/bench/network_scale [REPETITIONS] [LARGEST_SIDE] [sumo | SCALE] [THREADS]
#include <malloc.h>
#include <time.h>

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
#include "sacrwb/sumo/session.h"
#include "sacrwb/sumo/sumo_grid.h"

namespace {

using namespace sacrwb;

constexpr double kWarmup_s = 1000.0;
constexpr double kWindow_s = 1000.0;
constexpr double kMinExitedShare = 0.8;
constexpr double kMaxBacklogShare = 0.05;

std::size_t heap_bytes() { return mallinfo2().uordblks; }

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Totals {
  std::int64_t inserted = 0, exited = 0, backlog = 0;
  double vehicle_seconds = 0;
};

Totals totals(const sim::Grid& net) {
  const sim::Metrics m = net.metrics().totals;
  return {m.inserted, m.exited, m.backlog, m.vehicle_seconds};
}

struct Run {
  double veh_s_per_s = 0, bytes_per_vehicle = 0, mean_vehicles = 0, exited_share = 0;
  double backlog_share = 0, ns_per_node_step = 0, cpu_s_per_veh_s = 0;
  std::int64_t collisions = 0;
  bool flows = false;
};

Run run(int side, const std::string& controller, std::uint64_t seed, bool sumo = false,
        double scale = 1.0, int threads = 1) {
  sim::ScenarioConfig cfg;
  cfg.network.rows = cfg.network.cols = side;
  cfg.network.threads = threads;
  cfg.demand.profile = "medium";
  cfg.demand.scale = scale;
  const control::ControlConfig control_cfg;
  std::unique_ptr<sim::Grid> grid;
  if (sumo)
    grid = std::make_unique<sumo::SumoGrid>(cfg, seed);
  else
    grid = std::make_unique<sim::Network>(cfg, seed);
  sim::Grid& net = *grid;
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
  const double cpu_start_s = cpu_seconds();
  advance(kWindow_s);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_s = cpu_seconds() - cpu_start_s;
  const Totals b = totals(net);
  Run r;
  const double vehicle_s = b.vehicle_seconds - a.vehicle_seconds;
  r.veh_s_per_s = vehicle_s / wall_s;
  r.cpu_s_per_veh_s = cpu_s / vehicle_s;
  r.ns_per_node_step =
      wall_s * 1e9 / (static_cast<double>(net.size()) * kWindow_s / cfg.world.dt_s);
  r.mean_vehicles = vehicle_s / kWindow_s;
  const double present = static_cast<double>(net.metrics().totals.present);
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

// fcfs on the same grids in the built-in simulator (median of `repetitions`) and in SUMO (one
// run: its cost barely varies), up to 4x4.
int compare_with_sumo(int repetitions, int largest) {
  if (!sumo::Session::available()) {
    std::printf("built without SUMO: no comparison\n");
    return 1;
  }
  std::printf(
      "\ngrid  backend   vehicles  veh-s/s     exited/inserted  backlog  flows  built-in / SUMO\n");
  for (int side = 1; side <= std::min(largest, 4); side *= 2) {
    std::vector<Run> runs;
    for (int i = 0; i < repetitions; ++i)
      runs.push_back(run(side, "fcfs", static_cast<std::uint64_t>(i + 1)));
    std::sort(runs.begin(), runs.end(),
              [](const Run& x, const Run& y) { return x.veh_s_per_s < y.veh_s_per_s; });
    const Run& b = runs[runs.size() / 2];
    const Run s = run(side, "fcfs", 1, true);
    for (const auto& [name, r] : {std::pair<const char*, const Run*>{"builtin", &b}, {"sumo", &s}})
      std::printf(
          "%2dx%-2d %-8s  %8.0f  %9.0f   %5.3f            %5.3f    %-3s    %s\n", side, side, name,
          r->mean_vehicles, r->veh_s_per_s, r->exited_share, r->backlog_share,
          r->flows ? "yes" : "NO",
          r == &s ? (std::to_string(static_cast<int>(b.veh_s_per_s / s.veh_s_per_s)) + "x").c_str()
                  : "");
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const int largest = argc > 2 ? std::max(1, std::atoi(argv[2])) : 16;
  if (argc > 3 && std::string(argv[3]) == "sumo") return compare_with_sumo(repetitions, largest);
  const double scale = argc > 3 ? std::atof(argv[3]) : 1.0;
  if (!(scale > 0.0)) {
    std::fprintf(stderr, "network_scale: SCALE must be a positive number, got '%s'\n", argv[3]);
    return 2;
  }
  const int threads = argc > 4 ? std::atoi(argv[4]) : 1;
  if (threads < 1 || threads > sim::kMaxNetworkThreads) {
    std::fprintf(stderr, "network_scale: THREADS must be 1 to %lld, got '%s'\n",
                 static_cast<long long>(sim::kMaxNetworkThreads), argv[4]);
    return 2;
  }
  std::printf(
      "grid  controller  vehicles  veh-s/s (median of %d)  cost vs 1x1  cpu cost vs 1x1  "
      "ns/node-step  bytes/vehicle  exited/inserted  backlog  collisions  flows  (demand scale "
      "%g, %d threads)\n",
      repetitions, scale, threads);
  for (const char* controller : {"fcfs", "aim"}) {
    double base_cost = 0, base_cpu = 0;
    for (int side = 1; side <= largest; side *= 2) {
      std::vector<Run> runs;
      for (int i = 0; i < repetitions; ++i)
        runs.push_back(
            run(side, controller, static_cast<std::uint64_t>(i + 1), false, scale, threads));
      std::sort(runs.begin(), runs.end(),
                [](const Run& x, const Run& y) { return x.veh_s_per_s < y.veh_s_per_s; });
      const Run& m = runs[runs.size() / 2];
      const double cost = 1.0 / m.veh_s_per_s;
      // The single intersection runs on one thread: its CPU time is its wall time (its 1000 s
      // window takes milliseconds, too short for the process's CPU clock).
      if (side == 1) base_cost = base_cpu = cost;
      bool flows = true;
      std::int64_t collisions = 0;
      for (const Run& r : runs) {
        flows = flows && r.flows;
        collisions += r.collisions;
      }
      std::printf(
          "%2dx%-2d %-10s  %8.0f  %10.2f M            %5.2fx       %5.2fx            %8.0f      "
          "%8.0f       %5.3f          %5.3f  %6lld      %s\n",
          side, side, controller, m.mean_vehicles, m.veh_s_per_s / 1e6, cost / base_cost,
          side == 1 ? 1.0 : m.cpu_s_per_veh_s / base_cpu, m.ns_per_node_step, m.bytes_per_vehicle,
          m.exited_share, m.backlog_share, static_cast<long long>(collisions),
          flows ? "yes" : "NO");
      std::fflush(stdout);
    }
  }
  return 0;
}
