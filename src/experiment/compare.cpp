#include "sacrwb/experiment/compare.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>

#include "sacrwb/core/data_path.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"
#include "sacrwb/core/progress_meter.h"
#include "sacrwb/core/version.h"
#include "sacrwb/experiment/run_files.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/metric_table.h"
#include "tables.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;

namespace {

struct CompareFile {
  CompareConfig compare;
  void visit(config::Visitor& v) {
    v.section("compare", compare, "Controllers, scenarios and protocol of `sacrwb compare`.");
  }
};

// The IDM presets: "paper" is Table I; "realistic" is configs/realistic.toml (2 m jam gap).
std::vector<std::string> idm_overrides(const std::string& preset) {
  if (preset == "realistic") return {"idm.s0_m=2.0"};
  return {};
}

// "4x4" -> (4, 4); throws ConfigError naming compare.networks for anything else.
std::pair<int, int> parse_grid(const std::string& grid) {
  const auto x = grid.find('x');
  auto side = [&](const std::string& text) {
    if (text.empty() || text.size() > 3 ||
        text.find_first_not_of("0123456789") != std::string::npos)
      return -1;
    return std::stoi(text);
  };
  const int rows = x == std::string::npos ? -1 : side(grid.substr(0, x));
  const int cols = x == std::string::npos ? -1 : side(grid.substr(x + 1));
  if (rows < 1 || cols < 1 || rows > sim::kMaxGridSide || cols > sim::kMaxGridSide)
    throw ConfigError("", "compare.networks",
                      "'" + grid + "' is not ROWSxCOLS with sides 1-" +
                          std::to_string(sim::kMaxGridSide) + " (e.g. 1x4, 4x4)");
  return {rows, cols};
}

struct Scenario {
  std::string layout, idm, rv_rate, network;  // network "": the config's own
  std::string drivers, scale = "1";           // drivers "": the config's own
  std::vector<std::string> overrides() const {
    auto o = idm_overrides(idm);
    o.push_back("layout.layout=" + layout);
    o.push_back("world.rv_rate=" + rv_rate);
    if (!drivers.empty()) o.push_back("human.drivers=" + drivers);
    if (scale != "1") o.push_back("demand.scale=" + scale);
    if (!network.empty()) {
      const auto [rows, cols] = parse_grid(network);
      o.push_back("network.rows=" + std::to_string(rows));
      o.push_back("network.cols=" + std::to_string(cols));
    }
    return o;
  }
};

// A table heading's network part: empty for one intersection.
std::string network_text(const std::string& network) {
  return network.empty() || network == "1x1" ? std::string() : ", " + network + " network";
}

// A table heading's or progress line's mixed-traffic part: empty with every vehicle driven.
std::string rv_text(const std::string& rv_rate) {
  return rv_rate == "1" ? std::string() : ", rv_rate " + rv_rate;
}

// ... its drivers' part (empty: as configured) and its demand's scale (empty at 1).
std::string drivers_text(const std::string& drivers) {
  return drivers.empty() ? std::string() : ", " + drivers + " drivers";
}
std::string scale_text(const std::string& scale) {
  return scale == "1" ? std::string() : " x " + scale;
}

struct Entry {
  std::string label;                        // table name
  std::string run_dir;                      // empty: a rule controller named `label`
  std::vector<std::string> eval_overrides;  // a run's "@key=value" parts
};

// "label=RUN_DIR@key=value@key=value" -> the entry of a trained run.
Entry run_entry(const std::string& spec) {
  const auto eq = spec.find('=');
  Entry e{spec.substr(0, eq), "", {}};
  std::string rest = spec.substr(eq + 1);
  auto at = rest.find('@');
  e.run_dir = find_data(rest.substr(0, at));  // a shipped model once installed
  while (at != std::string::npos) {
    const auto next = rest.find('@', at + 1);
    e.eval_overrides.push_back(
        rest.substr(at + 1, next == std::string::npos ? next : next - at - 1));
    at = next;
  }
  return e;
}

// Where a scenario key given to `compare --set` belongs: the grid's axes, or the base config
// and a run's '@' overrides (one scenario for every cell would fight the axes).
std::string scenario_key_hint(const std::string& key) {
  if (key.rfind("compare.", 0) == 0) return "";
  if (key == "world.rv_rate")
    return "the share of controlled vehicles is an axis: compare.rv_rates";
  if (key == "layout.layout") return "the layout is an axis: compare.layouts";
  if (key == "network.rows" || key == "network.cols")
    return "the grid is an axis: compare.networks";
  if (key == "human.drivers") return "the drivers are an axis: compare.drivers";
  if (key == "demand.scale") return "the demand's scale is an axis: compare.demand_scales";
  return "a scenario key goes in the TOML file of compare.base_config (rule controllers) or as "
         "label=RUN_DIR@" +
         key + "=VALUE in compare.runs (a trained run's evaluation)";
}

// How `text` (an existing config.toml) differs from the configuration `ours`, key by key, so
// that a file whose comments changed still resumes.
std::string compare_config_differences(const std::string& text, const config::Visit& ours) {
  CompareFile f;
  return config_text_differences(text, config::visitor_of(f), ours);
}

// A trained run is compared only on the layout and IDM preset it was trained on.
bool run_matches(const std::string& run_dir, const Scenario& sc) {
  const std::string path = (fs::path(run_dir) / kConfigFile).string();
  const TrainConfig own = load_train_config(path, {});
  const TrainConfig moved = load_train_config(path, sc.overrides());
  auto section = [](sim::ScenarioConfig& s) {
    return config::to_toml([&s](config::Visitor& v) {
      v.section("layout", s.layout, "");
      v.section("idm", s.idm, "");
    });
  };
  TrainConfig a = own, b = moved;
  return section(a.scenario) == section(b.scenario);
}

}  // namespace

