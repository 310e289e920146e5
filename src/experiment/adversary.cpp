#include "adversary.h"

#include <cmath>
#include <cstring>

#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"

namespace sacrwb::experiment {
namespace {

constexpr std::uint64_t kAdversarySeed = 0x6164766572736172ULL;

// A draw of its own for the vehicle at this decision step: its id and insertion time tell it
// apart from the same id in another episode.
Rng draw(const sim::ObservedVehicle& v, const sim::TrafficView& view) {
  std::uint64_t inserted = 0;
  std::memcpy(&inserted, &v.inserted_s, sizeof inserted);
  const double dt = view.config().world.decision_interval_s;
  const auto step = static_cast<std::uint64_t>(std::llround(view.time_s() / dt));
  return Rng(derive_seed(derive_seed(kAdversarySeed, static_cast<std::uint64_t>(v.id)), inserted),
             step);
}

}  // namespace

Adversary::Adversary(ManagerPolicy policy) : policy_(policy) {}

std::vector<float> Adversary::act(const sim::TrafficView& view, const std::vector<int>& index) {
  std::vector<float> a;
  a.reserve(index.size());
  for (int i : index) {
    const sim::ObservedVehicle& v = view.vehicles()[i];
    switch (policy_) {
      case ManagerPolicy::kRandom:
        a.push_back(static_cast<float>(draw(v, view).uniform(-1.0, 1.0)));
        break;
      case ManagerPolicy::kBangBang: {
        Rng rng = draw(v, view);
        auto [it, fresh] = sign_.try_emplace(v.id, rng.bernoulli(0.5) ? 1.0f : -1.0f);
        if (!fresh && rng.bernoulli(kSwitchProbability)) it->second = -it->second;
        a.push_back(it->second);
        break;
      }
      case ManagerPolicy::kFullThrottle:
        a.push_back(1.0f);
        break;
      case ManagerPolicy::kBrakeThenThrottle:
        a.push_back(v.d_m < -kDashDistanceM && v.speed_mps > kCrawlSpeedMps ? -1.0f : 1.0f);
        break;
      default:
        throw Error(std::string("manager.policy '") + to_string(policy_) + "' is not an adversary");
    }
  }
  return a;
}

}  // namespace sacrwb::experiment
