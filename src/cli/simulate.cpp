// `sacrwb simulate`: one controller on the built-in simulator, metrics as a table or JSON (the
// JSON adds the per-movement arrived_* and crossed_* counts);
// `sacrwb config`: the documented list of every configuration key.
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "output.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/ablate.h"
#include "sacrwb/experiment/compare.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/config.h"
#include "sacrwb/sim/network.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/backends.h"
#include "sacrwb/sumo/sumo_grid.h"

namespace sacrwb::cli {
namespace {

// Every command reads the same config file; simulate uses its scenario and controller parts.
using SimulateConfig = experiment::TrainConfig;

struct SimulateArgs {
  std::string controller = "fcfs";
  std::string demand;
  std::string layout;
  std::string config_path;
  std::string format = "table";
  std::string trace_path;
  std::string backend = "builtin";
  std::vector<std::string> overrides;
  std::uint64_t seed = 1;
  std::int64_t steps = 1000;
};

[[noreturn]] void bad_value(const std::string& flag, const std::string& value,
                            const std::string& allowed) {
  throw ConfigError("", "", flag + ": '" + value + "' is not allowed; allowed: " + allowed);
}

// A comma-separated --controller runs each controller on the same seed and demand.
std::vector<std::string> split_controllers(const std::string& list) {
  std::vector<std::string> controllers;
  for (std::size_t b = 0; b <= list.size();) {
    const std::size_t e = std::min(list.find(',', b), list.size());
    controllers.push_back(list.substr(b, e - b));
    b = e + 1;
  }
  return controllers;
}

// The flags that need no config (--demand is checked with the config, after it loads).
void validate(const SimulateArgs& a, const std::vector<std::string>& controllers) {
  const auto names = control::rule_controller_names();
  for (const auto& c : controllers)
    if (std::find(names.begin(), names.end(), c) == names.end() &&
        sumo::sumo_junction_of(c).empty())
      bad_value("--controller", c,
                control::rule_controller_list(", ") + ", " + sumo::kSumoBaselines +
                    " (or a comma-separated list)");
  const bool known_backend = std::any_of(sim::kBackendKinds.begin(), sim::kBackendKinds.end(),
                                         [&](const auto& b) { return a.backend == b.name; });
  if (!known_backend) bad_value("--backend", a.backend, "builtin, sumo");
  if (controllers.size() > 1 && !a.trace_path.empty())
    bad_value("--trace", a.trace_path, "one file per run: give a single --controller");
  if (a.format != "table" && a.format != "json") bad_value("--format", a.format, "table, json");
  const bool known_layout = std::any_of(sim::kLaneLayouts.begin(), sim::kLaneLayouts.end(),
                                        [&](const auto& l) { return a.layout == l.name; });
  if (!a.layout.empty() && !known_layout) bad_value("--layout", a.layout, "dedicated, shared");
  if (a.steps <= 0) bad_value("--steps", std::to_string(a.steps), "a positive integer");
}

// The config file, the overrides, then --demand and --layout over them.
SimulateConfig load_config(const SimulateArgs& a) {
  SimulateConfig cfg;
  const auto visit = config::visitor_of(cfg);
  if (!a.config_path.empty()) config::load_toml_file(a.config_path, visit);
  for (const auto& o : a.overrides) config::apply_override(o, visit);
  if (!a.demand.empty()) {
    if (!sim::is_demand_preset(a.demand) && a.demand.size() < 4)
      bad_value("--demand", a.demand, sim::demand_preset_list() + " or FILE.csv");
    cfg.scenario.demand.profile = a.demand;
  }
  if (!a.layout.empty())
    cfg.scenario.layout.layout = config::parse_enum("--layout", a.layout, sim::kLaneLayouts);
  return cfg;
}

// What every run of one simulate shares.
struct Simulation {
  const SimulateArgs& a;
  const SimulateConfig& cfg;
  sim::BackendKind backend;
  std::string layout, grid;

