// The decision rules of the Wang et al. (2025) baseline (paper section IV-C;
// docs/baselines.md) that sit around its learned go/stop choice: the rule-based conflict check, and
// the arbitration between conflicting vehicles that choose "go" in the same decision step.
#pragma once

#include <vector>

#include "sacrwb/env/observation.h"
#include "sacrwb/sim/layout.h"

namespace sacrwb::env {

// Blocks of a conflicting movement's path that block "go": its first 8 of 10, or its first 3
// for the direction that has waited longest (the rule's flexible case).
inline constexpr int kWangBlocks = 8;
inline constexpr int kWangBlocksLongest = 3;

// True when "go" must become a soft stop for a vehicle of `ego`.
bool wang_conflict(const sim::Layout& layout, const TrafficSummary& s, sim::MovementId ego,
                   bool longest_waiting);

struct GoRequest {
  int agent;  // index in the caller's agent list
  sim::MovementId movement;
  double wait_s;  // its direction's mean waiting time
  int queue;      // its direction's vehicles in the zone
};

// Among simultaneous "go" requests, grants in order of priority (direction waiting time, then
// queue length, then agent index) every request that conflicts with none granted before it.
// Returns the granted agents' indices.
std::vector<int> arbitrate(const sim::Layout& layout, std::vector<GoRequest> requests);

struct WangDecision {
  std::vector<sim::Command> commands;  // per agent: full acceleration or hold at the line
  std::vector<char> went;              // the vehicle was let go
  std::vector<char> rule_fired;        // "go" became a soft stop by the conflict rule
};

// Turns the learned go (1) / stop (0) choices of all agents into commands: the conflict rule
// first, then arbitration among the remaining "go"s.
WangDecision wang_decide(const sim::Layout& layout, const TrafficSummary& s,
                         const std::vector<sim::MovementId>& movements,
                         const std::vector<int>& choices, double acc_max_mps2);

}  // namespace sacrwb::env
