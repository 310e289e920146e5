#include "sacrwb/experiment/replay.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/units.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
namespace {

// Quantisation of the embedded data: the page is a few hundred kB for 300 steps, and these
// steps are finer than anything visible at the canvas scale.
constexpr double kLengthStepsPerMetre = 100.0;   // cm
constexpr double kAngleStepsPerRadian = 1000.0;  // mrad
constexpr double kAccStepsPerMps2 = 100.0;       // cm/s^2
constexpr double kTimeStepsPerSecond = 100.0;    // cs
// Box paths are sampled every 0.1 m; one point in this many is enough to draw them.
constexpr std::size_t kPathPointStride = 10;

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
      bad_value("--controller", o.controller, "idm, human, fcfs, signal, aim");
  }
  if (!o.run_dir.empty() && !o.config_path.empty())
    throw ConfigError("", "",
                      "--config: not used with --run (the run's config.toml is; --set overrides "
                      "it)");
  if (o.steps < 1) bad_value("--steps", std::to_string(o.steps), "a positive integer");
  if (!o.layout.empty() && o.layout != "dedicated" && o.layout != "shared")
    bad_value("--layout", o.layout, "dedicated, shared");
  const bool preset = o.demand == "low" || o.demand == "medium" || o.demand == "high" ||
                      o.demand == "ramp" || o.demand == "none";
  if (!o.demand.empty() && !preset && o.demand.size() < 4)
    bad_value("--demand", o.demand, "low, medium, high, ramp, none or FILE.csv");
}

ReplayFrame take_frame(const sim::World& world) {
  const sim::Layout& layout = world.layout();
  const double control_m = world.config().layout.control_distance_m;
  const sim::Metrics m = world.metrics();
  ReplayFrame f;
  f.time_s = world.time_s();
  f.awt_s = m.awt_s;
  f.crossed = m.crossed;
  f.collisions = m.collisions;
  f.vehicles.reserve(world.vehicles().size());
  for (const sim::ObservedVehicle& v : world.vehicles()) {
    // The footprint is the trace's pose taken half a length back: the rectangle the
    // simulator itself tests for collisions, so curves in the box are drawn as simulated.
    const sim::Obb box = layout.footprint(v.movement, v.pos_m, v.length_m, v.width_m);
    ReplayVehicle r;
    r.id = v.id;
    r.movement = v.movement;
    r.x_m = box.c.x;
    r.y_m = box.c.y;
    r.heading_rad = std::atan2(box.u.y, box.u.x);
    r.length_m = v.length_m;
    r.width_m = v.width_m;
    r.speed_mps = v.speed_mps;
    r.acc_mps2 = v.acc_mps2;
    r.controlled = v.rl && v.in_control_zone(control_m);
    f.vehicles.push_back(r);
    // The queue definition of the world's AQL metric (stage_advance), counted over all lanes.
    if (!v.crossed && v.movement < sim::kNumControlledMovements &&
        v.speed_mps < units::kStoppedSpeed_mps)
      ++f.queued_veh;
  }
  return f;
}

long long quantise(double value, double steps_per_unit) {
  return std::llround(value * steps_per_unit);
}

// Integers in a JSON array, comma-separated.
class JsonInts {
 public:
  explicit JsonInts(std::ostringstream& out) : out_(out) {}
  JsonInts& operator<<(long long v) {
    if (!first_) out_ << ',';
    first_ = false;
    out_ << v;
    return *this;
  }

 private:
  std::ostringstream& out_;
  bool first_ = true;
};

// A JSON string; '<' is escaped too, so the data can never close its <script> element.
std::string json_string(const std::string& s) {
  std::ostringstream out;
  out << '"';
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      static const char* kHex = "0123456789abcdef";
      out << "\\u00" << kHex[c >> 4] << kHex[c & 15];
    } else {
      out << c;
    }
  }
  out << '"';
  return out.str();
}