std::string compare_keys_toml(const std::string& path) {
  CompareFile file;
  const auto visit = config::visitor_of(file);
  if (!path.empty()) config::load_toml_file(path, visit);
  return config::to_toml(visit);
}

void CompareConfig::visit(config::Visitor& v) {
  static const std::string controllers_doc =
      "Rule controllers, comma-separated (" + control::rule_controller_list(", ") + ").";
  v.text("controllers", controllers, controllers_doc.c_str());
  v.text("runs", runs,
         "Trained runs as label=RUN_DIR, comma-separated; each is evaluated on the layout and "
         "IDM preset it was trained on. label=RUN_DIR@key=value@... overrides keys of the "
         "evaluation only (e.g. @shield.mode=kinematic).");
  v.flag("transfer", transfer,
         "Evaluate the trained runs on every layout and IDM preset of the grid, not only the "
         "ones they were trained on (transfer without retraining).");
  v.text("base_config", base_config,
         "TOML config the rule controllers' scenario starts from (empty: the defaults).");
  v.text("layouts", layouts, "Layouts, comma-separated (dedicated, shared).");
  v.text("idm", idm, "IDM presets, comma-separated: paper (Table I), realistic (s0 = 2 m).");
  v.text("rv_rates", rv_rates,
         "Mixed traffic: values of world.rv_rate, comma-separated, each in [0, 1] (the share of "
         "vehicles the controller drives; the others drive as 'human'), e.g. 0.25,0.5,0.75,1.");
  v.text("networks", networks,
         "Grids of intersections as ROWSxCOLS, comma-separated (1x1 one intersection, 1x4 a "
         "corridor, 4x4 a grid); every controller and run is evaluated on each. Empty: the "
         "network of the base config (rule controllers) and of each run.");
  v.text("demands", demands, "Demand presets or CSV files, comma-separated.");
  v.text("drivers", drivers,
         "Values of human.drivers, comma-separated (identical, heterogeneous); empty: the "
         "configured drivers.");
  v.text("demand_scales", demand_scales,
         "Values of demand.scale, comma-separated, each > 0: every demand at each scale (e.g. "
         "1,1.25,1.5).");
  v.integer("seeds", seeds, 1, 30, "Evaluation seeds.");
  v.integer("first_seed", first_seed, 0, 1 << 30, "First evaluation seed.");
  v.integer("episodes", episodes, 1, 10000, "Episodes per seed before the min_crossed rounds.");
  v.integer("steps", steps, 1, 1000000, "Decision steps per episode.");
  v.integer("min_crossed", min_crossed, 0, 100000000,
            "Episodes are added (one per seed per round) until this many vehicles crossed.");
  v.integer("max_episodes", max_episodes, 1, 100000, "Cap on episodes per seed.");
  v.flag("ramp", ramp, "Record the AWT/AQL series under the ramp demand (dedicated, paper IDM).");
  v.integer("ramp_episodes", ramp_episodes, 1, 1000, "Episodes per seed of the ramp series.");
}