  control::EpisodeOptions episode_options() const {
    control::EpisodeOptions opt;
    opt.decision_steps = a.steps;
    opt.trace_path = a.trace_path;
    return opt;
  }
  Row row(Row metrics, double wall_s) const {
    metrics.push_back({"steps", static_cast<double>(a.steps)});
    metrics.push_back({"seed", static_cast<double>(a.seed)});
    metrics.push_back({"wall_s", wall_s});
    return metrics;
  }
};

// One controller at every intersection of a grid; with --format json, its line of JSON.
Row simulate_network(const Simulation& s, const std::string& name) {
  const SimulateArgs& a = s.a;
  const SimulateConfig& cfg = s.cfg;
  const sim::NetworkConfig& net = cfg.scenario.network;
  // SUMO's junction baselines: SUMO drives at every intersection.
  const std::string junction = sumo::sumo_junction_of(name);
  const bool on_sumo = s.backend == sim::BackendKind::kSumo || !junction.empty();
  std::unique_ptr<sim::Grid> world;
  if (on_sumo)
    world = std::make_unique<sumo::SumoGrid>(cfg.scenario, a.seed, junction);
  else
    world = std::make_unique<sim::Network>(cfg.scenario, a.seed);
  const control::NetworkEpisodeResult r = control::run_network_episode(
      *world,
      [&] { return control::make_rule_controller(junction.empty() ? name : "idm", cfg.control); },
      cfg.control.human, s.episode_options());
  Row row = s.row(r.metrics.items(), r.wall_s);
  if (a.format == "json") {
    Row json = row;
    const auto per_movement = r.metrics.totals.movement_items();
    json.insert(json.end(), per_movement.begin(), per_movement.end());
    std::vector<Row> nodes;
    for (int k = 0; k < world->size(); ++k) {
      Row node = {{"row", static_cast<double>(k / net.cols)},
                  {"col", static_cast<double>(k % net.cols)}};
      const auto items = r.metrics.intersections[k].items();
      node.insert(node.end(), items.begin(), items.end());
      nodes.push_back(std::move(node));
    }
    std::cout << to_json(json,
                         {{"controller", name},
                          {"demand", cfg.scenario.demand.profile},
                          {"backend", on_sumo ? "sumo" : "builtin"},
                          {"layout", s.layout},
                          {"network", s.grid}},
                         "intersections", nodes)
              << "\n";
  }
  return row;
}

// One controller at the single intersection; with --format json, its line of JSON.
Row simulate_one(const Simulation& s, const std::string& name) {
  const SimulateArgs& a = s.a;
  const SimulateConfig& cfg = s.cfg;
  // SUMO's junction baselines: SUMO drives, the controller's commands are not applied.
  const std::string junction = sumo::sumo_junction_of(name);
  const auto world = sumo::make_backend(junction.empty() ? s.backend : sim::BackendKind::kSumo,
                                        cfg.scenario, a.seed, junction);
  auto controller = control::make_rule_controller(junction.empty() ? name : "idm", cfg.control);
  const control::EpisodeResult r =
      run_episode(*world, *controller, cfg.control.human, s.episode_options());
  Row row = s.row(r.metrics.items(), r.wall_s);
  if (a.format == "json") {  // one object per line, one line per controller
    Row json = row;
    const auto per_movement = r.metrics.movement_items();
    json.insert(json.end(), per_movement.begin(), per_movement.end());
    std::cout << to_json(json, {{"controller", name},
                                {"demand", cfg.scenario.demand.profile},
                                {"backend", junction.empty() ? a.backend : "sumo"},
                                {"layout", s.layout}})
              << "\n";
  }
  return row;
}

int run_simulate(const SimulateArgs& a) {
  const std::vector<std::string> controllers = split_controllers(a.controller);
  validate(a, controllers);
  const SimulateConfig cfg = load_config(a);
  const sim::BackendKind backend = sim::parse_backend(a.backend);
  const std::string layout = sim::to_string(cfg.scenario.layout.layout);
  cfg.scenario.validate();
  sim::check_warmup(cfg.scenario.world, a.steps, "world.warmup_s", "--steps");
  const sim::NetworkConfig& net = cfg.scenario.network;
  const bool network = net.nodes() > 1;
  const Simulation s{a, cfg, backend, layout,
                     std::to_string(net.rows) + "x" + std::to_string(net.cols)};
  std::vector<Row> rows;
  for (const auto& name : controllers)
    rows.push_back(network ? simulate_network(s, name) : simulate_one(s, name));
  if (a.format == "table") {
    std::cout << "demand " << cfg.scenario.demand.profile << ", layout " << layout << ", backend "
              << a.backend << (network ? ", network " + s.grid : "") << ", seed " << a.seed << ", "
              << a.steps << " steps"
              << (a.controller.find("sumo:") != std::string::npos ? " (sumo:* always on SUMO)" : "")
              << "\n";
    print_table(std::cout, controllers, rows);
  }
  return kExitOk;
}

// One line per registered rule controller, under the options of `simulate --help`.
std::string rule_controllers_footer() {
  std::size_t width = 0;
  for (const control::RuleControllerEntry& e : control::rule_controllers())
    width = std::max(width, std::string(e.name).size());
  std::string out = "Rule controllers:\n";
  for (const control::RuleControllerEntry& e : control::rule_controllers()) {
    const std::string name = e.name;
    std::string sections;
    for (const std::string& s : e.sections()) sections += (sections.empty() ? "[" : " [") + s + "]";
    out += "  " + name + std::string(width + 2 - name.size(), ' ') + e.help +
           (sections.empty() ? "" : " (config: " + sections + ")") + "\n";
  }
  return out;
}

}  // namespace

Runner add_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Run rule controllers for one episode, side by side (built-in simulator, or SUMO)");
  sub->add_option("--controller", args->controller,
                  control::rule_controller_list(" | ") +
                      " | sumo:allway_stop | sumo:priority | sumo:traffic_light (SUMO's own "
                      "junctions, always on SUMO), or a comma-separated list to compare")
      ->capture_default_str();
  sub->add_option("--demand", args->demand,
                  "low | medium | high | ramp | none | FILE.csv (default: config, medium)")
      ->transform(demand_input);
  sub->add_option("--seed", args->seed, "Random seed")->capture_default_str()->check(seed_range());
  sub->add_option("--steps", args->steps, "Decision steps (1 s each by default)")
      ->capture_default_str()
      ->check(integer_in(1, kMaxDecisionSteps));
  sub->add_option("--layout", args->layout, "dedicated | shared (default: config, dedicated)");
  sub->add_option("--config", args->config_path, "TOML config file");
  sub->add_option("--set", args->overrides, "Override a config key: section.key=value");
  sub->add_option("--format", args->format, "table | json")->capture_default_str();
  sub->add_option("--trace", args->trace_path, "Write every vehicle's state per decision step");
  sub->add_option("--backend", args->backend, "builtin | sumo (SUMO through libsumo)")
      ->capture_default_str();
  sub->footer(rule_controllers_footer());
  return [args] { return run_simulate(*args); };
}

Runner add_config(CLI::App& app) {
  struct Args {
    std::string path, file = "run";
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "config", "List every key a config file may hold, with its default, range and help");
  sub->add_option("file", args->file,
                  "Which config file: run (simulate, train, eval: the default), compare "
                  "(sacrwb compare --config) or ablation (sacrwb ablate --config)")
      ->check(CLI::IsMember({"run", "compare", "ablation"}));
  sub->add_option("--config", args->path, "Show the values resolved from this TOML file");
  return [args] {
    if (args->file == "compare") {
      std::cout << experiment::compare_keys_toml(args->path);
    } else if (args->file == "ablation") {
      std::cout << experiment::ablation_keys_toml(args->path);
    } else {
      SimulateConfig cfg;
      const auto visit = config::visitor_of(cfg);
      if (!args->path.empty()) config::load_toml_file(args->path, visit);
      std::cout << config::to_toml(visit);
    }
    return kExitOk;
  };
}

}  // namespace sacrwb::cli
