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

WangDecision wang_decide(const sim::Layout& layout, const TrafficSummary& s,
                         const std::vector<sim::MovementId>& movements,
                         const std::vector<int>& choices, double acc_max_mps2) {
  const std::size_t n = movements.size();
  WangDecision d{std::vector<sim::Command>(n, sim::Command::hold()), std::vector<char>(n, 0),
                 std::vector<char>(n, 0)};
  double longest = 0;
  for (double w : s.mean_wait_s) longest = std::max(longest, w);
  std::vector<GoRequest> requests;
  for (std::size_t k = 0; k < n; ++k) {
    if (choices[k] != 1) continue;
    const sim::MovementId m = movements[k];
    const bool is_longest = longest > 0 && s.mean_wait_s[m] == longest;
    if (wang_conflict(layout, s, m, is_longest)) {
      d.rule_fired[k] = 1;
      continue;
    }
    requests.push_back({static_cast<int>(k), m, s.mean_wait_s[m], s.in_zone[m]});
  }
  for (int k : arbitrate(layout, requests)) {
    d.commands[k] = sim::Command::accel(acc_max_mps2);
    d.went[k] = 1;
  }
  return d;
}

}  // namespace sacrwb::env