void write_segment(std::ostringstream& out, sim::Vec2 a, sim::Vec2 b) {
  out << '[';
  JsonInts(out) << quantise(a.x, kLengthStepsPerMetre) << quantise(a.y, kLengthStepsPerMetre)
                << quantise(b.x, kLengthStepsPerMetre) << quantise(b.y, kLengthStepsPerMetre);
  out << ']';
}

// Lane centre lines (approach lanes from their upstream end to the stop line, exit lanes
// from the box to their end), stop lines, control zones and paths through the box.
void write_geometry(std::ostringstream& out, const sim::LayoutConfig& cfg) {
  const sim::Layout layout(cfg);
  std::set<int> approach_links, exit_links;
  std::ostringstream approaches, exits, stops, zones, paths;
  for (sim::MovementId m = 0; m < sim::kNumMovements; ++m) {
    const sim::Route& r = layout.route(m);
    const sim::Vec2 stop = r.stop_line_point;
    if (approach_links.insert(r.approach_link).second) {
      const char* sep = approach_links.size() > 1 ? "," : "";
      approaches << sep;
      write_segment(approaches, stop - r.approach_dir * r.box_entry_m, stop);
      zones << sep;
      write_segment(zones, stop - r.approach_dir * cfg.control_distance_m, stop);
      const sim::Vec2 across{-r.approach_dir.y * 0.5 * cfg.lane_width_m,
                             r.approach_dir.x * 0.5 * cfg.lane_width_m};
      stops << sep;
      write_segment(stops, stop - across, stop + across);
    }
    if (exit_links.insert(r.exit_link).second) {
      if (exit_links.size() > 1) exits << ',';
      write_segment(exits, r.path.end(), r.path.end() + r.exit_dir * cfg.exit_length_m);
    }
    if (m > 0) paths << ',';
    paths << '[';
    JsonInts path(paths);
    const auto& pts = r.path.points();
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (i % kPathPointStride == 0 || i + 1 == pts.size())
        path << quantise(pts[i].x, kLengthStepsPerMetre)
             << quantise(pts[i].y, kLengthStepsPerMetre);
    paths << ']';
  }
  out << "\"geometry\":{\"lane_width\":" << quantise(cfg.lane_width_m, kLengthStepsPerMetre)
      << ",\"box_half\":" << quantise(layout.box_half_size_m(), kLengthStepsPerMetre)
      << ",\"control\":" << quantise(cfg.control_distance_m, kLengthStepsPerMetre)
      << ",\"approach_lanes\":[" << approaches.str() << "],\"exit_lanes\":[" << exits.str()
      << "],\"stop_lines\":[" << stops.str() << "],\"control_zones\":[" << zones.str()
      << "],\"paths\":[" << paths.str() << "]}";
}

// Pastes the replay data into the page template.
std::string fill_template(std::string page, const std::string& key, const std::string& value) {
  const std::size_t at = page.find(key);
  return page.replace(at, key.size(), value);
}

// The player. Everything drawn is derived from the embedded data; after each frame the body
// carries data-time, data-drawn and data-errors so a headless browser can check the drawing.
constexpr const char* kPageTemplate = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>sacrwb replay</title>
<style>
html, body { margin: 0; background: #eeeee8; color: #222; font: 13px/1.35 sans-serif; }
#bar { display: flex; flex-wrap: wrap; align-items: center; gap: 4px 12px; padding: 6px 8px; }
#bar button { width: 5em; }
#slider { flex: 1 1 200px; }
#counters b { display: inline-block; min-width: 3.6em; font-weight: normal;
              font-variant-numeric: tabular-nums; }
#legend { display: flex; align-items: center; gap: 5px; }
#scale { width: 110px; height: 10px;
         background: linear-gradient(90deg, rgb(200,32,32), rgb(185,185,185), rgb(32,160,64)); }
