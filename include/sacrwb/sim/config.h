// Configuration of the built-in simulator (docs/simulator.md): layout, vehicles, IDM (paper
// Table I) and demand. Plain structs with defaults; visit() lists every key for TOML loading,
// --set overrides and the resolved-config file; validate() checks cross-key constraints.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/core/config.h"

namespace sacrwb::sim {

// Lanes per approach: one each for left, straight and right (GL, GS, GR), or a shared
// left+straight lane and a right-turn lane (GL+GS, GR).
enum class LaneLayout : std::uint8_t { kDedicated, kShared };
inline constexpr config::EnumNames<LaneLayout, 2> kLaneLayouts{
    {{LaneLayout::kDedicated, "dedicated"}, {LaneLayout::kShared, "shared"}}};
inline const char* to_string(LaneLayout l) { return config::name_of(l, kLaneLayouts); }

// Which movement pairs conflict: from footprint geometry, or the paper reference code's set.
enum class ConflictSet : std::uint8_t { kGeometry, kPaper };
inline constexpr config::EnumNames<ConflictSet, 2> kConflictSets{
    {{ConflictSet::kGeometry, "geometry"}, {ConflictSet::kPaper, "paper"}}};

// Test: the metrics of evaluation; training: a stop inside the box also counts as a collision.
enum class WorldMode : std::uint8_t { kTest, kTraining };
inline constexpr config::EnumNames<WorldMode, 2> kWorldModes{
    {{WorldMode::kTest, "test"}, {WorldMode::kTraining, "training"}}};

// The simulation behind a scenario: the built-in world or SUMO through libsumo.
enum class BackendKind : std::uint8_t { kBuiltin, kSumo };
inline constexpr config::EnumNames<BackendKind, 2> kBackendKinds{
    {{BackendKind::kBuiltin, "builtin"}, {BackendKind::kSumo, "sumo"}}};
inline const char* to_string(BackendKind b) { return config::name_of(b, kBackendKinds); }
// The `--backend` flag's value; throws ConfigError naming the flag and the allowed values.
BackendKind parse_backend(const std::string& name);

struct LayoutConfig {
  LaneLayout layout = LaneLayout::kDedicated;
  ConflictSet conflict_set = ConflictSet::kGeometry;
  double approach_length_m = 200.0;
  double exit_length_m = 100.0;
  double control_distance_m = 30.0;
  double stop_line_setback_m = 4.0;
  double lane_width_m = 3.5;
  double vehicle_length_m = 5.0;
  double vehicle_width_m = 2.0;

  void visit(config::Visitor& v);
  void validate() const;
};

// Intelligent Driver Model, paper Table I. s0 = 10 m is the paper's "desired jam distance".
struct IdmConfig {
  double a_max_mps2 = 3.0;
  double time_headway_s = 1.5;
  double b_comfort_mps2 = 5.0;
  double s0_m = 10.0;
  double emergency_decel_mps2 = 9.0;  // physical braking limit (SUMO's default emergencyDecel)

  void visit(config::Visitor& v);
  void validate() const;
};

// The profile names of DemandConfig::profile; anything else is the path of a flow CSV. The one
// list: the config key, --demand and help texts read it.
inline const std::vector<std::string> kDemandPresets = {"low", "medium", "high", "ramp", "none"};
bool is_demand_preset(const std::string& name);
// "low, medium, high, ramp, none": the presets as a help text or an error message lists them.
std::string demand_preset_list();

struct DemandConfig {
  // "low" (75), "medium" (150), "high" (300 veh/h per controlled movement), "ramp" (low to
  // high over ramp_duration_s), "none", or the path of a flow CSV.
  std::string profile = "medium";
  double ramp_duration_s = 1000.0;
  double right_turn_vph = 0.0;  // right turns are uncontrolled; the paper leaves them out
  double scale = 1.0;           // multiplies every flow

  void visit(config::Visitor& v);
};

struct WorldConfig {
  double dt_s = 0.1;                 // physics sub-step
  double decision_interval_s = 1.0;  // learned decisions (the paper's SUMO step)
  double v_max_mps = 10.0;           // paper
  double at_line_m = 1.0;            // within this of the line counts as "at the line"
  bool in_box_yielding = true;       // brake for a foe occupying a conflict zone ahead
  double deadlock_timeout_s = 10.0;  // in-box standstill that triggers the deadlock breaker
  double rv_rate = 1.0;              // fraction of vehicles the controller drives
  WorldMode mode = WorldMode::kTest;
  double warmup_s = 0.0;  // metrics ignore the first seconds

  void visit(config::Visitor& v);
  void validate() const;
  bool training() const { return mode == WorldMode::kTraining; }
  int substeps_per_decision() const;
};

// Throws ConfigError naming `warmup_key` (a flag or "world.warmup_s") when the warm-up leaves
// nothing of an episode of `decision_steps` (given by `steps_key`) to measure: every metric
// would be 0, which reads as a perfect controller.
void check_warmup(const WorldConfig& world, std::int64_t decision_steps,
                  const std::string& warmup_key, const std::string& steps_key);

// Largest grid side: 64 x 64 intersections.
inline constexpr std::int64_t kMaxGridSide = 64;
inline constexpr std::int64_t kMaxNetworkThreads = 64;
// The first metres of every road between two intersections, where each vehicle moves to the
// lane of its next movement (docs/simulator.md): the exit road of the upstream intersection.
inline constexpr double kWeaveLength_m = 25.0;

// A grid of intersections (sim/network.h, docs/simulator.md): rows x cols nodes of the layout
// above, block_m of road between neighbouring intersections. 1 x 1 is the single intersection.
struct NetworkConfig {
  std::int64_t rows = 1, cols = 1;
  double block_m = 200.0;  // from the box edge of one intersection to the next one's stop line
  // Turning ratios per intersection: empty = the demand's movement shares at every node, or
  // the path of a CSV (docs/adding-a-scenario.md).
  std::string turning;
  // Threads that step the grid's intersections (built-in simulator); every value gives the
  // same trajectories, bit for bit.
  std::int64_t threads = 1;

  void visit(config::Visitor& v);
  void validate(const LayoutConfig& layout) const;
  int nodes() const { return static_cast<int>(rows * cols); }
};

// Everything the built-in world needs.
struct ScenarioConfig {
  LayoutConfig layout;
  IdmConfig idm;
  DemandConfig demand;
  WorldConfig world;
  NetworkConfig network;

  void visit(config::Visitor& v);
  void validate() const;
};

}  // namespace sacrwb::sim
