#include "sacrwb/sim/config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "sacrwb/core/error.h"

namespace sacrwb::sim {

BackendKind parse_backend(const std::string& name) {
  for (const auto& b : kBackendKinds)
    if (name == b.name) return b.value;
  throw ConfigError("", "", "--backend: '" + name + "' is not allowed; allowed: builtin, sumo");
}

void LayoutConfig::visit(config::Visitor& v) {
  v.choice("layout", layout, kLaneLayouts,
           "Lanes per approach: dedicated = one lane each for left, straight, right (paper "
           "section II); shared = one left+straight lane and a right-turn lane (section IV).");
  v.choice("conflict_set", conflict_set, kConflictSets,
           "Which movement pairs conflict: from footprint geometry, or the paper reference "
           "code's set (adds the 4 same-exit-road pairs).");
  v.real("approach_length_m", approach_length_m, 40.0, 5000.0,
         "Length of each approach road up to the stop line, m.");
  v.real("exit_length_m", exit_length_m, 10.0, 5000.0, "Length of each exit road, m.");
  v.real("control_distance_m", control_distance_m, 5.0, 500.0,
         "Control zone: the last metres before the stop line (paper: 30 m).");
  v.real("stop_line_setback_m", stop_line_setback_m, 0.0, 30.0,
         "Stop line set back from the edge of the crossing lanes, m.");
  v.real("lane_width_m", lane_width_m, 2.5, 6.0, "Lane width, m.");
  v.real("vehicle_length_m", vehicle_length_m, 2.0, 20.0, "Vehicle length, m.");
  v.real("vehicle_width_m", vehicle_width_m, 1.0, 3.5, "Vehicle width, m.");
}

void LayoutConfig::validate() const {
  if (control_distance_m >= approach_length_m)
    throw ConfigError("", "layout.control_distance_m",
                      "must be shorter than layout.approach_length_m");
  if (vehicle_width_m >= lane_width_m)
    throw ConfigError("", "layout.vehicle_width_m", "must be narrower than layout.lane_width_m");
}

void IdmConfig::visit(config::Visitor& v) {
  v.real("a_max_mps2", a_max_mps2, 0.1, 10.0, "IDM maximum acceleration, m/s^2 (paper: 3).");
  v.real("time_headway_s", time_headway_s, 0.1, 5.0, "IDM time headway T, s (paper: 1.5).");
  v.real("b_comfort_mps2", b_comfort_mps2, 0.5, 10.0,
         "IDM comfortable deceleration b, m/s^2 (paper: 5); also caps hold-at-the-line braking.");
  v.real("s0_m", s0_m, 0.5, 30.0,
         "IDM jam distance s0, m (paper: 10, so a queued car takes 15 m; 2 is realistic).");
  v.real("emergency_decel_mps2", emergency_decel_mps2, 1.0, 15.0, "Physical braking limit, m/s^2.");
}

void IdmConfig::validate() const {
  if (emergency_decel_mps2 < b_comfort_mps2)
    throw ConfigError("", "idm.emergency_decel_mps2", "must be at least idm.b_comfort_mps2");
}

void DemandConfig::visit(config::Visitor& v) {
  v.file("profile", profile, kDemandPresets,
         "Arrivals: low (75), medium (150), high (300 veh/h per controlled movement), ramp "
         "(low to high), none, or the path of a flow CSV (time_s column plus one veh/h column "
         "per movement such as S_GS, W_GL).");
  v.real("ramp_duration_s", ramp_duration_s, 1.0, 1e7,
         "For the ramp profile: seconds to rise from low to high.");
  v.real("right_turn_vph", right_turn_vph, 0.0, 3600.0,
         "Flow of each (uncontrolled) right turn, veh/h.");
  v.real("scale", scale, 0.0, 100.0, "Multiplies every flow.");
}

void WorldConfig::visit(config::Visitor& v) {
  v.real("dt_s", dt_s, 0.01, 1.0, "Physics sub-step, s.");
  v.real("decision_interval_s", decision_interval_s, 0.01, 10.0,
         "Time between learned decisions, s; a multiple of dt_s (paper: 1 s).");
  v.real("v_max_mps", v_max_mps, 1.0, 40.0, "Speed limit and IDM desired speed, m/s (paper: 10).");
  v.real("at_line_m", at_line_m, 0.1, 5.0,
         "A lane's head vehicle this close to the stop line is at the line, m.");
  v.flag("in_box_yielding", in_box_yielding,
         "Inside the box, brake for a foe that occupies a conflict zone ahead (SUMO-like).");
  v.real("deadlock_timeout_s", deadlock_timeout_s, 1.0, 600.0,
         "Vehicles stopped in the box waiting on each other this long: the first to enter "
         "stops yielding (counted).");
  v.real("rv_rate", rv_rate, 0.0, 1.0,
         "Fraction of vehicles driven by the controller; the rest behave as 'human'.");
  v.choice("mode", mode, kWorldModes,
           "training: a stop (< 0.1 m/s) inside the box counts as a collision and removes the "
           "vehicle (paper section IV).");
  v.real("warmup_s", warmup_s, 0.0, 1e7, "Metrics ignore the first seconds of an episode.");
}

int WorldConfig::substeps_per_decision() const {
  return static_cast<int>(std::lround(decision_interval_s / dt_s));
}

void check_warmup(const WorldConfig& world, std::int64_t decision_steps,
                  const std::string& warmup_key, const std::string& steps_key) {
  const double episode_s = static_cast<double>(decision_steps) * world.decision_interval_s;
  if (world.warmup_s < episode_s) return;
  std::ostringstream msg;
  msg << world.warmup_s << " s is not shorter than the episode (" << steps_key << " "
      << decision_steps << " x world.decision_interval_s " << world.decision_interval_s
      << " s = " << episode_s
      << " s): nothing would be measured and every metric would read 0; give a warm-up below "
      << episode_s << " s";
  throw ConfigError("", "", warmup_key + ": " + msg.str());
}

void WorldConfig::validate() const {
  const double n = decision_interval_s / dt_s;
  if (n < 1.0 - 1e-9 || std::fabs(n - std::round(n)) > 1e-6)
    throw ConfigError("", "world.decision_interval_s", "must be a whole multiple of world.dt_s");
}

void NetworkConfig::visit(config::Visitor& v) {
  v.integer("rows", rows, 1, kMaxGridSide, "Rows of intersections in the grid (1 x 1: one).");
  v.integer("cols", cols, 1, kMaxGridSide,
            "Columns of intersections in the grid (1 x N: a corridor).");
  v.real("block_m", block_m, 60.0, 5000.0,
         "Road length between neighbouring intersections, from one box edge to the next stop "
         "line, m.");
  v.file("turning", turning, {},
         "Turning ratios per intersection: empty = the demand's movement shares everywhere, or "
         "the path of a CSV with columns row,col,straight,left,right.");
  v.integer("threads", threads, 1, kMaxNetworkThreads,
            "Threads that step a grid's intersections in the built-in simulator (SUMO steps its "
            "own); any value gives the same results, bit for bit.");
}

void NetworkConfig::validate(const LayoutConfig& layout) const {
  // Checked on every grid size: a 1 x 1 network never reads the file, so a typo would pass.
  if (!turning.empty()) {
    const std::string expected = "expected a CSV with columns row,col,straight,left,right";
    std::error_code ec;
    const auto type = std::filesystem::status(turning, ec).type();
    if (type == std::filesystem::file_type::directory)
      throw ConfigError("", "network.turning", "'" + turning + "' is a directory; " + expected);
    if (type == std::filesystem::file_type::not_found || ec)
      throw ConfigError(
          "", "network.turning",
          "no such file '" + turning + "'; " + expected + " (or empty: the demand's shares)");
  }
  const double need_m = kWeaveLength_m + layout.control_distance_m + layout.vehicle_length_m;
  if (nodes() > 1 && block_m < need_m)
    throw ConfigError("", "network.block_m",
                      "must hold the weaving section (" + std::to_string(kWeaveLength_m) +
                          " m), the control zone and one vehicle: at least " +
                          std::to_string(need_m) + " m, got " + std::to_string(block_m));
}

void ScenarioConfig::visit(config::Visitor& v) {
  v.section("layout", layout, "Intersection geometry and vehicle size.");
  v.section("idm", idm, "Car-following (Intelligent Driver Model, paper Table I).");
  v.section("demand", demand, "Traffic demand.");
  v.section("world", world, "Simulation stepping and rules.");
  v.section("network", network, "Grids and corridors of intersections.");
}

void ScenarioConfig::validate() const {
  config::check_ranges([this](config::Visitor& v) { const_cast<ScenarioConfig*>(this)->visit(v); });
  layout.validate();
  idm.validate();
  world.validate();
  network.validate(layout);
}

bool is_demand_preset(const std::string& name) {
  return std::find(kDemandPresets.begin(), kDemandPresets.end(), name) != kDemandPresets.end();
}

std::string demand_preset_list() {
  std::string out;
  for (const std::string& p : kDemandPresets) out += (out.empty() ? "" : ", ") + p;
  return out;
}

}  // namespace sacrwb::sim