#outline { width: 14px; height: 8px; border: 2px solid #000; background: rgb(185,185,185); }
#zone { width: 14px; height: 10px; background: rgba(255,190,0,0.55); }
#info { padding: 0 8px 4px; color: #555; }
canvas { display: block; margin: 0 auto; }
</style>
</head>
<body>
<script>
// Counted before anything else runs, so errors in the player itself are caught too.
document.body.dataset.errors = "0";
window.onerror = function () {
  document.body.dataset.errors = String(Number(document.body.dataset.errors) + 1);
  return false;
};
window.addEventListener("unhandledrejection", function () {
  document.body.dataset.errors = String(Number(document.body.dataset.errors) + 1);
});
</script>
<div id="bar">
  <button id="play" type="button">Play</button>
  <input id="slider" type="range" min="0" max="0" step="1" value="0" aria-label="time">
  <select id="speed" aria-label="playback speed">
    <option value="1">1x</option><option value="2">2x</option>
    <option value="5" selected>5x</option><option value="10">10x</option>
    <option value="20">20x</option>
  </select>
  <select id="zoom" aria-label="zoom">
    <option value="all" selected>whole network</option>
    <option value="100">100 m around the box</option>
    <option value="box">box and control zones</option>
  </select>
  <span id="counters">t <b id="c-time"></b> present <b id="c-present"></b>
    crossed <b id="c-crossed"></b> AWT <b id="c-awt"></b> queue <b id="c-queue"></b>
    collisions <b id="c-collisions"></b></span>
  <span id="legend">braking &le; -3 <span id="scale"></span> +3 m/s&sup2;
    <span id="outline"></span> controlled <span id="zone"></span> control zone</span>
