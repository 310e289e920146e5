#include "sacrwb/env/reward.h"

#include <algorithm>

namespace sacrwb::env {

double waiting_rank(const std::array<double, kDirections>& waits, int dir) {
  // Rank 1 = shortest wait; equal waits share the mean of the ranks they span.
  int below = 0, equal = 0;
  for (int i = 0; i < kDirections; ++i) {
    if (waits[i] < waits[dir])
      ++below;
    else if (waits[i] == waits[dir])
      ++equal;
  }
  return below + (equal + 1) / 2.0;
}

bool conflict_flag(const sim::Layout& layout, const TrafficSummary& s, sim::MovementId ego) {
  for (const sim::ConflictZone& z : layout.zones(ego))
    if (z.other < kDirections && s.active_in_box[z.other]) return true;
  return false;
}

RewardParts reward_parts(const RewardConfig& c, double rank, bool conflict, double acc_mps2) {
  RewardParts r;
  const double u = acc_mps2 / c.acc_max_mps2;
  r.eff = (rank - 0.5 * (kDirections + 1)) * u;
  r.safe = conflict ? -u : u;
  return r;
}

double near_miss_reward(double pet_s) {
  return 1.0 - std::clamp(pet_s, 0.0, kNearMissReach_s) / kNearMissReach_s;
}

double lost_time_reward(double driven_m, double free_flow_m) {
  return std::clamp(driven_m / free_flow_m, 0.0, 1.0) - 1.0;
}

}  // namespace sacrwb::env
