// One SUMO simulation in this process through libsumo (docs/sumo.md), behind an
// interface that does not expose libsumo's headers. libsumo holds one simulation per process:
// opening a second while one is open is an error. Available only when built with
// SACRWB_WITH_SUMO; otherwise every constructor throws a clear Error.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sacrwb::sumo {

struct SessionOptions {
  double step_length_s = 0.1;
  // SUMO's deadlock breakers. A vehicle that blocks the junction is ignored by its foes after
  // junction_blocker_s (the built-in in-box deadlock breaker, world.deadlock_timeout_s); one
  // stuck for time_to_teleport_s is teleported (counted as a deadlock break). Vehicles held at
  // the line by a controller or a red light are not stuck, so the teleport time is SUMO's
  // default, not the built-in timeout.
  double junction_blocker_s = 10.0;
  double time_to_teleport_s = 300.0;
  double waiting_memory_s = 1e6;  // --waiting-time-memory: the whole episode
  std::uint64_t seed = 1;
};

// SUMO's speed modes: 31 obeys everything (SUMO's default). 23 drops bit 3, "regard right of
// way at intersections" (foes still approaching), so our controllers decide who enters; the
// vehicle keeps SUMO's safe speed behind its leader and still yields to foes already inside
// the junction, like the built-in in-box yielding. 55 also sets bit 5, "disregard right of
// way within intersections": no yielding at all (world.in_box_yielding = false).
inline constexpr int kSpeedModeSumo = 31;
inline constexpr int kSpeedModeIgnoreRightOfWay = 23;
inline constexpr int kSpeedModeIgnoreJunction = 55;
// SUMO's lane-change modes: 1621 is its default; 1541 keeps the strategic changes (to the lanes
// of the route) and cooperation but drops changes for speed and for keeping right, so a
// vehicle stays in the lane it took for its next movement.
inline constexpr int kLaneChangeStrategicOnly = 1541;

struct SumoVehicle {
  std::string id, lane;
  double lane_pos_m = 0, speed_mps = 0, acc_mps2 = 0, x_m = 0, y_m = 0, angle_deg = 0;
  double waiting_s = 0;
};

struct SumoCollision {
  std::string collider, victim, lane;
};

class Session {
 public:
  Session(const std::string& net_file, const std::string& routes_file,
          const SessionOptions& options);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  static bool available();       // built with libsumo
  static std::string version();  // "SUMO v1_15_0+..." ("" without libsumo)

  void step();  // one step of step_length_s
  double time_s() const;

  // Queues a vehicle for insertion now on route `route` (see write_routes), lane index of the
  // first edge (0 = rightmost), speed "max" when depart_speed_mps < 0.
  void add(const std::string& id, const std::string& route, int depart_lane,
           double depart_speed_mps, double depart_pos_m = 0.0);
  // A route over `edges` (ids of consecutive edges), for vehicles added later.
  void add_route(const std::string& id, const std::vector<std::string>& edges);
  void set_speed_mode(const std::string& id, int mode);
  void set_lane_change_mode(const std::string& id, int mode);
  // The speed to take over the next step (SUMO's safe speed still applies with bit 0 of the
  // speed mode); a negative speed hands the vehicle back to its car-following model.
  void set_speed(const std::string& id, double speed_mps);

  void remove(const std::string& id);
  // Leader within `distance_m` ahead on the vehicle's route: (id, bumper gap); ("", inf) if
  // none.
  std::pair<std::string, double> leader(const std::string& id, double distance_m) const;

  std::vector<SumoVehicle> vehicles() const;
  // What happened during the last step.
  std::vector<SumoCollision> collisions() const;
  std::vector<std::string> arrived() const;
  std::vector<std::string> teleported() const;
  double lane_length(const std::string& lane_id) const;
};

}  // namespace sacrwb::sumo