</div>
<div id="info"></div>
<canvas id="view" width="600" height="600"></canvas>
<script type="application/json" id="replay-data">@DATA@</script>
<script>
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("replay-data").textContent);
  const G = D.geometry;
  const CM = 0.01, MRAD = 0.001, CS = 0.01;  // units of the embedded integers
  const FIELDS = 6;  // per vehicle in a frame: id, x, y, heading, acc, controlled
  const ACC_FULL_SCALE = 3;  // m/s^2: the colour scale saturates here
  const GREY = [185, 185, 185], RED = [200, 32, 32], GREEN = [32, 160, 64];
  const frames = D.frames;  // [t, awt, queued, crossed, collisions, vehicles]
  const times = frames.map(function (f) { return f[0] * CS; });
  const sizes = new Map();
  D.vehicles.forEach(function (v) { sizes.set(v[0], [v[2] * CM, v[3] * CM]); });
  const byId = [];  // per frame, lazily: vehicle id -> offset in its array
  function offsets(i) {
    if (!byId[i]) {
      const m = new Map(), a = frames[i][5];
      for (let k = 0; k < a.length; k += FIELDS) m.set(a[k], k);
      byId[i] = m;
    }
    return byId[i];
  }

  const canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  const slider = document.getElementById("slider"), playButton = document.getElementById("play");
  const speedSelect = document.getElementById("speed");
  const zoomSelect = document.getElementById("zoom");
  slider.max = String(frames.length - 1);
  document.getElementById("info").textContent = "controller " + D.controller + ", demand " +
      D.demand + ", layout " + D.layout + ", seed " + D.seed + ", " + frames.length +
      " decision steps; open with #t=SECONDS to start paused at a time";
  document.title = "sacrwb replay: " + D.controller + ", " + D.demand + ", seed " + D.seed;

  let extentAll = 0;
  G.approach_lanes.concat(G.exit_lanes).forEach(function (s) {
    s.forEach(function (c) { extentAll = Math.max(extentAll, Math.abs(c * CM)); });
  });
  extentAll += G.lane_width * CM;
  function extent() {
    const z = zoomSelect.value;
    if (z === "box") return G.box_half * CM + G.control * CM + 10;
    if (z === "100") return 100;
    return extentAll;
  }

  let t = times[0], playing = false, lastTs = null;

  function frameAt(time) {  // last frame at or before time (the first one before it)
    let lo = 0, hi = frames.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= time + 1e-9) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function accColour(a) {
    const k = Math.max(-1, Math.min(1, a / ACC_FULL_SCALE));
    const end = k < 0 ? RED : GREEN, w = Math.abs(k);
    const c = GREY.map(function (g, n) { return Math.round(g + (end[n] - g) * w); });
    return "rgb(" + c[0] + "," + c[1] + "," + c[2] + ")";
  }
  function strip(s, width) {  // a segment drawn as a band of the given width, metres
    ctx.lineWidth = width;
    ctx.beginPath();
    ctx.moveTo(s[0] * CM, s[1] * CM);
    ctx.lineTo(s[2] * CM, s[3] * CM);
    ctx.stroke();
  }
  function counter(id, text) { document.getElementById(id).textContent = text; }

  function draw() {
    const i = frameAt(t), j = Math.min(i + 1, frames.length - 1);
    const alpha = j > i ? Math.max(0, Math.min(1, (t - times[i]) / (times[j] - times[i]))) : 0;
    const w = canvas.width, h = canvas.height, half = extent(), scale = w / (2 * half);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#dfe6d6";
    ctx.fillRect(0, 0, w, h);
    // World coordinates from here on: metres, y up.
    ctx.setTransform(scale, 0, 0, -scale, w / 2, h / 2);
    const lane = G.lane_width * CM, px = 1 / scale;
    ctx.lineCap = "butt";
    ctx.strokeStyle = "#4a4a4a";
    G.approach_lanes.concat(G.exit_lanes).forEach(function (s) { strip(s, lane); });
    ctx.fillStyle = "#4a4a4a";
    const b = G.box_half * CM;
    ctx.fillRect(-b, -b, 2 * b, 2 * b);
    ctx.strokeStyle = "rgba(255,190,0,0.45)";
    G.control_zones.forEach(function (s) { strip(s, lane); });
    ctx.strokeStyle = "rgba(255,255,255,0.35)";  // lane edges
    G.approach_lanes.concat(G.exit_lanes).forEach(function (s) {
      const dx = s[2] - s[0], dy = s[3] - s[1], n = Math.hypot(dx, dy) || 1;
      const ox = -dy / n * G.lane_width / 2, oy = dx / n * G.lane_width / 2;
      [1, -1].forEach(function (side) {
        strip([s[0] + side * ox, s[1] + side * oy, s[2] + side * ox, s[3] + side * oy], px);
      });
    });
    ctx.strokeStyle = "#ffffff";
    G.stop_lines.forEach(function (s) { strip(s, Math.max(0.4, 2 * px)); });
    ctx.strokeStyle = "rgba(255,255,255,0.3)";
    ctx.lineWidth = px;
    ctx.setLineDash([1, 1]);
    G.paths.forEach(function (p) {
      ctx.beginPath();
      for (let k = 0; k + 1 < p.length; k += 2) {
        if (k === 0) ctx.moveTo(p[0] * CM, p[1] * CM); else ctx.lineTo(p[k] * CM, p[k + 1] * CM);
      }
      ctx.stroke();
    });
    ctx.setLineDash([]);

    // Vehicles: interpolated towards the next frame while playing, exact on a frame.
    const a = frames[i][5], next = frames[j][5], nextAt = alpha > 0 ? offsets(j) : null;
    let drawn = 0;
    for (let k = 0; k < a.length; k += FIELDS) {
      const id = a[k], size = sizes.get(id) || [5, 2];
      let x = a[k + 1] * CM, y = a[k + 2] * CM, heading = a[k + 3] * MRAD;
      const o = nextAt ? nextAt.get(id) : undefined;
      if (o !== undefined) {
        x += (next[o + 1] * CM - x) * alpha;
        y += (next[o + 2] * CM - y) * alpha;
        let dh = next[o + 3] * MRAD - heading;
        dh = Math.atan2(Math.sin(dh), Math.cos(dh));
        heading += dh * alpha;
      }
      if (Math.abs(x) > half + size[0] || Math.abs(y) > half + size[0]) continue;  // off view
      ctx.save();
      ctx.translate(x, y);
      ctx.rotate(heading);
      ctx.fillStyle = accColour(a[k + 4] * CM);
      ctx.fillRect(-size[0] / 2, -size[1] / 2, size[0], size[1]);
      ctx.fillStyle = "rgba(0,0,0,0.45)";  // windscreen: shows the direction of travel
      ctx.fillRect(size[0] / 2 - 0.12 * size[0], -size[1] / 2, 0.12 * size[0], size[1]);
      if (a[k + 5]) {
        ctx.strokeStyle = "#000000";
        ctx.lineWidth = Math.max(0.25, 1.5 * px);
        ctx.strokeRect(-size[0] / 2, -size[1] / 2, size[0], size[1]);
      }
      ctx.restore();
      ++drawn;
    }

    const f = frames[i];
    counter("c-time", t.toFixed(1) + " s");
    counter("c-present", String(a.length / FIELDS));
    counter("c-crossed", String(f[3]));
    counter("c-awt", (f[1] * CS).toFixed(1) + " s");
    counter("c-queue", String(f[2]));
    counter("c-collisions", String(f[4]));
    slider.value = String(i);
    playButton.textContent = playing ? "Pause" : "Play";
    document.body.dataset.time = String(Math.round(t * 100) / 100);
    document.body.dataset.frame = String(i);
    document.body.dataset.drawn = String(drawn);
  }

  function tick(ts) {
    if (!playing) return;
    if (lastTs !== null) t += (ts - lastTs) / 1000 * Number(speedSelect.value);
    lastTs = ts;
    if (t >= times[times.length - 1]) {
      t = times[times.length - 1];
      playing = false;
    }
    draw();
    if (playing) requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    if (t >= times[times.length - 1]) t = times[0];
    playing = true;
    lastTs = null;
    requestAnimationFrame(tick);
  }
  function pause() { playing = false; draw(); }
  function seek(time) {
    t = Math.max(times[0], Math.min(times[times.length - 1], time));
    draw();
  }
  function fromHash() {  // "#t=120": seek to 120 s and pause; "&zoom=box" or "&zoom=100"
    const z = /(?:^#|&)zoom=(all|100|box)(?:&|$)/.exec(location.hash);
    if (z) zoomSelect.value = z[1];
    const m = /(?:^#|&)t=([0-9]+(?:\.[0-9]*)?)/.exec(location.hash);
    if (!m) { if (z) draw(); return false; }
    playing = false;
    seek(Number(m[1]));
    return true;
  }
  function resize() {
    const top = canvas.getBoundingClientRect().top + window.scrollY;
    const css = Math.max(240, Math.min(window.innerWidth, window.innerHeight - top - 4));
    const dpr = window.devicePixelRatio || 1;
    canvas.style.width = canvas.style.height = css + "px";
    canvas.width = canvas.height = Math.round(css * dpr);
    draw();
  }

  playButton.addEventListener("click", function () { if (playing) pause(); else play(); });
  slider.addEventListener("input", function () { seek(times[Number(slider.value)]); });
  zoomSelect.addEventListener("change", draw);
  window.addEventListener("resize", resize);
  window.addEventListener("hashchange", fromHash);
  document.addEventListener("keydown", function (e) {
    if (e.target !== document.body) return;
    if (e.key === " ") { e.preventDefault(); if (playing) pause(); else play(); }
    const i = frameAt(t);
    if (e.key === "ArrowRight") { pause(); seek(times[Math.min(i + 1, frames.length - 1)]); }
    if (e.key === "ArrowLeft") { pause(); seek(times[Math.max(i - 1, 0)]); }
  });
  resize();
  if (!fromHash()) play();
})();
</script>
</body>
</html>
)HTML";

}  // namespace