CompareConfig::Lists CompareConfig::lists() const {
  const Lists l{split_list(controllers), split_list(runs),     split_list(layouts),
                split_list(idm),         split_list(rv_rates), split_list(networks),
                split_list(demands),     split_list(drivers),  split_list(demand_scales)};
  for (const auto& d : l.drivers)
    (void)config::parse_enum("compare.drivers", d, control::kDriverMixes);
  for (const auto& x : l.demand_scales) {
    char* end = nullptr;
    const double v = std::strtod(x.c_str(), &end);
    if (x.empty() || *end != '\0' || !(v > 0.0 && v <= 100.0))
      throw ConfigError("", "compare.demand_scales", "'" + x + "' is not a number in (0, 100]");
  }
  check_unique(l.drivers, "compare.drivers");
  check_unique(l.demand_scales, "compare.demand_scales");
  if (l.demand_scales.empty())
    throw ConfigError("", "compare.demand_scales", "needs at least one value (1: as configured)");
  const auto names = control::rule_controller_names();
  for (const auto& c : l.controllers)
    if (std::find(names.begin(), names.end(), c) == names.end())
      throw ConfigError(
          "", "compare.controllers",
          "'" + c + "' is not a rule controller; allowed: " + control::rule_controller_list(", "));
  std::vector<std::string> labels = l.controllers;
  check_unique(labels, "compare.controllers");
  for (const auto& r : l.runs) {
    const auto eq = r.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == r.size())
      throw ConfigError("", "compare.runs", "'" + r + "' is not label=RUN_DIR");
    const Entry e = run_entry(r);
    if (std::find(labels.begin(), labels.end(), e.label) != labels.end())
      throw ConfigError("", "compare.runs",
                        "label '" + e.label +
                            "' appears twice (in compare.runs or as a controller); its rows "
                            "could not be told apart");
    labels.push_back(e.label);
    (void)load_train_config(run_config_path(e.run_dir, "compare.runs", ""), e.eval_overrides);
  }
  for (const auto& layout : l.layouts)
    if (layout != "dedicated" && layout != "shared")
      throw ConfigError("", "compare.layouts", "'" + layout + "'; allowed: dedicated, shared");
  for (const auto& p : l.idm)
    if (p != "paper" && p != "realistic")
      throw ConfigError("", "compare.idm", "'" + p + "'; allowed: paper, realistic");
  check_rv_rates(rv_rates, "compare.rv_rates");
  for (const auto& n : l.networks) (void)parse_grid(n);
  check_unique(l.networks, "compare.networks");
  check_unique(l.layouts, "compare.layouts");
  check_unique(l.idm, "compare.idm");
  check_unique(l.rv_rates, "compare.rv_rates");
  check_unique(l.demands, "compare.demands");
  if (l.controllers.empty() && l.runs.empty())
    throw ConfigError("", "compare.controllers", "nothing to compare: no controllers and no runs");
  if (l.layouts.empty() || l.idm.empty() || l.demands.empty() || l.rv_rates.empty())
    throw ConfigError("", "compare",
                      "layouts, idm, rv_rates and demands each need at least one item");
  return l;
}

