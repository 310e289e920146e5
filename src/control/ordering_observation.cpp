#include "sacrwb/control/ordering_observation.h"

#include <algorithm>
#include <limits>

namespace sacrwb::control {

OrderingObservation observe_ordering(const sim::TrafficView& view, const ZoneGuard& guard,
                                     const OrderingRules& rules,
                                     const std::vector<OrderCandidate>& candidates,
                                     double reach_m) {
  using O = OrderingObservation;
  O out;
  const std::vector<int> asking = guard.heads_in_order(view);
  const auto vehicles = view.vehicles();
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i) {
    const sim::ObservedVehicle& v = vehicles[i];
    if (v.left_box || (!v.crossed && v.d_m < -reach_m)) continue;
    out.ids.push_back(v.id);
    const sim::Route& route = view.layout().route(v.movement);
    float f[O::kNumFeatures];
    f[O::kControlled] = v.controlled ? 1.0f : 0.0f;
    f[O::kEntryX] = static_cast<float>(route.approach_dir.x);
    f[O::kEntryY] = static_cast<float>(route.approach_dir.y);
    f[O::kExitX] = static_cast<float>(route.exit_dir.x);
    f[O::kExitY] = static_cast<float>(route.exit_dir.y);
    f[O::kPosition] = static_cast<float>(v.d_m / O::kPositionScale_m);
    f[O::kSpeed] = static_cast<float>(v.speed_mps / O::kSpeedScale_mps);
    f[O::kStanding] =
        static_cast<float>(std::min(v.stopped_for_s / O::kTimeScale_s, O::kMaxStanding));
    f[O::kInBox] = v.in_box ? 1.0f : 0.0f;
    f[O::kGranted] = 0.0f;
    f[O::kGrantIn] = f[O::kGrantOut] = 0.0f;
    // When a grant's windows are: a slot seconds ahead holds its zones as surely as a vehicle
    // in them, and the rollouts see the difference.
    if (const auto g = guard.granted().find(v.id); g != guard.granted().end()) {
      f[O::kGranted] = 1.0f;
      double in_s = std::numeric_limits<double>::infinity(), out_s = view.time_s();
      for (const ZoneGuard::Window& w : g->second.windows) {
        in_s = std::min(in_s, w.t_in_s);
        out_s = std::max(out_s, w.t_out_s);
      }
      auto scaled = [](double s) {
        return static_cast<float>(std::min(std::max(0.0, s) / O::kTimeScale_s, O::kMaxStanding));
      };
      if (!g->second.windows.empty()) f[O::kGrantIn] = scaled(in_s - view.time_s());
      f[O::kGrantOut] = scaled(out_s - view.time_s());
    }
    f[O::kAsking] = std::find(asking.begin(), asking.end(), i) != asking.end() ? 1.0f : 0.0f;
    out.vehicles.insert(out.vehicles.end(), f, f + O::kNumFeatures);
  }
  out.candidates = static_cast<int>(candidates.size());
  out.flags.assign(candidates.size() * out.ids.size() * O::kNumFlags, 0.0f);
  out.rules.assign(candidates.size() * O::kNumRules, 0.0f);
  for (int c = 0; c < out.candidates; ++c) {
    const auto rule = static_cast<int>(candidates[c].rule);
    if (rule < O::kNumRules) out.rules[c * O::kNumRules + rule] = 1.0f;
    const ZoneGuard::Ordering order = rules.order(candidates[c], view, guard);
    for (int r = 0; r < out.rows(); ++r) {
      float* flag = &out.flags[(c * out.rows() + r) * O::kNumFlags];
      const sim::VehicleId id = out.ids[r];
      if (std::find(order.deferred.begin(), order.deferred.end(), id) != order.deferred.end())
        flag[O::kDeferred] = 1.0f;
      const auto first = std::find(order.first.begin(), order.first.end(), id);
      if (first != order.first.end())
        flag[O::kFirstRank] = 1.0f / static_cast<float>(1 + (first - order.first.begin()));
    }
  }
  return out;
}

}  // namespace sacrwb::control
