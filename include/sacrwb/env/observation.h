// The 98-float observation of paper section II-C (docs/training.md):
//   [d_inter / 30, v / v_max, U_S (8), U_Q (8), U_G (8 x 10)]
// over the 8 controlled directions in ego order: ego's movement, the other movement of ego's
// approach, then the other approaches clockwise from ego's, GS before GL.
//   U_S[i] = mean waiting time of direction i's vehicles in the control zone / T_max, <= 1
//   U_Q[i] = their number / Q_max (cars that fit in the zone at jam spacing), <= 1
//   U_G    = each direction's path through the box in 10 equal blocks; an occupied block holds
//            the occupant's v / v_max, at least the occupancy floor (0.05)
// Options append: (GS, GL) of the ego movement (obs.movement_onehot), then the learned
// manager's features (obs.manager_features, docs/manager.md):
//   ego: [granted, progress through the box d / box length, lane head, time to its first
//         conflict zone at its speed / 10 s]
//   for each other direction in ego order (7 x 7): [conflicts with the ego, a foe is there,
//         its distance to the shared zone / 30 m, v / v_max, time to the zone / 10 s,
//         human-driven, granted] of the vehicle of that direction nearest to the zone it shares
//         with the ego, among those in the control zone or the box that have not cleared it;
//         all 0 for a direction that shares no zone with the ego.
// obs.foe_features (the risk predictor's extended input, risk.input = "extended") appends, for
// each other direction in ego order (7 x 11): [conflicts with the ego, the ego's distance to
// the zone they share / 150 m, its time to it / 10 s, then for the two vehicles of that
// direction nearest to the zone among those within 150 m of it that have not cleared it:
// present, distance / 150 m, v / v_max, time to the zone / 10 s]; all 0 for a direction that
// shares no zone with the ego. They reach beyond the control zone: a foe 100 m out reaches
// the box within the outcome of an entry decision.
// Times use the speed, at least 0.5 m/s; every feature is clipped to [0, 1].
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "sacrwb/env/config.h"
#include "sacrwb/sim/backend.h"

namespace sacrwb::env {

inline constexpr int kDirections = sim::kNumControlledMovements;
inline constexpr int kBlocks = 10;
inline constexpr int kBaseObsDim = 2 + kDirections + kDirections + kDirections * kBlocks;  // 98
inline constexpr int kManagerEgo = 4;
inline constexpr int kManagerPerDirection = 7;
inline constexpr int kManagerFeatures = kManagerEgo + (kDirections - 1) * kManagerPerDirection;
inline constexpr int kFoesPerDirection = 2;
inline constexpr int kFoeFeaturesPerDirection = 3 + 4 * kFoesPerDirection;
inline constexpr int kFoeFeatures = (kDirections - 1) * kFoeFeaturesPerDirection;
inline constexpr double kFoeRange_m = 150.0;         // foes this far from the shared zone are seen
inline constexpr double kManagerTimeNorm_s = 10.0;   // times to a zone are divided by this
inline constexpr double kManagerMinSpeed_mps = 0.5;  // times to a zone use at least this speed

// The observation's length for a config.
int obs_dim(const ObsConfig& obs);

// Whether the safety layer holds a reservation for a vehicle (null: none does).
using GrantLookup = std::function<bool(sim::VehicleId)>;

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

  int dim() const { return obs_dim(cfg_); }
  double queue_capacity() const { return q_max_; }

  TrafficSummary summarize(const sim::TrafficView& view) const;
  // The base observation (and the one-hot) of `ego`.
  void write(const TrafficSummary& s, const sim::ObservedVehicle& ego, float* out) const;
  // The whole observation of the vehicle at `index`, manager features included when on.
  void write(const TrafficSummary& s, const sim::TrafficView& view, int index,
             const GrantLookup& granted, float* out) const;
  // The kManagerFeatures floats of the vehicle at `index`.
  void write_manager(const sim::TrafficView& view, int index, const GrantLookup& granted,
                     float* out) const;
  // The kFoeFeatures floats of the vehicle at `index`.
  void write_foes(const sim::TrafficView& view, int index, float* out) const;

  // Directions (controlled movement ids) in the observation order for an ego movement.
  static std::array<sim::MovementId, kDirections> direction_order(sim::MovementId ego);

 private:
  ObsConfig cfg_;
  double conflict_progress_;
  double control_distance_m_, v_max_mps_, q_max_;
  const sim::Layout* layout_;
};

}  // namespace sacrwb::env