namespace {

int digits(const char* key) { return sim::metric_info(key).decimals; }

}  // namespace

std::string markdown_table(const std::vector<const EvalReport*>& rows,
                           const std::vector<std::string>& labels, const std::string& label_column,
                           bool by_driver) {
  // The shield's intervention rate, where any row has a shield that acted.
  bool shielded = false, network = false;
  for (const EvalReport* r : rows) {
    shielded |= shield_rate_of(*r) > 0;
    network |= r->network != "1x1";
  }
  std::string md = "| " + label_column +
                   " | AQL (veh) | AWT (s) | CR (%) [Wilson 95%] | delay (s) | throughput (veh/h) "
                   "| crossed | min service |" +
                   (by_driver ? " delay human / controlled (s) |" : "") +
                   (shielded ? " shield (%) |" : "") + (network ? " travel time (s) |" : "") +
                   "\n|---|---|---|---|---|---|---|---|" + (by_driver ? "---|" : "") +
                   (shielded ? "---|" : "") + (network ? "---|" : "") + "\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const EvalReport& r = *rows[i];
    // Each metric with the digits the metric table gives it (sim/metric_table.h).
    auto shown = [&](const char* key) { return fixed(r.metric(key).mean, digits(key)); };
    auto pm = [&](const char* key) {
      const MetricSummary& m = r.metric(key);
      return fixed(m.mean, digits(key)) + " ± " + fixed(m.ci95, digits(key));
    };
    const double cr = r.crossed ? 100.0 * r.collisions / r.crossed : 0.0;
    const int cr_digits = digits("collision_rate_pct");
    md += "| " + labels[i] + " | " + pm("aql_veh") + " | " + pm("awt_s") + " | " +
          fixed(cr, cr_digits) + " [" + fixed(r.cr_wilson_lo_pct, cr_digits) + ", " +
          fixed(r.cr_wilson_hi_pct, cr_digits) + "] | " + pm("delay_s") + " | " +
          pm("throughput_vph") + " | " + std::to_string(r.crossed) + " | " +
          fixed(r.by_movement.min_movement_service(), digits("min_movement_service")) + " |" +
          (by_driver ? " " + shown("delay_human_s") + " / " + shown("delay_controlled_s") + " |"
                     : "") +
          (shielded ? (shield_rate_of(r) < 0 ? std::string(" - |")
                                             : " " + fixed(100.0 * shield_rate_of(r), 1) + " |")
                    : "") +
          (network ? " " + pm("travel_time_s") + " |" : "") + "\n";
  }
  return md;
}