Replay record_replay(const ReplayOptions& o) {
  validate(o);
  TrainConfig cfg;
  std::unique_ptr<control::Controller> controller;
  Replay rep;
  if (!o.run_dir.empty()) {
    const auto path = std::filesystem::path(o.run_dir) / "config.toml";
    if (!std::filesystem::exists(path))
      throw ConfigError("", "", "--run: " + o.run_dir + " is not a run directory (no config.toml)");
    cfg = load_train_config(path.string(), o.overrides);
    set_torch_threads(static_cast<int>(cfg.train.threads));
    controller = load_policy_controller(o.run_dir, cfg);
    // The evaluation protocol's mode: a stop in the box is not removed as in training.
    cfg.scenario.world.mode = "test";
    rep.controller = cfg.algorithm + ":" + o.run_dir;
  } else {
    cfg = load_train_config(o.config_path, o.overrides);
    controller = control::make_rule_controller(o.controller, cfg.control);
    rep.controller = o.controller;
  }
  if (!o.demand.empty()) cfg.scenario.demand.profile = o.demand;
  if (!o.layout.empty()) cfg.scenario.layout.layout = o.layout;
  cfg.scenario.validate();

  rep.demand = cfg.scenario.demand.profile;
  rep.layout = cfg.scenario.layout.layout;
  rep.seed = o.seed;
  rep.decision_interval_s = cfg.scenario.world.decision_interval_s;
  rep.layout_config = cfg.scenario.layout;
  rep.frames.reserve(static_cast<std::size_t>(o.steps));

  // The same world and seeding as `simulate --seed`, so its --trace shows the same episode.
  sim::World world(cfg.scenario, o.seed);
  control::EpisodeOptions opt;
  opt.decision_steps = o.steps;
  opt.on_step = [&](std::int64_t) { rep.frames.push_back(take_frame(world)); };
  control::run_episode(world, *controller, cfg.control.human, opt);
  return rep;
}

