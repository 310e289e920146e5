// The built-in microscopic simulator (docs/simulator.md): one intersection, IDM car-following,
// hold-at-the-line and in-box yielding, Poisson demand with an insertion backlog, collisions
// between oriented footprints, and the metrics of the definitions table. One sub-step is a
// fixed list of named stages:
//   insert -> observe leaders -> controller actions -> integrate -> detect collisions ->
//   advance/remove -> record metrics.
// Each world owns its RNG, seeded from (seed, world index): the same seed gives a bit-identical
// run. The whole mutable state is one copyable struct, so snapshot/restore is a copy.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "sacrwb/core/rng.h"
#include "sacrwb/sim/backend.h"
#include "sacrwb/sim/demand.h"
#include "sacrwb/sim/idm.h"
#include "sacrwb/sim/kinematics.h"
#include "sacrwb/sim/progress.h"

namespace sacrwb::sim {

// A vehicle placed by hand (tests, scripted scenarios).
struct SpawnSpec {
  MovementId movement = 0;
  double d_m = -30.0;  // box coordinate of the front bumper
  double speed_mps = 0.0;
  bool controlled = true;
  double crossed_s = -1;  // for vehicles placed past the line: when they "crossed"
};

class World;

// What a network tells one of its intersections about the roads beyond it (sim/network.h); a
// standalone world has none.
class NodeLinks {
 public:
  // The lane a vehicle takes at the next intersection: its length and its last vehicle.
  struct Beyond {
    World* node = nullptr;  // the next intersection
    int index = -1;         // its last vehicle on that lane, -1: the lane is empty
    double rear_m = 0;      // that vehicle's rear, from the lane's start
    double speed_mps = 0;
    double lane_length_m = 0;
  };
  virtual ~NodeLinks() = default;
  // For a vehicle of `from` whose exit leads to a neighbour (Vehicle::next_lane >= 0).
  virtual Beyond beyond(const World& from, const Vehicle& v) const = 0;
};

class World final : public Backend {
 public:
  World(const ScenarioConfig& cfg, std::uint64_t seed, std::uint64_t world_index = 0);
  // Shares an already built layout and demand profile (many worlds of one scenario).
  World(const ScenarioConfig& cfg, std::shared_ptr<const Layout> layout,
        std::shared_ptr<const DemandProfile> demand, std::uint64_t seed,
        std::uint64_t world_index = 0);

  // TrafficView
  const Layout& layout() const override { return *layout_; }
  const ScenarioConfig& config() const override { return cfg_; }
  double time_s() const override { return s_.time_s; }
  const std::vector<Vehicle>& vehicle_records() const override { return s_.vehicles; }
  int index_of(VehicleId id) const override;
  IndexRange box_occupants(MovementId m) const override {
    const int* base = occupant_index_.data();
    return {base + occupant_start_[m], base + occupant_start_[m + 1]};
  }
  int lane_head(int approach_link) const override;
  double exit_space_m(int index) const override;
  bool merge_pending(int index) const override;

  // Backend
  void substep(CommandSource& source) override;
  CommandSink command_sink() override { return CommandSink(s_.vehicles); }
  const StepEvents& events() const override { return s_.events; }
  void clear_events() override { s_.events.clear(); }
  void begin_decision_interval() override;
  Metrics metrics() const override;
  std::int64_t steps() const override { return s_.substeps; }

  VehicleId spawn(const SpawnSpec& spec);
  // Places a vehicle as another backend's view shows it: its observed state and id kept, its
  // hidden draws (the tie-breaking coin, from which a human driver's traits follow) given.
  // Builds a model of an intersection from what its manager observes (control/lookahead.h).
  void adopt(const ObservedVehicle& observed, double tiebreak);
  std::shared_ptr<const Layout> shared_layout() const { return layout_; }
  const IdmParams& idm() const { return idm_.p; }
  const MetricsRecorder& recorder() const { return s_.metrics; }
  // Vehicles that arrived but wait upstream of the road for room to enter it.
  std::int64_t backlogged() const { return s_.backlogged; }

  // The mutable state, copied whole by snapshot/restore.
  struct Pending {
    double scheduled_s;
    MovementId movement;
  };
  // Members are grouped by how often a sub-step touches them, hot first (docs/performance.md).
  struct State {
    double time_s = 0;
    std::int64_t substeps = 0;
    std::vector<Vehicle> vehicles;
    std::vector<std::int32_t> index_of_id;             // id -> index in vehicles, -1 when gone
    std::vector<std::vector<VehicleId>> link_members;  // per link, front-most first
    std::uint64_t occupied_links = 0;                  // bit l set: link_members[l] not empty
    std::int64_t backlogged = 0;                       // vehicles in the backlog
    VehicleId next_id = 0;
    MetricsRecorder metrics;
    StepEvents events;
    // PET bookkeeping: last time a vehicle of movement a left its interval of zone(a, b).
    std::vector<double> last_clear_s;          // kNumMovements^2, -1 = never
    std::vector<VehicleId> last_clear_id;      // the vehicle that left then
    std::vector<std::deque<Pending>> backlog;  // per approach link, in arrival order
    Rng rng;
    DemandGenerator demand;
  };
  using Snapshot = State;
  Snapshot snapshot() const { return s_; }
  void restore(const Snapshot& snap);

