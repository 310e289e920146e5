// The replay page of `sacrwb replay` (docs/replay.md): a recorded episode as one
// self-contained HTML page (data, styles and script inlined, no network) that animates it on a
// canvas to scale. The recording is experiment/replay.h; this is the page alone. Torch-free.
// Units: m, s, m/s, m/s^2, rad; x east, y north, origin at the box centre.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/sim/config.h"
#include "sacrwb/sim/layout.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::report {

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

// An intersection of a grid (sim/network.h): where it is in the grid and on the page, and the
// lengths of its roads (inner roads are network.block_m long and split after their first
// kWeaveLength_m between the two intersections).
struct ReplayNode {
  int row = 0, col = 0;
  double x_m = 0, y_m = 0;  // box centre
  sim::RoadLengths roads;
};

struct Replay {
  std::string controller, demand, layout;
  std::uint64_t seed = 0;
  double decision_interval_s = 1.0;
  sim::LayoutConfig layout_config;  // the geometry to draw
  // A grid's intersections, row-major; empty for one intersection (at the origin). Vehicle
  // ids and positions in the frames are then network-wide: id x intersections + intersection.
  std::vector<ReplayNode> nodes;
  std::vector<ReplayFrame> frames;  // one per decision step, taken after it
};

// The compact JSON embedded in the page: lengths in cm, angles in mrad, accelerations in
// cm/s^2 and times in cs, all as integers (see docs/replay.md).
std::string replay_json(const Replay& replay);

// The whole page: styles, the JSON above and the player script inlined (the page's files are
// src/report/assets/replay.{html,css,js}).
std::string replay_html(const Replay& replay);

// Writes replay_html to out_path; returns its size in bytes. Throws ConfigError when out_path
// cannot be written.
std::size_t write_replay_page(const Replay& replay, const std::string& out_path);

}  // namespace sacrwb::report