namespace {

// Every layout x IDM preset x rv rate (x grid) of the config.
std::vector<Scenario> compare_scenarios(const CompareConfig::Lists& c) {
  std::vector<Scenario> scenarios;
  const std::vector<std::string> networks =
      c.networks.empty() ? std::vector<std::string>{""} : c.networks;
  const std::vector<std::string> drivers =
      c.drivers.empty() ? std::vector<std::string>{""} : c.drivers;
  for (const auto& l : c.layouts)
    for (const auto& p : c.idm)
      for (const auto& rv : c.rv_rates)
        for (const auto& n : networks)
          for (const auto& d : drivers)
            for (const auto& x : c.demand_scales) scenarios.push_back({l, p, rv, n, d, x});
  return scenarios;
}

// One (scenario, demand, entry) evaluation and its row of the table.
struct Task {
  CompareRow row;
  EvalOptions eval;
};

EvalOptions make_eval(const CompareConfig& c, const Entry& e, const Scenario& sc,
                      const std::string& demand) {
  EvalOptions eo;
  if (e.run_dir.empty()) {
    eo.controller = e.label;
    eo.config_path = c.base_config;
  } else {
    eo.run_dir = e.run_dir;
  }
  eo.overrides = sc.overrides();
  eo.overrides.insert(eo.overrides.end(), e.eval_overrides.begin(), e.eval_overrides.end());
  eo.demand = demand;
  eo.seeds = c.seeds;
  eo.first_seed = c.first_seed;
  eo.episodes = c.episodes;
  eo.steps = c.steps;
  eo.min_crossed = c.min_crossed;
  eo.max_episodes = c.max_episodes;
  return eo;
}

// Every (scenario, demand, entry) evaluation, in table order.
std::vector<Task> table_tasks(const CompareConfig& c, const CompareConfig::Lists& lists,
                              const std::vector<Entry>& entries) {
  std::vector<Task> tasks;
  for (const auto& sc : compare_scenarios(lists))
    for (const auto& demand : lists.demands)
      for (const auto& e : entries) {
        if (!e.run_dir.empty() && !c.transfer && !run_matches(e.run_dir, sc)) continue;
        tasks.push_back(
            {{sc.layout, sc.idm, sc.rv_rate, demand, e.label, sc.network, sc.drivers, sc.scale, {}},
             make_eval(c, e, sc, demand)});
      }
  return tasks;
}

// The dynamic series: ramp demand, the first scenario on the dedicated layout, paper IDM.
std::vector<Task> ramp_tasks(const CompareConfig& c, const std::vector<Entry>& entries) {
  std::vector<Task> ramp;
  const Scenario ramp_sc{"dedicated", "paper", "1", "", "", "1"};
  if (!c.ramp) return ramp;
  for (const auto& e : entries) {
    if (!e.run_dir.empty() && !run_matches(e.run_dir, ramp_sc)) continue;
    EvalOptions eo = make_eval(c, e, ramp_sc, "ramp");
    eo.episodes = c.ramp_episodes;
    eo.min_crossed = 0;
    eo.record_series = true;
    ramp.push_back({{"dedicated", "paper", "1", "ramp", e.label, "", "", "1", {}}, eo});
  }
  return ramp;
}

// Everything an evaluation's result depends on, the files it reads included, so that a kept
// cell is reused only for the very same evaluation.
std::string describe(const Task& t) {
  const EvalOptions& e = t.eval;
  std::ostringstream d;
  d << "command compare\nsacrwb " << kVersion << " " << build_identity() << "\nlayout "
    << t.row.layout << "\nidm " << t.row.idm << "\nrv_rate " << t.row.rv_rate << "\nnetwork "
    << t.row.network << "\ndemand " << t.row.demand << "\nlabel " << t.row.controller
    << "\ncontroller " << e.controller << "\nrun_dir " << e.run_dir << "\nrun_config "
    << (e.run_dir.empty() ? "" : file_identity((fs::path(e.run_dir) / kConfigFile).string()))
    << "\nrun_checkpoint "
    << (e.run_dir.empty() ? "" : file_identity((fs::path(e.run_dir) / kCheckpointFile).string()))
    << "\nbase_config " << e.config_path << " " << file_identity(e.config_path) << "\ndemand_file "
    << file_identity(e.demand) << "\nseeds " << e.seeds << " from " << e.first_seed << "\nepisodes "
    << e.episodes << " max " << e.max_episodes << "\nsteps " << e.steps << "\nmin_crossed "
    << e.min_crossed << "\nseries " << e.record_series << "\n";
  for (const auto& ov : e.overrides) d << "override " << ov << "\n";
  return d.str();
}

// Runs every task the results directory does not hold yet, `jobs` at a time; returns every
// task's description, in order.
std::vector<std::string> run_tasks(const std::vector<Task*>& all, ResultsDir& out,
                                   const CompareOptions& o) {
  std::vector<std::string> descriptions;
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < all.size(); ++i) {
    descriptions.push_back(describe(*all[i]));
    if (auto kept = out.finished_cell(descriptions.back()))
      all[i]->row.report = std::move(*kept);
    else
      todo.push_back(i);
  }
  const std::size_t total = all.size(), reused = total - todo.size();
  if (!o.quiet && reused > 0) std::cerr << resume_note("compare", reused, total, o.out_dir) << "\n";
  std::mutex progress_mutex;
  std::size_t done = 0;
  ProgressMeter progress("compare", static_cast<long long>(todo.size()), !o.quiet, 0.0);
  auto run_task = [&](std::size_t i) {
    Task& t = *all[i];
    t.row.report = evaluate(t.eval);
    out.keep_cell(descriptions[i], t.row.report);
    std::lock_guard<std::mutex> lock(progress_mutex);
    const EvalReport& r = t.row.report;
    progress.update(static_cast<long long>(++done),
                    t.row.layout + "/" + t.row.idm + rv_text(t.row.rv_rate) +
                        network_text(t.row.network) + drivers_text(t.row.drivers) + "/" +
                        t.row.demand + scale_text(t.row.demand_scale) + " " + t.row.controller +
                        ": CR " + fixed(r.crossed ? 100.0 * r.collisions / r.crossed : 0.0, 3) +
                        "% AWT " + fixed(r.metric("awt_s").mean, 1) + "s (" +
                        std::to_string(r.crossed) + " crossed, " + fixed(r.wall_s, 0) + "s)");
  };
  parallel_for(todo.size(), static_cast<std::size_t>(o.jobs),
               [&](std::size_t k) { run_task(todo[k]); });
  progress.finish(std::to_string(todo.size()) + " evaluations" +
                  (reused ? ", " + std::to_string(reused) + " reused" : ""));
  return descriptions;
}