std::string replay_json(const Replay& rep) {
  std::ostringstream out;
  out << "{\"format\":\"sacrwb-replay-1\",\"controller\":" << json_string(rep.controller)
      << ",\"demand\":" << json_string(rep.demand) << ",\"layout\":" << json_string(rep.layout)
      << ",\"seed\":" << rep.seed
      << ",\"decision_interval\":" << quantise(rep.decision_interval_s, kTimeStepsPerSecond) << ',';
  write_geometry(out, rep.layout_config);

  // Sizes and movements once per vehicle, not once per frame.
  out << ",\"vehicles\":[";
  std::set<sim::VehicleId> seen;
  for (const ReplayFrame& f : rep.frames)
    for (const ReplayVehicle& v : f.vehicles) {
      if (!seen.insert(v.id).second) continue;
      if (seen.size() > 1) out << ',';
      out << '[';
      JsonInts(out) << v.id << v.movement << quantise(v.length_m, kLengthStepsPerMetre)
                    << quantise(v.width_m, kLengthStepsPerMetre);
      out << ']';
    }
  out << "],\"frames\":[";
  for (std::size_t i = 0; i < rep.frames.size(); ++i) {
    const ReplayFrame& f = rep.frames[i];
    if (i > 0) out << ',';
    out << '[';
    JsonInts(out) << quantise(f.time_s, kTimeStepsPerSecond)
                  << quantise(f.awt_s, kTimeStepsPerSecond) << f.queued_veh
                  << static_cast<long long>(f.crossed) << static_cast<long long>(f.collisions);
    out << ",[";
    JsonInts vehicles(out);
    for (const ReplayVehicle& v : f.vehicles)
      vehicles << v.id << quantise(v.x_m, kLengthStepsPerMetre)
               << quantise(v.y_m, kLengthStepsPerMetre)
               << quantise(v.heading_rad, kAngleStepsPerRadian)
               << quantise(v.acc_mps2, kAccStepsPerMps2) << (v.controlled ? 1 : 0);
    out << "]]";
  }
  out << "]}";
  return out.str();
}

std::string replay_html(const Replay& rep) {
  return fill_template(kPageTemplate, "@DATA@", replay_json(rep));
}

std::size_t write_replay(const ReplayOptions& options, const std::string& out_path) {
  const std::string page = replay_html(record_replay(options));
  std::ofstream out(out_path, std::ios::binary);
  if (out) out << page;
  if (!out) throw ConfigError("", "", "--out: cannot write " + out_path);
  return page.size();
}

}  // namespace sacrwb::experiment
