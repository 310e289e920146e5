#include "sacrwb/env/shield.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "sacrwb/core/error.h"
#include "sacrwb/core/units.h"
#include "sacrwb/sim/idm.h"
#include "sacrwb/sim/stopping.h"

namespace sacrwb::env {

void ShieldConfig::visit(config::Visitor& v) {
  v.choice("mode", mode, kShieldModes,
           "Safety shield at decision time: off; risk = replace an action whose predicted "
           "collision probability exceeds risk_threshold; kinematic = hold an agent at its line "
           "while a conflicting vehicle's predicted zone occupancy overlaps its own; both.");
  v.real("risk_threshold", risk_threshold, 0.0, 1.0,
         "tau of the risk shield: actions with collision probability above it are replaced.");
  v.real("margin_s", margin_s, 0.0, 10.0,
         "Kinematic shield: safety margin added on both sides of each predicted occupancy of a "
         "conflict zone, s.");
  v.real("horizon_s", horizon_s, 1.0, 120.0,
         "Kinematic shield: how far ahead conflict-zone occupancy is predicted, s.");
}

void ShieldConfig::validate() const {
  config::check_ranges([this](config::Visitor& v) { const_cast<ShieldConfig*>(this)->visit(v); });
}

// ---- Risk rule ---------------------------------------------------------------------------

std::vector<double> risk_candidates_mps2(double policy_acc_mps2, double acc_max_mps2) {
  // Equal within rounding counts as the same candidate: scoring it twice gains nothing.
  constexpr double kSameAcc_mps2 = 1e-9;
  std::vector<double> out{policy_acc_mps2};
  for (double a : {0.0, -0.5 * acc_max_mps2, -acc_max_mps2}) {
    const bool seen = std::any_of(out.begin(), out.end(),
                                  [a](double b) { return std::fabs(a - b) <= kSameAcc_mps2; });
    if (!seen) out.push_back(a);
  }
  return out;
}

int choose_by_risk(const std::vector<double>& candidate_acc_mps2,
                   const std::vector<double>& collision_prob, int policy_index, double tau) {
  const int n = static_cast<int>(candidate_acc_mps2.size());
  if (static_cast<int>(collision_prob.size()) != n)
    throw Error("choose_by_risk: " + std::to_string(collision_prob.size()) + " probabilities for " +
                std::to_string(n) + " candidates");
  if (policy_index < 0 || policy_index >= n)
    throw Error("choose_by_risk: policy index " + std::to_string(policy_index) +
                " out of range [0, " + std::to_string(n) + ")");
  if (collision_prob[policy_index] <= tau) return policy_index;
  int strongest_safe = -1;
  for (int i = 0; i < n; ++i)
    if (collision_prob[i] <= tau &&
        (strongest_safe < 0 || candidate_acc_mps2[i] > candidate_acc_mps2[strongest_safe]))
      strongest_safe = i;
  if (strongest_safe >= 0) return strongest_safe;
  int least_risk = 0;
  for (int i = 1; i < n; ++i) {
    const double p = collision_prob[i], best = collision_prob[least_risk];
    if (p < best || (p == best && candidate_acc_mps2[i] > candidate_acc_mps2[least_risk]))
      least_risk = i;
  }
  return least_risk;
}

// ---- Kinematic shield --------------------------------------------------------------------

namespace {

constexpr double kNever = std::numeric_limits<double>::infinity();
// The shield asks whether a vehicle can still stop at its line (sim/stopping.h) only of vehicles
// that have not crossed it, so the distance is always positive and needs no floor.
constexpr double kMinToLine_m = 0.0;
// A hold's representative deceleration is taken with at least this much room before the
// hold's target, so that it stays finite for a vehicle already there.
constexpr double kMinHoldRoom_m = 1e-3;

// Time a vehicle is inside one conflict-zone interval; leave_s is kNever when it is still
// there at the end of the horizon.
struct Occupancy {
  double enter_s, leave_s;
};

bool overlap(const Occupancy& a, const Occupancy& b, double margin_s) {
  return a.enter_s - margin_s < b.leave_s + margin_s && b.enter_s - margin_s < a.leave_s + margin_s;
}

// A predicted front-bumper track in box coordinates, one sample per sub-step from now.
struct Track {
  std::vector<double> d_m;
  double step_s;
  double end_of_interval_speed_mps;
  double end_of_interval_d_m;
};

// Time the track first reaches `at_m`, interpolated between samples; kNever if it does not.
double time_to_reach(const Track& t, double at_m) {
  if (t.d_m.front() >= at_m) return 0.0;
  for (std::size_t k = 1; k < t.d_m.size(); ++k) {
    if (t.d_m[k] < at_m) continue;
    const double frac = (at_m - t.d_m[k - 1]) / (t.d_m[k] - t.d_m[k - 1]);
    return (static_cast<double>(k - 1) + frac) * t.step_s;
  }
  return kNever;
}

std::optional<Occupancy> occupancy_of(const Track& t, double begin_m, double end_m) {
  if (t.d_m.front() >= end_m) return std::nullopt;  // already past the zone
  const double enter = time_to_reach(t, begin_m);
  if (enter == kNever) return std::nullopt;
  return Occupancy{enter, time_to_reach(t, end_m)};
}

// Constant-speed prediction of a foe (what a roadside unit can extrapolate); nullopt when it is
// past the zone or does not reach it within the horizon.
std::optional<Occupancy> constant_speed_occupancy(const sim::ObservedVehicle& v, double begin_m,
                                                  double end_m, double horizon_s) {
  if (v.d_m >= end_m) return std::nullopt;
  if (v.speed_mps < units::kStoppedSpeed_mps) return std::nullopt;
  const double enter = std::max(0.0, (begin_m - v.d_m) / v.speed_mps);
  if (enter > horizon_s) return std::nullopt;
  return Occupancy{enter, (end_m - v.d_m) / v.speed_mps};
}

// Sub-step integration as the simulator does it: the proposal (never more than the free-road
// IDM term, since the simulator applies the minimum) for the interval, free-road IDM after.
// With `coast`, the speed is held after the interval instead (the driver stops accelerating):
// the slow edge of what the vehicle may do once it is past its point of no return.
Track predict_plan(const sim::ObservedVehicle& v, double proposed_mps2, int interval_steps,
                   int horizon_steps, double dt_s, const sim::IdmParams& idm, bool coast = false) {
  Track t{{v.d_m}, dt_s, v.speed_mps, v.d_m};
  t.d_m.reserve(horizon_steps + 1);
  double d = v.d_m, s = v.speed_mps;
  for (int k = 0; k < horizon_steps; ++k) {
    const double free_road = sim::idm_free(idm, s);
    const double a =
        k < interval_steps ? std::min(proposed_mps2, free_road) : (coast ? 0.0 : free_road);
    double s1 = s + a * dt_s;
    if (s1 <= 0.0) {
      d += a < 0.0 ? s * s / (-2.0 * a) : 0.0;
      s1 = 0.0;
    } else {
      s1 = std::min(s1, idm.v0_mps);
      d += 0.5 * (s + s1) * dt_s;
    }
    s = s1;
    t.d_m.push_back(d);
    if (k + 1 == interval_steps) {
      t.end_of_interval_speed_mps = s;
      t.end_of_interval_d_m = d;
    }
  }
  return t;
}

// A planned occupancy of conflict zones by an agent allowed through (or committed already).
struct Reservation {
  sim::MovementId movement;
  Track track, coast;  // its plan, and the same with the speed held after the interval
};

// The union of two predicted occupancies (either may be absent).
std::optional<Occupancy> envelope(const std::optional<Occupancy>& a,
                                  const std::optional<Occupancy>& b) {
  if (!a) return b;
  if (!b) return a;
  return Occupancy{std::min(a->enter_s, b->enter_s), std::max(a->leave_s, b->leave_s)};
}

}  // namespace

KinematicShield::KinematicShield(const ShieldConfig& cfg, double acc_max_mps2)
    : cfg_(cfg), acc_max_mps2_(acc_max_mps2) {
  cfg_.validate();
  if (!(acc_max_mps2 > 0.0))
    throw Error("KinematicShield: acc_max_mps2 must be positive, got " +
                std::to_string(acc_max_mps2));
}

std::vector<ShieldAction> KinematicShield::apply(const sim::TrafficView& view,
                                                 const std::vector<sim::VehicleId>& agents,
                                                 const std::vector<double>& proposed_acc_mps2,
                                                 double interval_s) const {
  if (agents.size() != proposed_acc_mps2.size())
    throw Error("KinematicShield::apply: " + std::to_string(proposed_acc_mps2.size()) +
                " proposals for " + std::to_string(agents.size()) + " agents");
  const sim::ScenarioConfig& sc = view.config();
  const sim::Layout& layout = view.layout();
  const auto& vehicles = view.vehicles();
  const double dt = sc.world.dt_s;
  const double b = sc.idm.b_comfort_mps2;
  const sim::IdmParams idm{sc.idm.a_max_mps2, sc.idm.time_headway_s, b, sc.idm.s0_m,
                           sc.world.v_max_mps};
  const int interval_steps = std::max(1, static_cast<int>(std::lround(interval_s / dt)));
  const int horizon_steps =
      std::max(interval_steps, static_cast<int>(std::ceil(cfg_.horizon_s / dt)));

  const int n = static_cast<int>(agents.size());
  std::vector<ShieldAction> out;
  out.reserve(n);
  for (double a : proposed_acc_mps2) out.push_back({sim::Command::accel(a), a, false});

  // Agents the shield decides on (live, before their line), with their planned tracks.
  std::vector<int> vehicle_index(n, -1);
  std::vector<char> is_agent(vehicles.size(), 0);
  std::vector<std::optional<Track>> plan(n), coast(n);
  for (int k = 0; k < n; ++k) {
    const int idx = view.index_of(agents[k]);
    if (idx < 0 || vehicles[idx].crossed) continue;
    vehicle_index[k] = idx;
    is_agent[idx] = 1;
    plan[k] =
        predict_plan(vehicles[idx], proposed_acc_mps2[k], interval_steps, horizon_steps, dt, idm);
    coast[k] = predict_plan(vehicles[idx], proposed_acc_mps2[k], interval_steps, horizon_steps, dt,
                            idm, /*coast=*/true);
  }
  // Where an agent may be: its plan (accelerating after the interval) or coasting.
  auto agent_occupancy = [](const Track& p, const Track& c, double begin_m, double end_m) {
    return envelope(occupancy_of(p, begin_m, end_m), occupancy_of(c, begin_m, end_m));
  };

  // Foes that are not agents, per movement: past their line, or before it and not driven here.
  std::vector<std::vector<int>> foes(sim::kNumMovements);
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i)
    if (!is_agent[i]) foes[vehicles[i].movement].push_back(i);