void write_table_csv(ResultsDir& out, const std::vector<Task>& tasks) {
  CsvText csv;
  std::vector<std::string> header = {"layout", "idm",          "rv_rate",    "network",   "drivers",
                                     "demand", "demand_scale", "demand_vph", "controller"};
  for (const auto& col : eval_columns()) header.push_back(col);
  // A network's own figures (empty for one intersection).
  for (const char* key : {"travel_time_s", "trip_delay_s"}) {
    header.push_back(key);
    header.push_back(sim::interval_column(key));
  }
  header.push_back("crossings");
  // The gridlock measure (docs/simulator.md): the worst episode's longest stretch with vehicles
  // queued before an empty box.
  header.push_back("longest_idle_box_s");
  csv.header(header);
  for (const auto& t : tasks) {
    csv << t.row.layout << t.row.idm << t.row.rv_rate << t.row.report.network << t.row.drivers
        << t.row.demand << t.row.demand_scale << t.row.report.demand_vph << t.row.controller;
    write_eval_columns(csv, t.row.report);
    if (t.row.report.network == "1x1") {
      csv << ""
          << ""
          << ""
          << ""
          << "";
    } else {
      const EvalReport& r = t.row.report;
      csv << r.metric("travel_time_s").mean << r.metric("travel_time_s").ci95
          << r.metric("trip_delay_s").mean << r.metric("trip_delay_s").ci95
          << r.metric("crossings").mean;
    }
    // Cells kept by an older build lack the metric: an empty cell, not a made-up 0.
    const auto& ms = t.row.report.metrics;
    const auto idle = std::find_if(ms.begin(), ms.end(),
                                   [](const auto& m) { return m.key == "longest_idle_box_s"; });
    if (idle != ms.end())
      csv << idle->mean;
    else
      csv << "";
    csv.end_row();
  }
  out.write("table.csv", csv.str());
}

