// What a learned ordering policy sees at one decision of the lookahead manager
// (control/lookahead.h, docs/ordering.md): every vehicle within reach of its stop line as an
// unordered set of feature rows, and each candidate order as flags on those rows. Movements are
// encoded by their entry and exit headings, not by movement id, so that one policy reads every
// approach (and every intersection of a grid) the same way. Only what the manager observes is
// read: the view's positions, speeds, movements and driver types, and the layer's own grants.
#pragma once

#include <array>
#include <vector>

#include "sacrwb/control/ordering.h"
#include "sacrwb/control/zone_guard.h"

namespace sacrwb::control {

struct OrderingObservation {
  // Per vehicle, in this order.
  enum Feature : int {
    kControlled,  // 1 automated, 0 human driver
    kEntryX,      // unit heading on its approach (x east, y north)
    kEntryY,      //
    kExitX,       // unit heading on its exit road
    kExitY,       //
    kPosition,    // box coordinate of the front bumper / kPositionScale_m (< 0 before the line)
    kSpeed,       // speed / kSpeedScale_mps
    kStanding,    // current standstill / kTimeScale_s, at most kMaxStanding
    kInBox,       // 1 between its stop line and leaving the box
    kGranted,     // 1 holding a reservation of the layer
    kAsking,      // 1 an ungranted controlled lane head: a vehicle an order can move
    kGrantIn,     // granted: time until its reservation's first zone entry / kTimeScale_s
    kGrantOut,    // granted: time until its last zone exit / kTimeScale_s (both <= kMaxStanding)
    kNumFeatures,
  };
  // Per vehicle and candidate.
  enum Flag : int {
    kDeferred,   // 1 made to wait by the candidate
    kFirstRank,  // 1 / (1 + rank) in the candidate's ask-first list, 0 when not in it
    kNumFlags,
  };
  // Candidate rules, one-hot: today, earliest, queue, group, platoon, gap, later.
  static constexpr int kNumRules = 7;
  static constexpr double kPositionScale_m = 30.0;
  static constexpr double kSpeedScale_mps = 15.0;
  static constexpr double kTimeScale_s = 30.0;
  static constexpr double kMaxStanding = 4.0;

  std::vector<sim::VehicleId> ids;  // the rows' vehicles, in view order
  std::vector<float> vehicles;      // ids.size() x kNumFeatures, row-major
  int candidates = 0;
  std::vector<float> flags;  // candidates x ids.size() x kNumFlags
  std::vector<float> rules;  // candidates x kNumRules

  int rows() const { return static_cast<int>(ids.size()); }
  float feature(int row, Feature f) const { return vehicles[row * kNumFeatures + f]; }
  float flag(int candidate, int row, Flag f) const {
    return flags[(candidate * rows() + row) * kNumFlags + f];
  }
};

// The observation of `view` for `candidates` (OrderingRules::candidates): the vehicles that have
// not left the box and are in it or within reach_m before their line.
OrderingObservation observe_ordering(const sim::TrafficView& view, const ZoneGuard& guard,
                                     const OrderingRules& rules,
                                     const std::vector<OrderCandidate>& candidates, double reach_m);

}  // namespace sacrwb::control
