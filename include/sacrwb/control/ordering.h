// Orders of passage (docs/ordering.md): rules that, every decision step, tell the safety layer
// which ungranted controlled lane heads ask first and which wait (ZoneGuard::Ordering), on top
// of 'aim' or 'aim_slots'. Each rule is a controller of its own ('order_*' in the registry);
// the lookahead manager (control/lookahead.h) scores them against each other with the
// simulator. Every rule reads only what the manager at the intersection observes: the view's
// positions, speeds, movements and driver types, and the layer's own grants.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/control/groups.h"
#include "sacrwb/control/zone_guard.h"

namespace sacrwb::control {

enum class OrderRule : std::uint8_t {
  kToday,         // no order: heads ask as they come (the base rule alone)
  kEarliest,      // earliest arrival at the line asks first
  kLongestQueue,  // the head of the longest lane asks first
  kGroup,         // one group of compatible movements first; heads in conflict with it wait
  kPlatoon,       // the group now passing keeps going while its queue lasts
  kHumanGap,      // heads in conflict with a human driver standing at its line wait for it
  kLater,         // one head waits, so that the others go sooner
  kDeferAll,      // every head that may wait does (tests: the layer's worst case)
};
inline constexpr config::EnumNames<OrderRule, 8> kOrderRules{{{OrderRule::kToday, "today"},
                                                              {OrderRule::kEarliest, "earliest"},
                                                              {OrderRule::kLongestQueue, "queue"},
                                                              {OrderRule::kGroup, "group"},
                                                              {OrderRule::kPlatoon, "platoon"},
                                                              {OrderRule::kHumanGap, "gap"},
                                                              {OrderRule::kLater, "later"},
                                                              {OrderRule::kDeferAll, "defer_all"}}};

// One order to apply: a rule and, for kGroup its group's index, for kLater the head that waits,
// for kHumanGap the human driver waited for (-1: the rule picks, as its plain controller does).
struct OrderCandidate {
  OrderRule rule = OrderRule::kToday;
  int arg = -1;
};

class OrderingRules {
 public:
  OrderingRules(const sim::Layout& layout, const OrderingConfig& cfg);

  // The order `c` gives now. Only heads that may still wait are deferred: controlled, ungranted,
  // able to stop before the line braking at b_comfort, and in the control zone for less than
  // max_defer_wait_s.
  ZoneGuard::Ordering order(const OrderCandidate& c, const sim::TrafficView& view,
                            const ZoneGuard& guard) const;
  // The candidates of `rules` now: one per rule, one per group with a head or grant in it
  // (kGroup), per human driver standing at its line (kHumanGap) and per head that may wait
  // (kLater, at most max_later of them); those giving an order already listed are left out.
  std::vector<OrderCandidate> candidates(const std::vector<OrderRule>& rules,
                                         const sim::TrafficView& view, const ZoneGuard& guard,
                                         int max_later) const;
  const std::vector<MovementSet>& groups() const { return groups_; }

 private:
  struct Head {
    sim::VehicleId id;
    sim::MovementId movement;
    double eta_s;   // to its line at its speed (at least kCrawl_mps)
    int queue;      // vehicles on its lane that have not crossed
    bool may_wait;  // see order()
  };
  std::vector<Head> heads(const sim::TrafficView& view, const ZoneGuard& guard) const;
  // Movements of granted vehicles that have not left the box.
  MovementSet granted_movements(const sim::TrafficView& view, const ZoneGuard& guard) const;
  // ... and of the ungranted heads `heads`.
  MovementSet active(const std::vector<Head>& heads, const sim::TrafficView& view,
                     const ZoneGuard& guard) const;
  int passing_group(const sim::TrafficView& view, const ZoneGuard& guard) const;
  int busiest_group(const std::vector<Head>& heads) const;
  sim::VehicleId longest_standing_human(const sim::TrafficView& view) const;
  // Heads that may wait and conflict with a movement of `set`.
  std::vector<sim::VehicleId> in_conflict(const std::vector<Head>& heads, MovementSet set) const;

  const sim::Layout* layout_;
  OrderingConfig cfg_;
  std::vector<MovementSet> groups_;
  std::vector<MovementSet> conflicts_;  // per controlled movement: the movements it conflicts with
};

// A plain ordering rule: 'aim_slots' behind the order one rule gives every decision step.
class OrderedAimController final : public Controller {
 public:
  OrderedAimController(OrderRule rule, const ControlConfig& cfg);
  std::string name() const override;
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;
  ZoneGuard* guard() override { return aim_.guard(); }
  void begin_episode() override { aim_.begin_episode(); }
  std::vector<std::pair<std::string, double>> episode_metrics() const override {
    return aim_.episode_metrics();
  }

 private:
  OrderRule rule_;
  OrderingConfig cfg_;
  AimController aim_;
  std::unique_ptr<OrderingRules> rules_;  // built from the view's layout
  const sim::Layout* rules_layout_ = nullptr;
};

}  // namespace sacrwb::control
