// Four-way intersection layout (docs/simulator.md): approaches, lanes, movements, paths
// through the box and the conflict zones between them, all computed once from geometry.
// Right-hand traffic; x east, y north, origin at the centre of the box; metres.
//
// Positions along a movement's route are "route positions" of the front bumper, from the
// upstream end of the approach (0) to the end of the exit road. "Box coordinates" d are route
// positions minus the stop line's: d < 0 before the line, 0..box_length_m across the box.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/sim/config.h"
#include "sacrwb/sim/geometry.h"

namespace sacrwb::sim {

// Compass order, clockwise: the next index is the next approach clockwise.
enum class Approach : std::uint8_t { kNorth = 0, kEast = 1, kSouth = 2, kWest = 3 };
enum class Turn : std::uint8_t { kStraight = 0, kLeft = 1, kRight = 2 };

inline constexpr int kNumApproaches = 4;
// The 8 controlled movements (GS, GL of each approach) come first, the 4 right turns after.
inline constexpr int kNumControlledMovements = 8;
inline constexpr int kNumMovements = 12;

using MovementId = int;

// Lengths of the four approach roads and the four exit roads, by compass index: a network's
// inner roads are shorter than its boundary ones (sim/network.h).
struct RoadLengths {
  std::array<double, kNumApproaches> approach_m{}, exit_m{};
  // The config's lengths on every road: the single intersection.
  static RoadLengths uniform(const LayoutConfig& cfg);
};

struct Movement {
  Approach approach;
  Turn turn;
};

constexpr MovementId movement_id(Approach a, Turn t) {
  return t == Turn::kRight ? 8 + static_cast<int>(a)
                           : 2 * static_cast<int>(a) + (t == Turn::kLeft ? 1 : 0);
}
Movement movement_of(MovementId m);
// "S-GS", "W-GL", "E-GR".
std::string movement_name(MovementId m);
// Accepts "S-GS" or "S_GS" (case-insensitive); returns -1 when unknown.
MovementId parse_movement(const std::string& name);
char approach_letter(Approach a);

enum class LinkKind : std::uint8_t { kApproach, kBox, kExit };

struct Link {
  LinkKind kind;
  Approach road;  // approach road (approach links), the movement's approach (box), exit road
  int lane;       // lane index from the centre line outwards (approach/exit links)
  double length_m;
};

struct Route {
  int approach_link, box_link, exit_link;
  double box_entry_m;    // route position of the stop line
  double box_length_m;   // path length through the box
  double exit_start_m;   // route position where the exit road begins
  double end_m;          // route position of the end of the exit road
  Vec2 approach_dir;     // unit heading on the approach
  Vec2 stop_line_point;  // lane centre at the stop line
  Vec2 exit_dir;
  Polyline path;  // through the box
};

// A conflict zone between a movement and a foe movement, as intervals of front-bumper box
// coordinates on each side: while both fronts are inside their intervals the footprints may
// overlap; outside either, they cannot.
struct ConflictZone {
  MovementId other;
  double begin_m, end_m;              // own interval
  double other_begin_m, other_end_m;  // foe's interval
};

class Layout {
 public:
  explicit Layout(const LayoutConfig& cfg);
  // The same intersection with other road lengths, its conflict zones reused (building them
  // is the expensive part).
  Layout with_roads(const RoadLengths& roads) const;

  const LayoutConfig& config() const { return cfg_; }
  bool shared_lanes() const { return shared_; }
  int lanes_per_road() const { return lanes_per_road_; }
  double box_half_size_m() const { return half_; }
  double vehicle_length_m() const { return cfg_.vehicle_length_m; }

  const Route& route(MovementId m) const { return routes_[m]; }
  const Link& link(int id) const { return links_[id]; }
  int num_links() const { return static_cast<int>(links_.size()); }
  const RoadLengths& roads() const { return roads_; }
  // Link ids of a road's lanes (lane counted from the centre line outwards).
  int approach_link(Approach road, int lane) const {
    return static_cast<int>(road) * lanes_per_road_ + lane;
  }
  int exit_link(Approach road, int lane) const {
    return exit0_ + static_cast<int>(road) * lanes_per_road_ + lane;
  }
  // Approach links that carry controlled movements (8 dedicated, 4 shared): queues count here.
  const std::vector<int>& controlled_approach_links() const { return controlled_links_; }

  // Front-bumper pose at a route position (extrapolated straight beyond either end).
  Pose pose(MovementId m, double route_pos_m) const;
  // Footprint of a vehicle whose front bumper is at route_pos_m.
  Obb footprint(MovementId m, double route_pos_m, double length_m, double width_m) const;

  // Conflict zones of m with every conflicting foe movement (per the conflict set).
  const std::vector<ConflictZone>& zones(MovementId m) const { return zones_[m]; }
  const ConflictZone* zone(MovementId m, MovementId other) const;
  bool conflicts(MovementId a, MovementId b) const { return zone(a, b) != nullptr; }
  // Movements that start in the same approach lane (shared layout): car-following, not a
  // conflict. Until its front passes sibling_end_m(a, b), a's footprint can touch b's path.
  bool siblings(MovementId a, MovementId b) const;
  double sibling_end_m(MovementId a, MovementId b) const { return sibling_end_[a][b]; }

  // Movement pairs (a < b, controlled movements only) that do not conflict.
  std::vector<std::pair<MovementId, MovementId>> conflict_free_controlled_pairs() const;

 private:
  void build_routes();
  void build_zones();

  LayoutConfig cfg_;
  RoadLengths roads_;
  int exit0_ = 0;  // id of the first exit link
  bool shared_ = false;
  int lanes_per_road_ = 3;
  double half_ = 0;
  std::vector<Link> links_;
  std::array<Route, kNumMovements> routes_;
  std::array<std::vector<ConflictZone>, kNumMovements> zones_;
  std::array<std::array<double, kNumMovements>, kNumMovements> sibling_end_{};
  std::vector<int> controlled_links_;
};

}  // namespace sacrwb::sim
