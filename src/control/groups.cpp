#include "sacrwb/control/groups.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <string>

#include "sacrwb/core/error.h"

namespace sacrwb::control {

std::vector<MovementSet> compatible_groups(const sim::Layout& layout, int max_groups) {
  if (max_groups < 1)
    throw Error("compatible_groups: max_groups must be >= 1, got " + std::to_string(max_groups));
  constexpr int n = sim::kNumControlledMovements;
  // compatible[m]: the movements that share no zone with m (m itself included).
  std::array<MovementSet, n> compatible{};
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (a == b ||
          !layout.conflicts(static_cast<sim::MovementId>(a), static_cast<sim::MovementId>(b)))
        compatible[a] |= 1u << b;
  // Eight controlled movements: every subset is cheap to try.
  auto compatible_set = [&](MovementSet s) {
    for (int m = 0; m < n; ++m)
      if (contains(s, static_cast<sim::MovementId>(m)) && (s & ~compatible[m]) != 0) return false;
    return true;
  };
  std::vector<MovementSet> groups;
  for (MovementSet s = 1; s < (1u << n); ++s) {
    if (!compatible_set(s)) continue;
    bool maximal = true;
    for (int m = 0; m < n && maximal; ++m)
      if (!contains(s, static_cast<sim::MovementId>(m)) && compatible_set(s | (1u << m)))
        maximal = false;
    if (maximal) groups.push_back(s);
  }
  std::sort(groups.begin(), groups.end(), [](MovementSet a, MovementSet b) {
    const auto size_a = std::bitset<32>(a).count(), size_b = std::bitset<32>(b).count();
    if (size_a != size_b) return size_a > size_b;
    return (a & -a) != (b & -b) ? (a & -a) < (b & -b) : a < b;
  });
  if (static_cast<int>(groups.size()) > max_groups) groups.resize(max_groups);
  return groups;
}

}  // namespace sacrwb::control
