// `sacrwb replay`: one episode recorded at every decision step and written as a self-contained
// HTML page (data and script inlined, no network) that animates it on a canvas to scale.
// Torch-free interface. Units: m, s, m/s, m/s^2, rad; x east, y north, origin at the box centre.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/sim/config.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::experiment {

struct ReplayOptions {
  std::string run_dir;                 // a trained run (config.toml + checkpoint.pt), or
  std::string controller;              // a registered rule controller (control/controller.h)
  std::string config_path;             // TOML config (with controller only: a run has its own)
  std::vector<std::string> overrides;  // section.key=value
  std::string demand;                  // empty: the config's
  std::string layout;                  // empty: the config's
  std::uint64_t seed = 1;
  std::int64_t steps = 300;  // decision steps
};

// A vehicle as drawn: the centre and heading of its footprint (the rectangle the simulator
// tests for collisions), its size and the acceleration applied during the last sub-step.
struct ReplayVehicle {
  sim::VehicleId id = sim::kNoVehicle;
  sim::MovementId movement = 0;
  double x_m = 0, y_m = 0, heading_rad = 0;
  double length_m = 0, width_m = 0;
  double speed_mps = 0, acc_mps2 = 0;
  bool controlled = false;  // driven by the controller and inside the control zone
};

// The world after one decision step, with the live counters shown on the page.
struct ReplayFrame {
  double time_s = 0;
  double awt_s = 0;          // mean waiting time of the vehicles crossed so far
  int queued_veh = 0;        // controlled-movement vehicles below 0.1 m/s, not yet crossed
  std::int64_t crossed = 0;  // vehicles past their stop line so far
  std::int64_t collisions = 0;
  std::vector<ReplayVehicle> vehicles;
};

struct Replay {
  std::string controller, demand, layout;
  std::uint64_t seed = 0;
  double decision_interval_s = 1.0;
  sim::LayoutConfig layout_config;  // the geometry to draw
  std::vector<ReplayFrame> frames;  // one per decision step, taken after it
};

// Runs the episode. Throws ConfigError for bad options (unknown controller, both or neither of
// run and controller, steps < 1, unknown layout or demand) and Error for an unreadable run.
Replay record_replay(const ReplayOptions& options);

// The compact JSON embedded in the page: lengths in cm, angles in mrad, accelerations in
// cm/s^2 and times in cs, all as integers (see docs/replay.md).
std::string replay_json(const Replay& replay);

// The whole page: styles, the JSON above and the player script inlined.
std::string replay_html(const Replay& replay);

// Records the episode and writes the page to out_path; returns its size in bytes. Throws
// ConfigError when out_path cannot be written.
std::size_t write_replay(const ReplayOptions& options, const std::string& out_path);

}  // namespace sacrwb::experiment
