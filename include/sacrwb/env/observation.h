// The 98-float observation of paper section II-C (docs/training.md):
//   [d_inter / 30, v / v_max, U_S (8), U_Q (8), U_G (8 x 10)]
// over the 8 controlled directions in ego order: ego's movement, the other movement of ego's
// approach, then the other approaches clockwise from ego's, GS before GL.
//   U_S[i] = mean waiting time of direction i's vehicles in the control zone / T_max, <= 1
//   U_Q[i] = their number / Q_max (cars that fit in the zone at jam spacing), <= 1
//   U_G    = each direction's path through the box in 10 equal blocks; an occupied block holds
//            the occupant's v / v_max, at least the occupancy floor (0.05)
#pragma once

#include <array>
#include <vector>

#include "sacrwb/env/config.h"
#include "sacrwb/sim/backend.h"

namespace sacrwb::env {

inline constexpr int kDirections = sim::kNumControlledMovements;
inline constexpr int kBlocks = 10;
inline constexpr int kBaseObsDim = 2 + kDirections + kDirections + kDirections * kBlocks;  // 98

// What the observation and the reward need to know about the intersection at one instant.
struct TrafficSummary {
  std::array<double, kDirections> mean_wait_s{};
  std::array<int, kDirections> in_zone{};
  std::array<std::array<float, kBlocks>, kDirections> blocks{};
  // A vehicle of the movement is inside the box short of conflict_progress of its path.
  std::array<bool, kDirections> active_in_box{};
};

class ObservationBuilder {
 public:
  ObservationBuilder(const ObsConfig& obs, const RewardConfig& reward,
                     const sim::ScenarioConfig& scenario, const sim::Layout& layout);

  int dim() const { return kBaseObsDim + (cfg_.movement_onehot ? 2 : 0); }
  double queue_capacity() const { return q_max_; }

  TrafficSummary summarize(const sim::TrafficView& view) const;
  void write(const TrafficSummary& s, const sim::ObservedVehicle& ego, float* out) const;

  // Directions (controlled movement ids) in the observation order for an ego movement.
  static std::array<sim::MovementId, kDirections> direction_order(sim::MovementId ego);

 private:
  ObsConfig cfg_;
  double conflict_progress_;
  double control_distance_m_, v_max_mps_, q_max_;
  const sim::Layout* layout_;
};

}  // namespace sacrwb::env
