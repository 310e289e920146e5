#include "sacrwb/control/lookahead.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/core/units.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::control {
namespace {

// The controlled share's prior: one half, weighted as this many arrivals.
constexpr double kPriorVehicles = 10.0;
// Streams of the manager's own random draws (futures, their coins), apart from any backend's.
constexpr std::uint64_t kLookaheadSeed = 0x6c6f6f6b61686561ULL;
constexpr std::uint64_t kCoinStream = 7;

constexpr const char* kCandidateNames = "today, earliest, queue, group, platoon, gap, later";

std::vector<OrderRule> parse_candidates(const std::string& list) {
  std::vector<OrderRule> out;
  std::string word;
  auto flush = [&] {
    if (word.empty()) return;
    // Every rule but 'defer_all', which only tests use.
    const auto* it = std::find_if(kOrderRules.begin(), kOrderRules.end(), [&](const auto& n) {
      return word == n.name && n.value != OrderRule::kDeferAll;
    });
    if (it == kOrderRules.end())
      throw ConfigError("", "lookahead.candidates",
                        "'" + word + "' is not one of: " + kCandidateNames);
    if (std::find(out.begin(), out.end(), it->value) == out.end()) out.push_back(it->value);
    word.clear();
  };
  for (char c : list) {
    if (c == ',' || c == ' ')
      flush();
    else
      word += c;
  }
  flush();
  if (out.empty())
    throw ConfigError("", "lookahead.candidates",
                      std::string("names no rule; allowed: ") + kCandidateNames);
  return out;
}

}  // namespace

void LookaheadConfig::visit(config::Visitor& v) {
  v.real("horizon_s", horizon_s, 1.0, 120.0, "Each candidate order is rolled out this far, s.");
  v.integer("futures", futures, 1, 64,
            "Sampled futures (arrivals and human drivers' draws), the same for every candidate.");
  v.text("candidates", candidates,
         "Comma-separated rules scored every decision step: today, earliest, queue, group, "
         "platoon, gap, later (docs/ordering.md).");
  v.integer("max_later", max_later, 0, 64,
            "'later': at most this many lane heads are tried waiting, nearest first.");
  v.real("commit_s", commit_s, 0.1, 120.0,
         "A candidate orders its rollout this long, then the base rule alone, s.");
  v.real("reach_m", reach_m, 1.0, 100000.0,
         "Scoring reach: vehicles this close before their stop line, or in the box, count, m.");
  v.real("prior_vph", prior_vph, 0.0, 10000.0,
         "Arrival-rate prior per movement, veh/h (rates are estimated online from arrivals).");
  v.real("prior_s", prior_s, 1.0, 100000.0,
         "Weight of the arrival-rate prior, as seconds of observation, s.");
  v.flag("slots", slots, "Base rule: 'aim_slots' (true) or 'aim' (false).");
  v.real("approach_blend", approach_blend, 0.0, 1.0,
         "While a human driver is in view, the best order is also scored with this "
         "aim.approach_blend, applied where it scores less; equal to aim.approach_blend: off.");
}

void LookaheadConfig::validate() const {
  config::check_ranges(
      [this](config::Visitor& v) { const_cast<LookaheadConfig*>(this)->visit(v); });
  parse_candidates(candidates);
}

std::vector<std::string> LookaheadConfig::candidate_names() const {
  std::vector<std::string> out;
  for (OrderRule r : parse_candidates(candidates))
    out.emplace_back(config::name_of(r, kOrderRules));
  return out;
}

// ---- ArrivalEstimator ---------------------------------------------------------------------

void ArrivalEstimator::observe(const sim::TrafficView& view) {
  const double t = view.time_s();
  if (start_s_ < 0) start_s_ = t;
  last_s_ = t;
  for (const sim::ObservedVehicle& v : view.vehicles()) {
    const auto id = static_cast<std::size_t>(v.id);
    if (id >= seen_.size()) seen_.resize(std::max<std::size_t>(id + 1, 2 * seen_.size()), 0);
    if (seen_[id]) continue;
    seen_[id] = 1;
    ++arrivals_[v.movement];
    ++total_;
    if (v.controlled) ++controlled_;
  }
}

std::array<double, sim::kNumMovements> ArrivalEstimator::rates_vph(double prior_vph,
                                                                   double prior_s) const {
  const double observed_s = start_s_ < 0 ? 0.0 : last_s_ - start_s_;
  std::array<double, sim::kNumMovements> out{};
  for (int m = 0; m < sim::kNumMovements; ++m)
    out[m] = (static_cast<double>(arrivals_[m]) * units::kSecondsPerHour + prior_vph * prior_s) /
             (observed_s + prior_s);
  return out;
}