// One markdown table per (scenario, demand), its controllers as rows.
void write_table_md(ResultsDir& out, const CompareConfig& c, const std::vector<Task>& tasks) {
  std::ostringstream md;
  md << "Evaluation: " << c.seeds << " seeds from " << c.first_seed << ", " << c.steps
     << " decision steps per episode, episodes added until at least " << c.min_crossed
     << " vehicles crossed; mean ± Student-t 95% half-width across seeds, collision rate with "
        "the Wilson 95% interval of the pooled counts. Delay counts the vehicles still "
        "waiting at the end too; min service is the smallest crossed / arrived over the "
        "controlled movements, from the counts pooled over every episode.\n";
  for (std::size_t b = 0; b < tasks.size();) {
    std::size_t e = b;
    std::vector<const EvalReport*> reports;
    std::vector<std::string> labels;
    while (e < tasks.size() && tasks[e].row.layout == tasks[b].row.layout &&
           tasks[e].row.idm == tasks[b].row.idm && tasks[e].row.rv_rate == tasks[b].row.rv_rate &&
           tasks[e].row.network == tasks[b].row.network &&
           tasks[e].row.drivers == tasks[b].row.drivers &&
           tasks[e].row.demand_scale == tasks[b].row.demand_scale &&
           tasks[e].row.demand == tasks[b].row.demand) {
      reports.push_back(&tasks[e].row.report);
      labels.push_back(tasks[e].row.controller);
      ++e;
    }
    md << "\n### " << tasks[b].row.layout << " layout, " << tasks[b].row.idm << " IDM"
       << rv_text(tasks[b].row.rv_rate) << network_text(tasks[b].row.network)
       << drivers_text(tasks[b].row.drivers) << ", " << tasks[b].row.demand
       << scale_text(tasks[b].row.demand_scale) << " demand ("
       << fixed(tasks[b].row.report.demand_vph, 0) << " veh/h)\n\n"
       << markdown_table(reports, labels, "controller", tasks[b].row.rv_rate != "1");
    b = e;
  }
  out.write("table.md", md.str());
}

void write_ramp_series(ResultsDir& out, const std::vector<Task>& ramp) {
  for (const auto& t : ramp) {
    CsvText csv;
    csv.header({"t_s", "demand_vph", "awt_s", "aql_veh", "queue_veh"});
    for (const auto& p : t.row.report.series) {
      csv << p.t_s << p.demand_vph << p.awt_s << p.aql_veh << p.queue_veh;
      csv.end_row();
    }
    out.write("ramp/" + t.row.controller + ".csv", csv.str());
  }
}

}  // namespace

std::vector<CompareRow> run_compare(const CompareOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("", "", "--out: a results directory is required");
  if (o.jobs < 1) throw ConfigError("", "", "--jobs: must be at least 1");
  CompareFile file;
  const auto visit = config::visitor_of(file);
  load_command_config(o.config_path, o.overrides, visit, "compare", "compare", scenario_key_hint);
  const CompareConfig& c = file.compare;
  const CompareConfig::Lists lists = c.lists();

  std::vector<Entry> entries;
  for (const auto& name : lists.controllers) entries.push_back({name, "", {}});
  for (const auto& r : lists.runs) entries.push_back(run_entry(r));
  std::vector<Task> tasks = table_tasks(c, lists, entries);
  std::vector<Task> ramp = ramp_tasks(c, entries);

  // Claimed (and its writability checked) before the first evaluation.
  const std::string config_text = config::to_toml(visit);
  ResultsDir out(
      o.out_dir, "compare", config_text,
      [&](const std::string& text) { return compare_config_differences(text, visit); },
      o.overwrite);
  std::vector<Task*> all;
  for (auto& t : tasks) all.push_back(&t);
  for (auto& t : ramp) all.push_back(&t);
  const std::vector<std::string> descriptions = run_tasks(all, out, o);
  write_table_csv(out, tasks);
  write_table_md(out, c, tasks);
  write_ramp_series(out, ramp);
  out.finish(descriptions);
  std::vector<CompareRow> rows;
  for (auto& t : tasks) rows.push_back(std::move(t.row));
  for (auto& t : ramp) rows.push_back(std::move(t.row));
  return rows;
}

}  // namespace sacrwb::experiment
