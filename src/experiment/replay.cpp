// Recording for `sacrwb replay`: the episode run with the chosen controller, one frame taken
// after every decision step; the page is written by report/replay_page.h.
#include "sacrwb/experiment/replay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/run_files.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/config.h"
#include "sacrwb/sim/kinematics.h"
#include "sacrwb/sim/network.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
using report::Replay;
using report::ReplayFrame;
using report::ReplayVehicle;

namespace {

[[noreturn]] void bad_value(const std::string& flag, const std::string& value,
                            const std::string& allowed) {
  throw ConfigError("", "", flag + ": '" + value + "' is not allowed; allowed: " + allowed);
}

void validate(const ReplayOptions& o) {
  if (o.run_dir.empty() == o.controller.empty())
    throw ConfigError("", "", "replay: give exactly one of --run RUN_DIR or --controller NAME");
  if (!o.controller.empty()) {
    const auto names = control::rule_controller_names();
    if (std::find(names.begin(), names.end(), o.controller) == names.end())
      bad_value("--controller", o.controller, control::rule_controller_list(", "));
  }
  if (!o.run_dir.empty() && !o.config_path.empty())
    throw ConfigError("", "",
                      "--config: not used with --run (the run's config.toml is; --set overrides "
                      "it)");
  if (o.steps < 1) bad_value("--steps", std::to_string(o.steps), "a positive integer");
  if (!std::isfinite(o.max_page_mb) || o.max_page_mb <= 0)
    bad_value("--max-mb", std::to_string(o.max_page_mb), "a number of MB > 0");
  if (!o.layout.empty() && o.layout != "dedicated" && o.layout != "shared")
    bad_value("--layout", o.layout, "dedicated, shared");
  if (!o.demand.empty() && !sim::is_demand_preset(o.demand) && o.demand.size() < 4)
    bad_value("--demand", o.demand, sim::demand_preset_list() + " or FILE.csv");
}

// The vehicles of intersection `node` of `nodes` (one: the single intersection, ids as they
// are), its box centre at `centre`.
void add_vehicles(ReplayFrame& f, const sim::World& world, int node, int nodes, sim::Vec2 centre) {
  const sim::Layout& layout = world.layout();
  const double control_m = world.config().layout.control_distance_m;
  for (const sim::ObservedVehicle& v : world.vehicles()) {
    // The footprint is the trace's pose taken half a length back: the rectangle the
    // simulator itself tests for collisions, so curves in the box are drawn as simulated.
    const sim::Obb box = layout.footprint(v.movement, v.pos_m, v.length_m, v.width_m);
    ReplayVehicle r;
    r.id = v.id * nodes + node;
    r.movement = v.movement;
    r.x_m = box.c.x + centre.x;
    r.y_m = box.c.y + centre.y;
    r.heading_rad = std::atan2(box.u.y, box.u.x);
    r.length_m = v.length_m;
    r.width_m = v.width_m;
    r.speed_mps = v.speed_mps;
    r.acc_mps2 = v.acc_mps2;
    r.controlled = v.controlled && v.in_control_zone(control_m);
    f.vehicles.push_back(r);
    // The queue of the AQL metric, counted over all lanes.
    if (sim::is_queued(v)) ++f.queued_veh;
  }
}

ReplayFrame take_frame(const sim::World& world) {
  const sim::Metrics m = world.metrics();
  ReplayFrame f;
  f.time_s = world.time_s();
  f.awt_s = m.awt_s;
  f.crossed = m.crossed;
  f.collisions = m.collisions;
  f.vehicles.reserve(world.vehicles().size());
  add_vehicles(f, world, 0, 1, {0.0, 0.0});
  return f;
}

// A grid's frame: the network totals, every intersection's vehicles at its place.
ReplayFrame take_frame(const sim::Network& net, const std::vector<report::ReplayNode>& nodes) {
  const sim::Metrics m = net.metrics().totals;
  ReplayFrame f;
  f.time_s = net.time_s();
  f.awt_s = m.awt_s;
  f.crossed = m.crossed;
  f.collisions = m.collisions;
  for (int k = 0; k < net.size(); ++k)
    add_vehicles(f, net.node(k), k, net.size(), {nodes[k].x_m, nodes[k].y_m});
  return f;
}

constexpr double kBytesPerMb = 1e6;

std::string mb_text(double bytes) {
  char buf[32];
  const double mb = bytes / kBytesPerMb;
  std::snprintf(buf, sizeof buf, mb < 10 ? "%.1f MB" : "%.0f MB", mb);
  return buf;
}

// Watches the page's size while the episode records, so that a long episode is refused in
// seconds rather than after minutes of recording: at steps 50, 100, 200, ... the page of the
// frames so far is measured and its size at the last step projected from them (an early
// projection is low while the approaches fill up; later ones catch up).
class PageBudget {
 public:
  PageBudget(const ReplayOptions& o, const Replay& rep) : o_(o), rep_(rep) {}