double ArrivalEstimator::controlled_share() const {
  return (static_cast<double>(controlled_) + 0.5 * kPriorVehicles) /
         (static_cast<double>(total_) + kPriorVehicles);
}

// ---- LookaheadController ------------------------------------------------------------------

struct LookaheadController::Model {
  std::shared_ptr<const sim::DemandProfile> profile;
  std::unique_ptr<sim::World> world;
  std::vector<sim::World::Snapshot> futures;
};

LookaheadController::LookaheadController(const ControlConfig& cfg)
    : cfg_(cfg), base_(cfg.aim, cfg.guard, cfg.human, cfg.lookahead.slots) {
  cfg_.lookahead.validate();
  rules_ = parse_candidates(cfg_.lookahead.candidates);
}

void LookaheadController::begin_episode() {
  base_.begin_episode();
  arrivals_.reset();
  decisions_ = reordered_ = candidates_ = blended_ = 0;
}

bool LookaheadController::asking(const sim::TrafficView& view) const {
  // When the base rule's ungranted heads ask (control/aim.cpp): on the request grid, and on
  // entering the control zone.
  const double t = view.time_s();
  const double dt = view.config().world.dt_s;
  if (std::fmod(t + 0.5 * dt, cfg_.aim.request_interval_s) < dt) return true;
  for (int h : base_.layer().heads_in_order(view)) {
    const sim::ObservedVehicle& v = view.vehicles()[h];
    if (v.zone_entered_s >= 0 && t - v.zone_entered_s < dt) return true;
  }
  return false;
}

void LookaheadController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  if (asking(view)) {
    arrivals_.observe(view);
    Decision d;
    if (chooser_) {
      const bool labelled = chooser_->wants_label(view);
      d = decide(view, labelled);
      const Chooser::Choice choice =
          chooser_->choose(view, *base_.guard(), *ordering_, d, labelled);
      if (choice.candidate < 0 || choice.candidate >= static_cast<int>(d.candidates.size()))
        throw Error("lookahead: the chooser picked candidate " + std::to_string(choice.candidate) +
                    " of " + std::to_string(d.candidates.size()));
      if (choice.candidate != d.chosen) {
        d.chosen = choice.candidate;
        d.ordering = ordering_->order(d.candidates[d.chosen], view, *base_.guard());
      }
      d.approach_blend = choice.approach_blend;
    } else {
      d = decide(view, true);
    }
    ++decisions_;
    candidates_ += static_cast<std::int64_t>(d.candidates.size());
    if (d.candidates[d.chosen].rule != OrderRule::kToday) ++reordered_;
    if (d.approach_blend != cfg_.aim.approach_blend) ++blended_;
    base_.guard()->set_ordering(d.ordering);
    base_.set_approach_blend(d.approach_blend);
  }
  base_.command(view, sink);
}

bool LookaheadController::scores_other_approach(const sim::TrafficView& view,
                                                const ControlConfig& cfg) {
  if (cfg.lookahead.approach_blend == cfg.aim.approach_blend) return false;
  const auto vehicles = view.vehicles();
  return std::any_of(vehicles.begin(), vehicles.end(),
                     [](const sim::ObservedVehicle& v) { return !v.controlled; });
}

