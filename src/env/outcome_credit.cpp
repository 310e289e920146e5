#include "sacrwb/env/outcome_credit.h"

#include <algorithm>

#include "sacrwb/core/error.h"

namespace sacrwb::env {

void OutcomeCredit::hold(HeldTransition t) {
  const sim::VehicleId id = t.id;
  if (!held_.emplace(id, std::move(t)).second)
    throw Error("OutcomeCredit: vehicle " + std::to_string(id) + " already has a held transition");
  order_.push_back(id);
}

std::vector<HeldTransition> OutcomeCredit::resolve(const std::vector<Outcome>& outcomes) {
  std::vector<HeldTransition> out;
  for (const Outcome& o : outcomes) {
    const auto it = held_.find(o.id);
    if (it == held_.end()) continue;
    HeldTransition t = std::move(it->second);
    held_.erase(it);
    order_.erase(std::find(order_.begin(), order_.end(), o.id));
    if (o.collision) {
      t.reward -= penalty_;
      t.penalised = true;
    }
    t.reward += near_miss_weight_ * o.near_miss;
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<HeldTransition> OutcomeCredit::release_all() {
  std::vector<HeldTransition> out;
  out.reserve(order_.size());
  for (sim::VehicleId id : order_) out.push_back(std::move(held_.at(id)));
  held_.clear();
  order_.clear();
  return out;
}

}  // namespace sacrwb::env