  // Hash of the trajectory-relevant state (ids, positions, speeds, time), for determinism.
  std::uint64_t state_hash() const;

 private:
  friend class Network;
  // Network wiring: exits of the roads marked internal hand vehicles to a neighbour (their
  // front past the end of the weaving section) instead of leaving.
  void set_node_links(const NodeLinks* links, const std::array<bool, kNumApproaches>& internal);
  // Takes over a vehicle handed from a neighbour onto the approach lane of movement m, its
  // front at route position pos_m.
  void accept(const Vehicle& from, MovementId m, double pos_m);
  // Rear-end collisions with leaders on a neighbour's lane (after every node's integrate).
  // `defer`: the leaders' collision marks go to leader_marks_ for their own intersection to
  // set, so that intersections may check at once (network.threads).
  void detect_remote_collisions(bool defer = false);

  // Stages of one sub-step, in order.
  void stage_insert();
  void stage_observe();
  void stage_integrate();
  void stage_detect_collisions();
  void stage_advance();
  void stage_record();

  void rebuild_occupants();
  void find_leader(Vehicle& v, int rank_in_link);
  void find_yield_target(Vehicle& v);
  void add_to_link(int link, VehicleId id);
  void leave_link(int link, VehicleId id);
  void remove_vehicle(int index);
  void record_collision(int ia, int ib, bool in_box);
  void update_pet(Vehicle& v, double prev_d);
  void break_deadlocks();
  double link_offset(MovementId m, int link) const;

  // Read by every sub-step's stages; grouped, hot first (docs/performance.md).
  std::shared_ptr<const Layout> layout_;
  const NodeLinks* node_links_ = nullptr;  // network wiring (none for a standalone world)
  double dt_ = 0.1;
  bool training_ = false;
  bool in_box_yielding_ = true;
  double emergency_decel_mps2_ = 0;
  double deadlock_timeout_s_ = 0;
  ProgressParams progress_;
  IdmModel idm_;
  State s_;
  // Derived each sub-step (not part of the snapshot).
  double longest_yield_stop_s_ = 0;  // longest standstill of a yielding vehicle this sub-step
  WindowSums window_sums_;  // over the vehicles that stay this sub-step (advance -> record)
  // Box occupants (box_occupants) grouped by movement: those of m are occupant_index_[
  // occupant_start_[m] .. occupant_start_[m + 1]), in vehicle order.
  std::array<std::uint16_t, kNumMovements + 1> occupant_start_{};
  std::vector<int> occupant_index_;
  std::vector<int> occupant_scratch_;
  std::vector<double> prev_pos_;
  std::vector<char> collided_;
  std::vector<int> in_box_scratch_;
  std::vector<Obb> obb_scratch_;
  std::vector<int> removal_scratch_;
  std::vector<RemovalReason> reason_scratch_;
  // Network wiring (empty for a standalone world).
  struct RemoteLeader {
    int follower;
    World* node;
    int index;
  };
  // Per (exit road, next lane): vehicles bound there, and the exit lanes they drive in (bits).
  static constexpr int kMaxExitSlots = kNumApproaches * 3;  // layouts have at most 3 lanes
  std::array<std::int32_t, kMaxExitSlots> committed_{};
  std::array<std::uint8_t, kMaxExitSlots> merging_lanes_{};
  std::vector<RemoteLeader> remote_leaders_;  // this sub-step's leaders on a neighbour's lane
  struct LeaderMark {
    World* node;
    int index;
  };
  std::vector<LeaderMark> leader_marks_;        // of those, the ones hit (deferred check only)
  std::vector<Vehicle> outbound_;               // handed to a neighbour this sub-step
  std::vector<Vehicle> finished_;               // trips that left the network this sub-step
  std::vector<std::int32_t> dropped_trips_;     // trips of vehicles removed this sub-step
  std::array<bool, kNumMovements> transfer_{};  // the movement's exit leads to a neighbour
  std::array<int, kNumMovements> exit_slot_{};  // exit road x lanes: committed_ index base
  std::array<std::uint8_t, kNumMovements> exit_lane_bit_{};  // bit of the exit lane
  // Read less often: at insertion, by record_progress and controllers.
  std::vector<DemandGenerator::Arrival> arrivals_scratch_;
  ScenarioConfig cfg_;
  std::shared_ptr<const DemandProfile> demand_;
};

}  // namespace sacrwb::sim
