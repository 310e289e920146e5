// Vehicle state shared by every backend (its observable part and the backend's bookkeeping),
// the command a controller gives a vehicle, and the per-step event arrays a backend emits
// (docs/simulator.md). Ids are stable integers.
// Units: m, s, m/s, m/s^2.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "sacrwb/sim/layout.h"

namespace sacrwb::sim {

using VehicleId = std::int32_t;
inline constexpr VehicleId kNoVehicle = -1;

// What a controller asks of a vehicle in the control zone. The backend keeps the last command
// until it is replaced, so a learned controller's action is held for its decision interval.
struct Command {
  enum class Kind : std::uint8_t {
    kFree,   // drive on: IDM car-following only
    kHold,   // hold at the line: IDM toward a standing obstacle at the stop line, capped at b
    kAccel,  // apply acc_mps2, never more than IDM allows behind the same-lane leader
  };
  Kind kind = Kind::kFree;
  // The vehicle holds a reservation of its conflict zones (an intersection manager's grant):
  // it drives through without in-box yielding, since the manager keeps foes out.
  bool reserved = false;
  double acc_mps2 = 0.0;

  static Command free() { return {Kind::kFree, false, 0.0}; }
  static Command hold() { return {Kind::kHold, false, 0.0}; }
  static Command accel(double a) { return {Kind::kAccel, false, a}; }
  static Command reserved_pass() { return {Kind::kFree, true, 0.0}; }
};

// What a roadside unit could know about a vehicle: where it is and how it moves, its size, the
// timestamps of its progress through the intersection, whether the controller drives it, and
// the command it was last given. This is the part a TrafficView hands to controllers.
//
// Fields are ordered by how often the simulator's stages touch them, so that a vehicle's hot
// state fills as few cache lines as possible (docs/performance.md): the first 64 bytes are read
// by every stage, the next by most.
struct ObservedVehicle {
  VehicleId id = kNoVehicle;
  MovementId movement = 0;
  int link = 0;            // link holding the front bumper
  bool controlled = true;  // driven by the controller (false: behaves as 'human')
  bool crossed = false;
  bool in_box = false;
  bool left_box = false;
  double link_start_m = 0;  // route position where that link begins
  double pos_m = 0;         // route position of the front bumper
  double d_m = 0;           // box coordinate of the front bumper (< 0 before the stop line)
  double speed_mps = 0;
  double acc_mps2 = 0;  // applied during the last sub-step
  double length_m = 5;

  double stopped_for_s = 0;    // length of the current standstill
  double waiting_s = 0;        // time below 0.1 m/s before crossing
  double zone_entered_s = -1;  // entered the control zone
  double line_reached_s = -1;  // head of its lane and within at_line_m of the line
  Command command;
  double width_m = 2;
  double stopped_at_line_s = -1;  // ... and stopped there
  double inserted_s = 0;
  double crossed_s = -1;  // front bumper passed the stop line

  bool in_control_zone(double control_distance_m) const {
    return !crossed && d_m >= -control_distance_m;
  }
};

// A vehicle's trip through a network of intersections (sim/network.h), carried from one
// intersection to the next; unused by a single world.
struct Trip {
  std::int32_t next_lane = -1;  // lane it takes on the next intersection's approach, -1: none
  std::int32_t next_node = -1, next_link = -1;  // that intersection and its link id there
  std::int32_t slot = -1;                       // route slot in the network, -1: none
  std::int32_t hop = 0;                         // index of this intersection on the route
  std::int32_t stops = 0;                       // standstills at the intersections already left
  double scheduled_s = 0;                       // scheduled arrival at the network's boundary
  double free_flow_s = 0;                       // free-flow time of the intersections already left
  double waiting_s = 0;                         // waiting before the stop lines already crossed
};

// A backend's whole record of a vehicle: the observable part and the backend's own
// bookkeeping, which a TrafficView does not hand to controllers (see sim/backend.h).
// Aligned to a cache line, so that each record starts one (docs/performance.md).
struct alignas(64) Vehicle : ObservedVehicle {
  double acc_integral = 0;  // integral of applied acceleration since the last decision
  // Leader found in the observe stage: bumper-to-bumper gap and speed.
  double gap_m = std::numeric_limits<double>::infinity();
  double leader_speed_mps = 0;
  double yield_gap_m = 0;
  VehicleId leader = kNoVehicle;
  VehicleId yield_to = kNoVehicle;
  std::int32_t stops = 0;     // standstills begun (below 0.1 m/s) at this intersection
  bool yielding = false;      // braking for a foe in a conflict zone ahead (this sub-step)
  bool ignore_yield = false;  // released by the deadlock breaker
  // The leader drives in another lane of the road, merging into this vehicle's next lane
  // (a network's weaving section): followed, but not a rear-end collision candidate.
  bool leader_beside = false;

  double scheduled_s = 0;  // scheduled arrival of the demand (delay counts from here)
  double tiebreak = 0;     // uniform [0, 1), drawn at insertion: seeded tie-breaks
  Trip trip;               // its trip through a network (none in a single world)
};
static_assert(sizeof(Vehicle) == 256, "a vehicle record is four cache lines");

struct VehicleEvent {
  double time_s;
  VehicleId id;
  MovementId movement;
};

struct CollisionEvent {
  double time_s;
  VehicleId a, b;
  MovementId movement_a, movement_b;
  Vec2 where;
  bool in_box;
};

// A vehicle entering a conflict zone: its post-encroachment time against the vehicle of the
// other movement that last left the zone's interval (0 while one is still in it).
struct PetEvent {
  double time_s;
  VehicleId id;     // the vehicle entering
  VehicleId other;  // the vehicle that left last (or is still inside)
  double pet_s;
};

enum class RemovalReason : std::uint8_t { kCollision, kStoppedInBox };

struct RemovalEvent {
  double time_s;
  VehicleId id;
  MovementId movement;
  RemovalReason reason;
  bool crossed;
  bool controlled;
  double acc_integral;  // applied acceleration integrated since the last decision step
};

// Everything that happened since the last clear (a backend clears on request, typically at
// every decision step, so one decision's events are read together).
struct StepEvents {
  std::vector<VehicleEvent> inserted, entered_zone, crossed, left_box, exited;
  std::vector<CollisionEvent> collisions;
  std::vector<RemovalEvent> removed;
  std::vector<PetEvent> pet;  // the built-in simulator only: the SUMO backend leaves it empty

  void clear() {
    inserted.clear();
    entered_zone.clear();
    crossed.clear();
    left_box.clear();
    exited.clear();
    collisions.clear();
    removed.clear();
    pet.clear();
  }
};

}  // namespace sacrwb::sim