  void after_step(std::int64_t step) {
    if (step < next_check_ || step >= o_.steps) return;  // write_replay measures the last
    next_check_ *= 2;
    if (base_bytes_ < 0) {
      Replay empty = rep_;
      empty.frames.clear();
      base_bytes_ = static_cast<double>(report::replay_html(empty).size());
    }
    const double now = static_cast<double>(report::replay_html(rep_).size());
    const double projected = base_bytes_ + (now - base_bytes_) / static_cast<double>(step) *
                                               static_cast<double>(o_.steps);
    const std::string what = "--steps " + std::to_string(o_.steps) +
                             ": the replay page would be about " + mb_text(projected) +
                             " (projected from the first " + std::to_string(step) + " steps)";
    if (projected > o_.max_page_mb * kBytesPerMb)
      throw InputError(what + ", above the " + mb_text(o_.max_page_mb * kBytesPerMb) +
                       " limit; lower --steps or raise --max-mb");
    if (!warned && projected > kReplayWarnMb * kBytesPerMb) {
      std::cerr << "sacrwb: warning: " << what << "; a browser takes long to open such a page\n";
      warned = true;
    }
  }
  bool warned = false;

 private:
  static constexpr std::int64_t kFirstCheck = 50;
  const ReplayOptions& o_;
  const Replay& rep_;
  std::int64_t next_check_ = kFirstCheck;
  double base_bytes_ = -1;
};

Replay record(const ReplayOptions& o, bool* warned) {
  validate(o);
  TrainConfig cfg;
  std::unique_ptr<control::Controller> controller;
  Replay rep;
  if (!o.run_dir.empty()) {
    cfg = load_train_config(run_config_path(o.run_dir), o.overrides);
    set_torch_threads(static_cast<int>(cfg.train.threads));
    controller = load_policy_controller(o.run_dir, cfg);
    // The evaluation protocol's mode: a stop in the box is not removed as in training.
    cfg.scenario.world.mode = sim::WorldMode::kTest;
    rep.controller = cfg.algorithm + ":" + o.run_dir;
  } else {
    cfg = load_train_config(o.config_path, o.overrides);
    controller = control::make_rule_controller(o.controller, cfg.control);
    rep.controller = o.controller;
  }
  if (!o.demand.empty()) cfg.scenario.demand.profile = o.demand;
  if (!o.layout.empty())
    cfg.scenario.layout.layout = config::parse_enum("--layout", o.layout, sim::kLaneLayouts);
  cfg.scenario.validate();

  rep.demand = cfg.scenario.demand.profile;
  rep.layout = sim::to_string(cfg.scenario.layout.layout);
  rep.seed = o.seed;
  rep.decision_interval_s = cfg.scenario.world.decision_interval_s;
  rep.layout_config = cfg.scenario.layout;
  rep.frames.reserve(static_cast<std::size_t>(o.steps));

  control::EpisodeOptions opt;
  opt.decision_steps = o.steps;
  PageBudget budget(o, rep);
  if (cfg.scenario.network.nodes() > 1) {
    // The same network and seeding as `simulate --seed`; one controller per intersection.
    sim::Network net(cfg.scenario, o.seed);
    const double pitch = cfg.scenario.network.block_m + 2 * net.node(0).layout().box_half_size_m();
    for (int k = 0; k < net.size(); ++k) {
      report::ReplayNode n;
      n.row = k / net.cols();
      n.col = k % net.cols();
      n.x_m = n.col * pitch;
      n.y_m = -n.row * pitch;  // row 0 is the north edge
      n.roads = net.node(k).layout().roads();
      rep.nodes.push_back(n);
    }
    std::vector<std::unique_ptr<control::Controller>> controllers;
    std::vector<control::Controller*> borrowed;
    controllers.push_back(std::move(controller));
    for (int k = 1; k < net.size(); ++k)
      controllers.push_back(!o.run_dir.empty()
                                ? load_policy_controller(o.run_dir, cfg)
                                : control::make_rule_controller(o.controller, cfg.control));
    for (auto& c : controllers) borrowed.push_back(c.get());
    opt.on_step = [&](std::int64_t step) {
      rep.frames.push_back(take_frame(net, rep.nodes));
      budget.after_step(step);
    };
    control::run_network_episode(net, borrowed, cfg.control.human, opt);
    if (warned) *warned = budget.warned;
    return rep;
  }
  // The same world and seeding as `simulate --seed`, so its --trace shows the same episode.
  sim::World world(cfg.scenario, o.seed);
  opt.on_step = [&](std::int64_t step) {
    rep.frames.push_back(take_frame(world));
    budget.after_step(step);
  };
  control::run_episode(world, *controller, cfg.control.human, opt);
  if (warned) *warned = budget.warned;
  return rep;
}

}  // namespace

Replay record_replay(const ReplayOptions& o) { return record(o, nullptr); }

std::size_t write_replay(const ReplayOptions& o, const std::string& out_path) {
  bool warned = false;
  const std::string page = report::replay_html(record(o, &warned));
  const double bytes = static_cast<double>(page.size());
  const std::string what =
      "--steps " + std::to_string(o.steps) + ": the replay page is " + mb_text(bytes);
  if (bytes > o.max_page_mb * kBytesPerMb)
    throw InputError(what + ", above the " + mb_text(o.max_page_mb * kBytesPerMb) +
                     " limit; nothing written; lower --steps or raise --max-mb");
  if (!warned && bytes > kReplayWarnMb * kBytesPerMb)
    std::cerr << "sacrwb: warning: " << what << "; a browser takes long to open such a page\n";
  // As report::write_replay_page, without building the page a second time.
  std::ofstream out(out_path, std::ios::binary);
  if (out) out << page;
  if (!out) throw ConfigError("", "", "--out: cannot write " + out_path);
  return page.size();
}

}  // namespace sacrwb::experiment