  std::vector<Reservation> reservations;
  std::vector<int> committing;
  for (int k = 0; k < n; ++k) {
    if (vehicle_index[k] < 0) continue;
    const sim::ObservedVehicle& v = vehicles[vehicle_index[k]];
    if (sim::cannot_stop_before_line(v.speed_mps, -v.d_m, b, kMinToLine_m)) {
      reservations.push_back({v.movement, *plan[k], *coast[k]});  // committed: left alone
      continue;
    }
    const Track& t = *plan[k];
    // A hold stops the front its jam gap before the line: a plan ending closer than that to
    // the point of no return is treated as past it.
    const bool commits =
        t.end_of_interval_d_m >= 0.0 ||
        sim::stopping_distance_m(t.end_of_interval_speed_mps, b) + units::kHoldJamGap_m >
            -t.end_of_interval_d_m;
    if (commits) committing.push_back(k);
  }
  std::sort(committing.begin(), committing.end(), [&](int x, int y) {
    const sim::ObservedVehicle& vx = vehicles[vehicle_index[x]];
    const sim::ObservedVehicle& vy = vehicles[vehicle_index[y]];
    if (vx.d_m != vy.d_m) return vx.d_m > vy.d_m;  // closest to the line first
    return vx.id < vy.id;
  });

  auto foe_occupancy_overlaps = [&](const sim::ConflictZone& z, const Occupancy& own) {
    for (int i : foes[z.other]) {
      const sim::ObservedVehicle& u = vehicles[i];
      // A controlled vehicle not yet in the control zone that can still stop will be an agent
      // under this shield before it reaches the line: it reserves then, not now.
      if (!u.crossed && u.rl && !sim::cannot_stop_before_line(u.speed_mps, -u.d_m, b, kMinToLine_m))
        continue;
      std::optional<Occupancy> occ;
      if (u.crossed && u.speed_mps < units::kStoppedSpeed_mps) {
        // Stopped in the box (yielding, jammed): it may stay as long as we can see.
        if (u.d_m < z.other_end_m) occ = Occupancy{0.0, kNever};
      } else {
        // Holding its speed or speeding up as IDM does on a free road: both are possible.
        const Track speeding = predict_plan(u, 0.0, 0, horizon_steps, dt, idm);
        occ = envelope(constant_speed_occupancy(u, z.other_begin_m, z.other_end_m, cfg_.horizon_s),
                       occupancy_of(speeding, z.other_begin_m, z.other_end_m));
      }
      if (occ && overlap(own, *occ, cfg_.margin_s)) return true;
    }
    for (const Reservation& r : reservations) {
      if (r.movement != z.other) continue;
      const std::optional<Occupancy> occ =
          agent_occupancy(r.track, r.coast, z.other_begin_m, z.other_end_m);
      if (occ && overlap(own, *occ, cfg_.margin_s)) return true;
    }
    return false;
  };

  for (int k : committing) {
    const sim::ObservedVehicle& v = vehicles[vehicle_index[k]];
    bool conflict = false;
    for (const sim::ConflictZone& z : layout.zones(v.movement)) {
      const std::optional<Occupancy> own = agent_occupancy(*plan[k], *coast[k], z.begin_m, z.end_m);
      if (own && foe_occupancy_overlaps(z, *own)) {
        conflict = true;
        break;
      }
    }
    if (!conflict) {
      reservations.push_back({v.movement, *plan[k], *coast[k]});
      continue;
    }
    // Represent the hold by the constant deceleration that stops the front at the hold's
    // target (jam gap before the line), within the action range.
    const double stop_mps2 =
        v.speed_mps > 0.0
            ? -sim::stopping_decel_mps2(v.speed_mps, -v.d_m - units::kHoldJamGap_m, kMinHoldRoom_m)
            : 0.0;
    out[k] = {sim::Command::hold(), std::clamp(stop_mps2, -acc_max_mps2_, 0.0), true};
  }
  return out;
}

}  // namespace sacrwb::env
