#include "sacrwb/control/ordering.h"

#include <algorithm>
#include <bitset>
#include <string>

#include "sacrwb/sim/stopping.h"

namespace sacrwb::control {
namespace {

// A head's time to its line is taken at no less than this speed (a standing head is due soon
// after it is let go, not never), m/s.
constexpr double kCrawl_mps = 1.0;
// A head that may wait keeps this much room to stop before its line braking at b_comfort
// (the safety layer's own hold margin is 2 m), m.
constexpr double kWaitRoom_m = 2.0;
// 'gap' candidates: at most this many human drivers, those standing longest (one lane each;
// more rarely differ in what they make wait).
constexpr std::size_t kMaxGapCandidates = 2;

bool same(const ZoneGuard::Ordering& a, const ZoneGuard::Ordering& b) {
  return a.first == b.first && a.deferred == b.deferred;
}

}  // namespace

void OrderingConfig::visit(config::Visitor& v) {
  v.real("max_defer_wait_s", max_defer_wait_s, 0.0, 600.0,
         "A lane head that entered the control zone this long ago is never made to wait, s.");
  v.integer("max_groups", max_groups, 1, 64,
            "Groups of compatible movements an ordering rule may serve (largest first).");
}

OrderingRules::OrderingRules(const sim::Layout& layout, const OrderingConfig& cfg)
    : layout_(&layout),
      cfg_(cfg),
      groups_(compatible_groups(layout, static_cast<int>(cfg.max_groups))),
      conflicts_(sim::kNumControlledMovements, 0) {
  for (int a = 0; a < sim::kNumControlledMovements; ++a)
    for (int b = 0; b < sim::kNumControlledMovements; ++b)
      if (a != b &&
          layout.conflicts(static_cast<sim::MovementId>(a), static_cast<sim::MovementId>(b)))
        conflicts_[a] |= 1u << b;
}

std::vector<OrderingRules::Head> OrderingRules::heads(const sim::TrafficView& view,
                                                      const ZoneGuard& guard) const {
  const auto vehicles = view.vehicles();
  std::vector<int> on_link(layout_->num_links(), 0);
  for (const sim::ObservedVehicle& v : vehicles)
    if (!v.crossed) ++on_link[v.link];
  const double b = view.config().idm.b_comfort_mps2;
  const double t = view.time_s();
  std::vector<Head> out;
  for (int i : guard.heads_in_order(view)) {
    const sim::ObservedVehicle& v = vehicles[i];
    const double to_line = std::max(0.0, -v.d_m);
    const bool may_wait =
        sim::stopping_distance_m(v.speed_mps, b) <= std::max(0.0, to_line - kWaitRoom_m) &&
        t - v.zone_entered_s < cfg_.max_defer_wait_s;
    out.push_back(
        {v.id, v.movement, to_line / std::max(v.speed_mps, kCrawl_mps), on_link[v.link], may_wait});
  }
  return out;
}

MovementSet OrderingRules::granted_movements(const sim::TrafficView& view,
                                             const ZoneGuard& guard) const {
  MovementSet s = 0;
  for (const auto& [id, r] : guard.granted()) {
    const int i = view.index_of(id);
    if (i >= 0 && !view.vehicles()[i].left_box && r.movement < sim::kNumControlledMovements)
      s |= 1u << r.movement;
  }
  return s;
}

MovementSet OrderingRules::active(const std::vector<Head>& heads, const sim::TrafficView& view,
                                  const ZoneGuard& guard) const {
  MovementSet s = granted_movements(view, guard);
  for (const Head& h : heads) s |= 1u << h.movement;
  return s;
}

int OrderingRules::passing_group(const sim::TrafficView& view, const ZoneGuard& guard) const {
  const MovementSet passing = granted_movements(view, guard);
  if (passing == 0) return -1;
  int best = -1;
  std::size_t best_count = 0;
  for (int g = 0; g < static_cast<int>(groups_.size()); ++g) {
    const std::size_t n = std::bitset<32>(groups_[g] & passing).count();
    if (n > best_count) best = g, best_count = n;
  }
  return best;
}

int OrderingRules::busiest_group(const std::vector<Head>& heads) const {
  int best = -1, best_queue = 0;
  for (int g = 0; g < static_cast<int>(groups_.size()); ++g) {
    int queue = 0;
    for (const Head& h : heads)
      if (contains(groups_[g], h.movement)) queue += h.queue;
    if (queue > best_queue) best = g, best_queue = queue;
  }
  return best;
}

sim::VehicleId OrderingRules::longest_standing_human(const sim::TrafficView& view) const {
  sim::VehicleId best = sim::kNoVehicle;
  double since = 0;
  for (const sim::ObservedVehicle& v : view.vehicles()) {
    if (v.controlled || v.crossed || v.stopped_at_line_s < 0 ||
        v.movement >= sim::kNumControlledMovements)
      continue;
    if (best == sim::kNoVehicle || v.stopped_at_line_s < since)
      best = v.id, since = v.stopped_at_line_s;
  }
  return best;
}

std::vector<sim::VehicleId> OrderingRules::in_conflict(const std::vector<Head>& heads,
                                                       MovementSet set) const {
  std::vector<sim::VehicleId> out;
  for (const Head& h : heads)
    if (h.may_wait && !contains(set, h.movement) && (conflicts_[h.movement] & set) != 0)
      out.push_back(h.id);
  return out;
}

ZoneGuard::Ordering OrderingRules::order(const OrderCandidate& c, const sim::TrafficView& view,
                                         const ZoneGuard& guard) const {
  ZoneGuard::Ordering o;
  if (c.rule == OrderRule::kToday) return o;
  std::vector<Head> hs = heads(view, guard);
  if (hs.empty()) return o;
  auto by_eta = [](const Head& a, const Head& b) { return a.eta_s < b.eta_s; };
  switch (c.rule) {
    case OrderRule::kToday:
      break;
    case OrderRule::kEarliest:
      std::stable_sort(hs.begin(), hs.end(), by_eta);
      for (const Head& h : hs) o.first.push_back(h.id);
      break;
    case OrderRule::kLongestQueue:
      std::stable_sort(hs.begin(), hs.end(), [&](const Head& a, const Head& b) {
        return a.queue != b.queue ? a.queue > b.queue : by_eta(a, b);
      });
      for (const Head& h : hs) o.first.push_back(h.id);
      break;
    case OrderRule::kGroup:
    case OrderRule::kPlatoon: {
      const int g = c.arg >= 0                      ? c.arg
                    : c.rule == OrderRule::kPlatoon ? passing_group(view, guard)
                                                    : busiest_group(hs);
      if (g < 0 || g >= static_cast<int>(groups_.size())) break;
      // Only the group's movements with traffic now make others wait.
      const MovementSet serving = groups_[g] & active(hs, view, guard);
      std::stable_sort(hs.begin(), hs.end(), by_eta);
      for (const Head& h : hs)
        if (contains(groups_[g], h.movement)) o.first.push_back(h.id);
      o.deferred = in_conflict(hs, serving);
      break;
    }
    case OrderRule::kHumanGap: {
      const sim::VehicleId human = c.arg >= 0 ? c.arg : longest_standing_human(view);
      const int i = human == sim::kNoVehicle ? -1 : view.index_of(human);
      if (i < 0) break;
      const sim::MovementId m = view.vehicles()[i].movement;
      if (m >= sim::kNumControlledMovements) break;
      o.deferred = in_conflict(hs, 1u << m);
      break;
    }
    case OrderRule::kLater: {
      sim::VehicleId wait = c.arg;
      if (wait < 0) {
        // Plain rule: the farthest head that may wait, of those in conflict with another head.
        double farthest = -1;
        for (const Head& h : hs) {
          bool conflicted = false;
          for (const Head& other : hs)
            conflicted |= other.id != h.id && contains(conflicts_[h.movement], other.movement);
          if (h.may_wait && conflicted && h.eta_s > farthest) wait = h.id, farthest = h.eta_s;
        }
      }
      for (const Head& h : hs)
        if (h.id == wait && h.may_wait) o.deferred.push_back(h.id);
      break;
    }
    case OrderRule::kDeferAll:
      for (const Head& h : hs)
        if (h.may_wait) o.deferred.push_back(h.id);
      break;
  }
  return o;
}

std::vector<OrderCandidate> OrderingRules::candidates(const std::vector<OrderRule>& rules,
                                                      const sim::TrafficView& view,
                                                      const ZoneGuard& guard, int max_later) const {
  std::vector<OrderCandidate> all;
  for (OrderRule r : rules) {
    switch (r) {
      case OrderRule::kGroup: {
        const MovementSet now = active(heads(view, guard), view, guard);
        for (int g = 0; g < static_cast<int>(groups_.size()); ++g)
          if ((groups_[g] & now) != 0) all.push_back({r, g});
        break;
      }
      case OrderRule::kHumanGap: {
        // The kMaxGapCandidates human drivers standing longest at their lines.
        std::vector<std::pair<double, sim::VehicleId>> standing;
        for (const sim::ObservedVehicle& v : view.vehicles())
          if (!v.controlled && !v.crossed && v.stopped_at_line_s >= 0 &&
              v.movement < sim::kNumControlledMovements)
            standing.emplace_back(v.stopped_at_line_s, v.id);
        std::sort(standing.begin(), standing.end());
        for (std::size_t k = 0; k < standing.size() && k < kMaxGapCandidates; ++k)
          all.push_back({r, standing[k].second});
        break;
      }
      case OrderRule::kLater: {
        std::vector<Head> hs = heads(view, guard);
        std::stable_sort(hs.begin(), hs.end(),
                         [](const Head& a, const Head& b) { return a.eta_s < b.eta_s; });
        int n = 0;
        for (const Head& h : hs)
          if (h.may_wait && n < max_later) all.push_back({r, h.id}), ++n;
        break;
      }
      default:
        all.push_back({r, -1});
    }
  }
  // Distinct orders only: the first candidate giving each is kept.
  std::vector<OrderCandidate> out;
  std::vector<ZoneGuard::Ordering> seen;
  for (const OrderCandidate& c : all) {
    ZoneGuard::Ordering o = order(c, view, guard);
    if (std::any_of(seen.begin(), seen.end(), [&](const auto& s) { return same(s, o); })) continue;
    seen.push_back(std::move(o));
    out.push_back(c);
  }
  return out;
}

OrderedAimController::OrderedAimController(OrderRule rule, const ControlConfig& cfg)
    : rule_(rule), cfg_(cfg.ordering), aim_(cfg.aim, cfg.guard, cfg.human, true) {}

std::string OrderedAimController::name() const {
  return std::string("order_") + config::name_of(rule_, kOrderRules);
}

void OrderedAimController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  if (!rules_ || &view.layout() != rules_layout_) {
    rules_ = std::make_unique<OrderingRules>(view.layout(), cfg_);
    rules_layout_ = &view.layout();
  }
  if (rules::decision_due(view))
    aim_.guard()->set_ordering(rules_->order({rule_, -1}, view, *aim_.guard()));
  aim_.command(view, sink);
}

}  // namespace sacrwb::control
