// Groups of compatible movements: sets of controlled movements no two of which share a conflict
// zone (crossing or merging into one exit lane), so that their vehicles may pass at once.
// Computed from a layout's conflict zones, so every layout (dedicated, shared, a network's
// nodes, any later one) gets its own. An ordering rule serves a group at a time; the lookahead
// manager scores "this group first" as one candidate per group.
#pragma once

#include <cstdint>
#include <vector>

#include "sacrwb/sim/layout.h"

namespace sacrwb::control {

// Bit m set: controlled movement m is in the group.
using MovementSet = std::uint32_t;

inline bool contains(MovementSet s, sim::MovementId m) { return (s >> m) & 1u; }

// The maximal groups (no controlled movement can join one without a conflict), largest first,
// then by their lowest movement; at most max_groups of them (>= 1).
std::vector<MovementSet> compatible_groups(const sim::Layout& layout, int max_groups);

}  // namespace sacrwb::control