LookaheadController::Decision LookaheadController::decide(const sim::TrafficView& view,
                                                          bool scored) {
  if (!ordering_ || ordering_layout_ != &view.layout()) {
    ordering_ = std::make_shared<const OrderingRules>(view.layout(), cfg_.ordering);
    ordering_layout_ = &view.layout();
  }
  const ZoneGuard& guard = *base_.guard();
  Decision d;
  d.candidates =
      ordering_->candidates(rules_, view, guard, static_cast<int>(cfg_.lookahead.max_later));
  d.approach_blend = cfg_.aim.approach_blend;
  d.approach_score = std::numeric_limits<double>::quiet_NaN();
  // The approach only matters beside human drivers (docs/aim.md); without one in view the
  // decision is the order alone, as it was before the key.
  const bool other_approach = scores_other_approach(view, cfg_);
  if (scored && (d.candidates.size() > 1 || other_approach)) {
    // The model: the observed vehicles with their hidden draws left to each future, arrivals
    // at the estimated rates, the controlled share estimated too.
    Model model;
    model.profile = std::make_shared<const sim::DemandProfile>(sim::DemandProfile::per_movement(
        arrivals_.rates_vph(cfg_.lookahead.prior_vph, cfg_.lookahead.prior_s)));
    sim::ScenarioConfig scenario = view.config();
    scenario.world.rv_rate = arrivals_.controlled_share();
    // The view's layout outlives this call: the model borrows it.
    const std::shared_ptr<const sim::Layout> layout(std::shared_ptr<const sim::Layout>{},
                                                    &view.layout());
    model.world = std::make_unique<sim::World>(scenario, layout, model.profile, 0);
    for (const sim::ObservedVehicle& v : view.vehicles()) model.world->adopt(v, 0.0);
    sim::World::Snapshot present = model.world->snapshot();
    present.time_s = view.time_s();
    const double dt = scenario.world.dt_s;
    const auto step = static_cast<std::uint64_t>(std::llround(view.time_s() / dt));
    const std::uint64_t seed = derive_seed(kLookaheadSeed, step);
    for (std::int64_t f = 0; f < cfg_.lookahead.futures; ++f) {
      const std::uint64_t future_seed = derive_seed(seed, static_cast<std::uint64_t>(f));
      sim::World::Snapshot s = present;
      Rng coins(future_seed, kCoinStream);
      for (sim::Vehicle& v : s.vehicles) v.tiebreak = coins.uniform();
      s.rng = Rng(future_seed, 1);
      s.demand.resample_after(view.time_s(), future_seed);
      model.futures.push_back(std::move(s));
    }
    if (d.candidates.size() > 1) {
      for (const OrderCandidate& c : d.candidates)
        d.scores.push_back(score(model, c, d.approach_blend));
      d.chosen =
          static_cast<int>(std::min_element(d.scores.begin(), d.scores.end()) - d.scores.begin());
    } else {
      d.scores.push_back(score(model, d.candidates[0], d.approach_blend));
    }
    if (other_approach) {
      // The best order once more, with the other approach; ties keep the configured one.
      d.approach_score = score(model, d.candidates[d.chosen], cfg_.lookahead.approach_blend);
      if (d.approach_score < d.scores[d.chosen]) d.approach_blend = cfg_.lookahead.approach_blend;
    }
  } else if (scored) {
    d.scores.assign(d.candidates.size(), 0.0);
  }
  d.ordering = ordering_->order(d.candidates[d.chosen], view, guard);
  return d;
}

double LookaheadController::score(Model& model, const OrderCandidate& c, double approach) {
  double sum = 0;
  for (int f = 0; f < static_cast<int>(model.futures.size()); ++f)
    sum += rollout(model, f, c, approach);
  return sum / static_cast<double>(model.futures.size());
}

double LookaheadController::rollout(Model& model, int future, const OrderCandidate& c,
                                    double approach) {
  sim::World& w = *model.world;
  w.restore(model.futures[future]);
  AimController ctl = base_;
  ctl.set_approach_blend(approach);
  MixedTraffic source(ctl, cfg_.human);
  const sim::WorldConfig& wc = w.config().world;
  const int substeps = wc.substeps_per_decision();
  const int steps = std::max(
      1, static_cast<int>(std::ceil(cfg_.lookahead.horizon_s / wc.decision_interval_s - 1e-9)));
  const double reach = cfg_.lookahead.reach_m;
  double present = 0;
  const double until_s = w.time_s() + cfg_.lookahead.commit_s - 1e-9;
  for (int s = 0; s < steps; ++s) {
    w.begin_decision_interval();
    for (int k = 0; k < substeps; ++k) {
      // The candidate orders the heads while it is committed, then the base rule alone.
      if (w.time_s() < until_s) {
        ctl.guard()->set_ordering(ordering_->order(c, w, *ctl.guard()));
      } else if (k == 0) {
        ctl.guard()->set_ordering({});
        ctl.set_approach_blend(cfg_.aim.approach_blend);
      }
      source.set_decision_due(k == 0);
      w.substep(source);
      std::int64_t n = w.backlogged();
      for (const sim::ObservedVehicle& v : w.vehicles())
        if (!v.left_box && (v.crossed || v.d_m >= -reach)) ++n;
      present += static_cast<double>(n);
    }
    w.clear_events();
  }
  return present * wc.dt_s;
}

std::vector<std::pair<std::string, double>> LookaheadController::episode_metrics() const {
  std::vector<std::pair<std::string, double>> out = base_.episode_metrics();
  const double decisions = std::max<double>(1.0, static_cast<double>(decisions_));
  out.emplace_back("lookahead_decisions", static_cast<double>(decisions_));
  out.emplace_back("lookahead_reordered", static_cast<double>(reordered_));
  out.emplace_back("lookahead_candidates_mean", static_cast<double>(candidates_) / decisions);
  out.emplace_back("lookahead_blended", static_cast<double>(blended_));
  return out;
}

}  // namespace sacrwb::control
