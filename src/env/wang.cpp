#include "sacrwb/env/wang.h"

#include <algorithm>

namespace sacrwb::env {

bool wang_conflict(const sim::Layout& layout, const TrafficSummary& s, sim::MovementId ego,
                   bool longest_waiting) {
  const int blocks = longest_waiting ? kWangBlocksLongest : kWangBlocks;
  for (const sim::ConflictZone& z : layout.zones(ego)) {
    if (z.other >= kDirections) continue;
    for (int b = 0; b < blocks; ++b)
      if (s.blocks[z.other][b] > 0.0f) return true;
  }
  return false;
}

std::vector<int> arbitrate(const sim::Layout& layout, std::vector<GoRequest> requests) {
  std::sort(requests.begin(), requests.end(), [](const GoRequest& a, const GoRequest& b) {
    if (a.wait_s != b.wait_s) return a.wait_s > b.wait_s;
    if (a.queue != b.queue) return a.queue > b.queue;
    return a.agent < b.agent;
  });
  std::vector<int> granted;
  std::vector<sim::MovementId> granted_movements;
  for (const GoRequest& r : requests) {
    bool clash = false;
    for (sim::MovementId m : granted_movements) clash |= layout.conflicts(r.movement, m);
    if (clash) continue;
    granted.push_back(r.agent);
    granted_movements.push_back(r.movement);
  }
  std::sort(granted.begin(), granted.end());
  return granted;
}

}  // namespace sacrwb::env
