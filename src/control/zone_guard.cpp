#include "sacrwb/control/zone_guard.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "sacrwb/control/human.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/units.h"
#include "sacrwb/sim/idm.h"
#include "sacrwb/sim/kinematics.h"
#include "sacrwb/sim/stopping.h"

namespace sacrwb::control {
namespace {

constexpr double kNever = std::numeric_limits<double>::infinity();
// A vehicle the layer holds stops this far before its line: the hold's own jam gap.
constexpr double kStopMargin_m = units::kHoldJamGap_m;
// Room below which a braking deceleration is taken with this much room, so it stays finite.
constexpr double kMinBrakeRoom_m = 1e-3;
// A human driver standing at its line this much longer than any driver's reaction time, whose
// rule would let it go but for one controlled vehicle, is waiting for that vehicle.
constexpr double kCycleWait_s = 1.0;
// A human driver whose stopping distance at b comes within this of its line is taken to go on.
constexpr double kCommitSlack_m = 0.05;
// Plan samples this close to a driver's earliest start count as at it (sums of sub-steps).
constexpr double kSampleTie_s = 1e-9;
// A vehicle on a timed slot slows to its cruise speed at this rate (gentler than b_comfort:
// the point is to arrive later without stopping), m/s^2.
constexpr double kSlotDecel_mps2 = 2.0;
// Timed slots' cruise speeds: this far apart, down to this one (slower ones take a 30 m
// approach longer than a queue would), m/s.
constexpr double kSlotSpeedStep_mps = 0.5;
constexpr double kSlotMinSpeed_mps = 1.0;

// The most a vehicle on a timed slot may accelerate before its line: toward its cruise speed,
// reached in one sub-step when it can be, slowing at no more than kSlotDecel_mps2. The layer
// commands this and its plans replay it, so a vehicle keeps to its plan bit for bit.
double slot_accel_mps2(double speed_mps, double cruise_mps, double dt) {
  return std::max(-kSlotDecel_mps2, (cruise_mps - speed_mps) / dt);
}

// One sub-step as the simulator integrates it (sim::ballistic_step): updates the speed and
// returns the distance driven.
double integrate(double& speed, double a, double dt, double v_max) {
  const sim::BallisticStep step = sim::ballistic_step(speed, a, dt, v_max);
  speed = step.speed_mps;
  return step.dist_m;
}

// A vehicle at speed_mps and box coordinate d_m can still stop kStopMargin_m before its line
// braking at b_mps2.
bool can_stop(double speed_mps, double d_m, double b_mps2) {
  return sim::stopping_distance_m(speed_mps, b_mps2) <= std::max(0.0, -d_m - kStopMargin_m);
}

struct Occupancy {
  double enter_s, leave_s;  // absolute times; leave_s may be kNever
};

bool overlaps(double t_in, double t_out, const Occupancy& o, double buffer_s) {
  return t_in - buffer_s < o.leave_s && o.enter_s - buffer_s < t_out;
}

// Where a human driver that is moving on (past its line, or released, or unable to stop) may
// be: at constant speed, or speeding up as IDM does on a free road; standing inside the box,
// for as long as can be seen. nullopt when it is past the zone.
std::optional<Occupancy> moving_occupancy(const sim::ObservedVehicle& h, double begin_m,
                                          double end_m, double now_s, const sim::IdmParams& idm,
                                          double dt, double max_plan_s) {
  if (h.d_m >= end_m) return std::nullopt;
  // Standing: it may stay as long as can be seen (a released driver may not have started).
  if (h.speed_mps < units::kStoppedSpeed_mps) {
    if (h.d_m >= begin_m) return Occupancy{now_s, kNever};
  }
  std::optional<Occupancy> out;
  if (h.speed_mps >= units::kStoppedSpeed_mps)
    out = Occupancy{now_s + std::max(0.0, (begin_m - h.d_m) / h.speed_mps),
                    now_s + (end_m - h.d_m) / h.speed_mps};
  double d = h.d_m, speed = h.speed_mps, t = 0.0, enter = d >= begin_m ? 0.0 : -1.0;
  while (d < end_m && t < max_plan_s) {
    const double a = sim::idm_free(idm, speed);
    d += integrate(speed, a, dt, idm.v0_mps);
    t += dt;
    if (enter < 0 && d >= begin_m) enter = t;
  }
  if (enter >= 0) {
    const double leave = d >= end_m && h.speed_mps >= units::kStoppedSpeed_mps ? now_s + t : kNever;
    const Occupancy free_road{now_s + enter, leave};
    if (!out) return free_road;
    out->enter_s = std::min(out->enter_s, free_road.enter_s);
    out->leave_s = std::max(out->leave_s, free_road.leave_s);
  }
  return out;
}

// When a human driver that is moving on leaves the zone ending at end_m if its leader (gap_m
// ahead at lead_speed_mps) brakes to a stop at decel_mps2 and the driver follows by IDM,
// braking at no more than that; kNever when it stops before leaving.
double leave_behind_braking_leader(const sim::ObservedVehicle& h, double end_m, double gap_m,
                                   double lead_speed_mps, double decel_mps2, double now_s,
                                   const sim::IdmModel& idm, double dt, double max_plan_s) {
  if (h.d_m >= end_m) return now_s;
  double d = h.d_m, speed = h.speed_mps, gap = gap_m, lead = lead_speed_mps;
  for (double t = dt; t <= max_plan_s; t += dt) {
    const double a = std::clamp(idm.accel(speed, gap, lead), -decel_mps2, idm.p.a_max_mps2);
    const double moved = integrate(speed, a, dt, idm.p.v0_mps);
    const double lead_next = std::max(0.0, lead - decel_mps2 * dt);
    gap += 0.5 * (lead + lead_next) * dt - moved;
    lead = lead_next;
    d += moved;
    if (d >= end_m) return now_s + t;
    if (speed <= 0.0 && lead <= 0.0) return kNever;  // both stand: it stays short of the end
  }
  return kNever;
}

bool contains(const std::vector<sim::VehicleId>& ids, sim::VehicleId id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

}  // namespace

ZoneGuard::ZoneGuard(const Reservations& reservations, const GuardConfig& cfg,
                     const HumanConfig& human)
    : res_(reservations), cfg_(cfg), human_(human), rule_(human) {
  human_.validate();
  cfg_.validate();
  if (!(res_.buffer_s >= 0.0))
    throw Error("ZoneGuard: buffer_s must be >= 0, got " + std::to_string(res_.buffer_s));
  if (!(res_.max_plan_s > 0.0))
    throw Error("ZoneGuard: max_plan_s must be > 0, got " + std::to_string(res_.max_plan_s));
}

void ZoneGuard::set_merge_headways(const sim::TrafficView& view) {
  if (merge_headway_set_) return;
  const sim::ScenarioConfig& c = view.config();
  const double headway_s = c.idm.time_headway_s + c.idm.s0_m / c.world.v_max_mps;
  for (int a = 0; a < sim::kNumMovements; ++a)
    for (int b = 0; b < sim::kNumMovements; ++b)
      merge_headway_s_[a][b] =
          a != b && view.layout().route(a).exit_link == view.layout().route(b).exit_link ? headway_s
                                                                                         : 0.0;
  merge_headway_set_ = true;
}

std::vector<ZoneGuard::Sample> ZoneGuard::simulate(const sim::TrafficView& view, int index,
                                                   bool behind_leader, double cruise_mps) const {
  const sim::ScenarioConfig& c = view.config();
  const sim::ObservedVehicle& v = view.vehicles()[index];
  const sim::IdmModel idm(sim::idm_params(c));
  const double dt = c.world.dt_s;
  double last_end = 0;
  for (const auto& z : view.layout().zones(v.movement)) last_end = std::max(last_end, z.end_m);
  // Replays the simulator's own integration (IDM), optionally behind the current leader
  // extrapolated at its current speed, and behind every granted vehicle of a movement that
  // merges into the same exit lane once it is on that lane ahead (the world makes it the
  // leader then, and its IDM interaction slows this vehicle behind its windows); likewise
  // behind every other vehicle already in the box bound for that lane (a human driver holds
  // no grant, and one that merged ahead slowed a granted vehicle past its window on a grid).
  // On a network every such vehicle may meet the next road's queue once on the exit: it brakes
  // there at the emergency rate, as the leader does.
  double d = v.d_m, speed = v.speed_mps, t = view.time_s();
  const sim::Leader leader = view.leader(index);
  double gap = behind_leader ? leader.gap_m : sim::kNoLeaderGap_m;
  double lead_speed = leader.speed_mps;
  // Where the exit leads to another intersection (a network), traffic there may slow the
  // leader down, hard when a merge on the weaving section comes close: the slow plan has it
  // brake to a stop at the emergency rate (the comfortable rate still let a 4 x 4 grid at high
  // demand collide).
  const double lead_decel_mps2 =
      std::isfinite(view.exit_space_m(index)) ? c.idm.emergency_decel_mps2 : 0.0;
  // A granted vehicle ahead moves no faster than its own slow track (its plan's lower bound):
  // how far it is from where it is now, elapsed_s from now, and its speed then; past the
  // track's end at its last speed. nullptr: no track, its current speed. The leader on this
  // vehicle's own lane is followed along its track with timed slots only (without, it drives
  // free on its reservation); a vehicle merging into the exit lane always is: one granted
  // from a crawl, taken at its current speed, reached the exit behind this one in the plan,
  // ahead of it on the road (a 4 x 4 grid at 1.25 x high demand, every vehicle automated).
  const double now_s = view.time_s();
  auto track_of = [&](sim::VehicleId id, bool merging) -> const std::vector<Sample>* {
    if (!res_.slots && !merging) return nullptr;
    const auto it = s_.granted.find(id);
    return it == s_.granted.end() || it->second.slow.empty() ? nullptr : &it->second.slow;
  };
  auto along = [&](const std::vector<Sample>& track, double d_now_m, double elapsed_s) {
    const double at_s = now_s + elapsed_s;
    const auto k =
        static_cast<std::size_t>(std::max(0.0, std::floor((at_s - track.front().t_s) / dt + 0.5)));
    if (k < track.size()) return std::make_pair(track[k].d_m - d_now_m, track[k].v_mps);
    const Sample& last = track.back();
    return std::make_pair(last.d_m - d_now_m + last.v_mps * (at_s - last.t_s), last.v_mps);
  };
  const std::vector<Sample>* lead_track = nullptr;
  double lead_d = 0.0;
  if (behind_leader && leader.id != sim::kNoVehicle) {
    lead_track = track_of(leader.id, false);
    const int li = view.index_of(leader.id);
    if (li < 0) lead_track = nullptr;
    if (lead_track) lead_d = view.vehicles()[li].d_m;
    // Beyond the box (a network) traffic may stop the leader: braking, as below.
    if (lead_decel_mps2 > 0.0) lead_track = nullptr;
  }
  const double gap0 = gap;
  if (lead_track) {
    const auto [moved, at_speed] = along(*lead_track, lead_d, 0.0);
    gap = gap0 + moved;
    lead_speed = at_speed;
  }
  struct MergeLeader {
    double exit_pos_m, speed_mps, length_m;  // exit_pos_m: front's position past the exit start
    const std::vector<Sample>* track;        // its slow track (timed slots), or nullptr
    double d_m;                              // its box coordinate now
    double decel_mps2 = 0.0;                 // braking on the exit at this rate (a network)
  };
  std::vector<MergeLeader> merging;
  if (behind_leader)
    for (const auto& [id, r] : s_.granted) {
      const int k = view.index_of(id);
      if (merge_headway_s_[v.movement][r.movement] <= 0.0 || k < 0) continue;
      const sim::ObservedVehicle& u = view.vehicles()[k];
      merging.push_back({u.pos_m - view.layout().route(u.movement).exit_start_m, u.speed_mps,
                         u.length_m, track_of(id, true), u.d_m, lead_decel_mps2});
    }
  if (behind_leader)
    for (int k = 0; k < static_cast<int>(view.vehicles().size()); ++k) {
      const sim::ObservedVehicle& u = view.vehicles()[k];
      if (k == index || !u.in_box || u.movement == v.movement || s_.granted.count(u.id) > 0 ||
          view.layout().route(u.movement).exit_link != view.layout().route(v.movement).exit_link)
        continue;
      merging.push_back({u.pos_m - view.layout().route(u.movement).exit_start_m, u.speed_mps,
                         u.length_m, nullptr, u.d_m, lead_decel_mps2});
    }
  double driven = 0.0;  // by this vehicle, from now
  double exit_pos = v.pos_m - view.layout().route(v.movement).exit_start_m;
  std::vector<Sample> out{{t, d, speed, v.acc_mps2}};
  while (d < last_end) {
    if (t - view.time_s() > res_.max_plan_s) return {};
    double gap_now = gap, speed_ahead = lead_speed;
    for (const MergeLeader& u : merging) {
      const double tau = t - view.time_s();
      double front = u.exit_pos_m + u.speed_mps * tau, u_speed = u.speed_mps;
      // It drives on through the box and may meet traffic only past the exit's start: it brakes
      // from there.
      const double to_exit_s = u.exit_pos_m >= 0.0 ? 0.0
                               : u.speed_mps > 0.0 ? -u.exit_pos_m / u.speed_mps
                                                   : std::numeric_limits<double>::infinity();
      if (u.decel_mps2 > 0.0 && tau > to_exit_s) {
        const double exit_front = std::max(0.0, u.exit_pos_m);
        const double run_s = std::min(tau - to_exit_s, u.speed_mps / u.decel_mps2);
        front = exit_front + u.speed_mps * run_s - 0.5 * u.decel_mps2 * run_s * run_s;
        u_speed = u.speed_mps - u.decel_mps2 * run_s;
      }
      if (u.track) {
        // Along its own slow track, and past the track's end braking as above.
        const Sample& last = u.track->back();
        const double end_s = last.t_s - now_s;
        if (u.decel_mps2 > 0.0 && tau > end_s) {
          const double run_s = std::min(tau - end_s, last.v_mps / u.decel_mps2);
          front = u.exit_pos_m + (last.d_m - u.d_m) + last.v_mps * run_s -
                  0.5 * u.decel_mps2 * run_s * run_s;
          u_speed = last.v_mps - u.decel_mps2 * run_s;
        } else {
          const auto [moved, at_speed] = along(*u.track, u.d_m, t - now_s);
          front = u.exit_pos_m + moved;
          u_speed = at_speed;
        }
      }
      const double g = front - u.length_m - exit_pos;
      if (front >= 0.0 && front > exit_pos && g < gap_now) {
        gap_now = g;
        speed_ahead = u_speed;
      }
    }
    double a = idm.accel(speed, gap_now, speed_ahead);
    if (cruise_mps >= 0.0 && d < 0.0) a = std::min(a, slot_accel_mps2(speed, cruise_mps, dt));
    a = std::clamp(a, -c.idm.emergency_decel_mps2, c.idm.a_max_mps2);
    const double v0 = speed;
    const double dist = integrate(speed, a, dt, c.world.v_max_mps);
    driven += dist;
    if (lead_track) {
      const auto [moved, at_speed] = along(*lead_track, lead_d, t + dt - now_s);
      gap = gap0 + moved - driven;
      lead_speed = at_speed;
    } else if (gap < sim::kNoLeaderGap_m) {
      const double lead_next = std::max(0.0, lead_speed - lead_decel_mps2 * dt);
      gap += 0.5 * (lead_speed + lead_next) * dt - dist;
      lead_speed = lead_next;
    }
    d += dist;
    exit_pos += dist;
    t += dt;
    out.push_back({t, d, speed, (speed - v0) / dt});
  }
  return out;
}

ZoneGuard::Plan ZoneGuard::plan(const sim::TrafficView& view, int index, double cruise_mps) const {
  // Earliest entry: free road. Latest exit: behind the leader as if it kept its current speed
  // (a granted leader never slows down: it drives free on its own reservation), or, with timed
  // slots, along the leader's own slow track (simulate).
  Plan p;
  p.fast = simulate(view, index, false, cruise_mps);
  p.slow = simulate(view, index, true, cruise_mps);
  if (p.fast.empty() || p.slow.empty()) return {};
  const auto& zones = view.layout().zones(view.vehicles()[index].movement);
  const double now = view.time_s();
  auto first_reach = [](const std::vector<Sample>& track, double at_m) {
    for (std::size_t k = 1; k < track.size(); ++k)
      if (track[k - 1].d_m < at_m && track[k].d_m >= at_m) return track[k].t_s;
    return -1.0;
  };
  for (const auto& z : zones) {
    double t_in = first_reach(p.fast, z.begin_m), t_out = first_reach(p.slow, z.end_m);
    if (t_in < 0) t_in = now;  // already inside at the start
    if (t_out < 0) t_out = p.slow.back().t_s;
    p.windows.push_back({z.other, t_in, t_out});
  }
  return p;
}

bool ZoneGuard::fits(sim::MovementId m, const std::vector<Window>& windows) const {
  for (const auto& [id, r] : s_.granted) {
    for (const Window& w : windows) {
      if (w.other != r.movement) continue;
      const double buffer = res_.buffer_s + merge_headway_s_[m][r.movement];
      for (const Window& g : r.windows) {
        if (g.other != m) continue;
        if (w.t_in_s - buffer < g.t_out_s && g.t_in_s - buffer < w.t_out_s) return false;
        // Merging into the exit lane ahead of a vehicle granted before: its plan did not
        // count on a leader there.
        if (res_.slots && merge_headway_s_[m][r.movement] > 0.0 && w.t_in_s < g.t_in_s)
          return false;
      }
    }
  }
  return true;
}

bool ZoneGuard::try_grant(sim::VehicleId id, sim::MovementId m, std::vector<Window> windows) {
  if (windows.empty() || !fits(m, windows)) return false;
  s_.granted[id] = {m, std::move(windows), false, -1.0, {}};
  ++s_.counts.grants;
  return true;
}

std::vector<sim::VehicleId> ZoneGuard::humans_in_the_way(const sim::TrafficView& view, int index,
                                                         const Plan& p) const {
  std::vector<sim::VehicleId> out;
  const auto& vs = view.vehicles();
  const sim::ObservedVehicle& c = vs[index];
  const sim::ScenarioConfig& sc = view.config();
  const sim::IdmParams idm = sim::idm_params(sc);
  const double b = sc.idm.b_comfort_mps2, dt = sc.world.dt_s, now = view.time_s();
  const sim::IdmModel model(idm);
  const double control = sc.layout.control_distance_m;
  const DriverTraits bold = human_.most_aggressive();
  const auto waived_it = s_.waited_for.find(c.id);
  const auto& zones = view.layout().zones(c.movement);

  // Whether the human driver at `hi` is kept from going at a sample of c's plan by c itself,
  // by the human rule (control/human.cpp): c inside the box short of clearing the zone; c
  // stopped at its line earlier, or first by a rule that needs no coin; c moving, not braking
  // (or unable to stop), and due at the zone within the boldest driver's critical gap.
  auto gated = [&](const Sample& s, const sim::ConflictZone& z, int hi) {
    if (s.d_m >= 0.0) return s.d_m < z.end_m;
    if (c.stopped_at_line_s >= 0.0) {
      if (vs[hi].stopped_at_line_s < 0.0) return true;  // it will stop later than c did
      return HumanController::priority_without_coin(view, index, hi) == 1;
    }
    if (s.v_mps < human_rule::kMovingSpeed_mps) return false;
    const bool cannot_stop =
        sim::cannot_stop_before_line(s.v_mps, -s.d_m, b, human_rule::kFoeMinToLine_m);
    const bool braking = s.a_mps2 < -human_.braking_decel_mps2;
    if (braking && !cannot_stop) return false;
    return (z.begin_m - s.d_m) / s.v_mps < bold.critical_gap_s;
  };

  // A human driver ahead on c's own path, not yet out of the box, may stop there (yielding, or
  // behind its own leader) and hold c behind its windows.
  const sim::Leader lead = view.leader(index);
  if (const int li = view.index_of(lead.id); li >= 0 && !vs[li].controlled && !vs[li].left_box)
    out.push_back(lead.id);

  for (std::size_t k = 0; k < zones.size(); ++k) {
    const sim::ConflictZone& z = zones[k];
    const Window& w = p.windows[k];
    // A driver merging into c's exit lane just ahead of it slows c behind its windows, as a
    // controlled one would: the same headway applies.
    const double buffer_s = cfg_.human_buffer_s + merge_headway_s_[c.movement][z.other];
    for (int hi = 0; hi < static_cast<int>(vs.size()); ++hi) {
      const sim::ObservedVehicle& h = vs[hi];
      if (h.controlled || h.movement != z.other || h.d_m >= z.other_end_m || contains(out, h.id))
        continue;
      if (waived_it != s_.waited_for.end() && contains(waived_it->second, h.id)) continue;
      const bool released =
          h.in_control_zone(control) && h.command.kind == sim::Command::Kind::kFree;
      // A driver held again after it set off may be too close to stop (the hold brakes at
      // no more than b): it goes on. Exact distance here, no floor.
      const bool committed =
          !h.crossed && sim::stopping_distance_m(h.speed_mps, b) + kCommitSlack_m > -h.d_m;
      if (h.crossed || released || committed) {
        auto occ =
            moving_occupancy(h, z.other_begin_m, z.other_end_m, now, idm, dt, res_.max_plan_s);
        // Where its exit leads to another intersection (a network), the queue there may stop
        // its leader, and it behind, in the zone: the slow track of a controlled plan's
        // leader (simulate) for a driver, too.
        if (occ && occ->leave_s < kNever && std::isfinite(view.exit_space_m(hi))) {
          const sim::Leader ahead = view.leader(hi);
          if (ahead.gap_m < sim::kNoLeaderGap_m)
            occ->leave_s = std::max(
                occ->leave_s, leave_behind_braking_leader(
                                  h, z.other_end_m, ahead.gap_m, ahead.speed_mps,
                                  sc.idm.emergency_decel_mps2, now, model, dt, res_.max_plan_s));
        }
        if (occ && overlaps(w.t_in_s, w.t_out_s, *occ, buffer_s)) out.push_back(h.id);
        continue;
      }
      // Held before its line: it goes no sooner than it stands there for the shortest reaction
      // time, and it needs at least the time to reach the zone from a standstill at a_max.
      const bool at_line = h.stopped_at_line_s >= 0.0;
      const double earliest_go =
          at_line ? std::max(now, h.stopped_at_line_s + bold.reaction_s)
                  : now + std::max(0.0, -h.d_m - sc.world.at_line_m) / sc.world.v_max_mps +
                        bold.reaction_s;
      const double from_m = at_line ? h.d_m : 0.0;
      const double travel_s =
          std::sqrt(2.0 * std::max(0.0, z.other_begin_m - from_m) / idm.a_max_mps2);
      const double latest_harmless_go = w.t_out_s + buffer_s - travel_s;
      if (earliest_go >= latest_harmless_go) continue;
      bool free_to_go = false;
      for (const auto* track : {&p.fast, &p.slow}) {
        for (const Sample& s : *track) {
          if (s.t_s < earliest_go - kSampleTie_s) continue;
          // Once c has cleared the zone (on this track) a driver going is no conflict of c's.
          if (s.t_s >= latest_harmless_go || s.d_m >= z.end_m) break;
          if (!gated(s, z, hi)) {
            free_to_go = true;
            break;
          }
        }
        if (free_to_go) break;
      }
      if (free_to_go) out.push_back(h.id);
    }
  }
  return out;
}

bool ZoneGuard::request(const sim::TrafficView& view, int index) {
  set_merge_headways(view);
  // A plan cannot foresee a merge on the next road's weaving section: wait until the vehicle
  // bound for the same lane from another lane has merged.
  if (view.merge_pending(index)) return false;
  if (!s_.ordering.deferred.empty() && is_deferred(view.vehicles()[index].id)) return false;
  ++s_.counts.requests;
  const sim::ObservedVehicle& v = view.vehicles()[index];
  Plan p = plan(view, index);
  if (p.windows.empty() || !fits(v.movement, p.windows)) return false;
  std::vector<sim::VehicleId> in_way = humans_in_the_way(view, index, p);
  if (!in_way.empty()) {
    s_.blocked_by[v.id] = std::move(in_way);
    return false;
  }
  grant(view, index, std::move(p), -1.0);
  return true;
}

void ZoneGuard::grant(const sim::TrafficView& view, int index, Plan p, double cruise_mps) {
  const sim::ObservedVehicle& v = view.vehicles()[index];
  s_.blocked_by.erase(v.id);
  const double b = view.config().idm.b_comfort_mps2;
  double first_in = p.windows.front().t_in_s, last_out = p.windows.front().t_out_s;
  for (const Window& w : p.windows) {
    first_in = std::min(first_in, w.t_in_s);
    last_out = std::max(last_out, w.t_out_s);
  }
  s_.counts.granted_speed_mps += v.speed_mps;
  s_.counts.granted_span_s += last_out - first_in;
  s_.granted[v.id] = {v.movement, std::move(p.windows), !can_stop(v.speed_mps, v.d_m, b),
                      cruise_mps, std::move(p.slow)};
  ++s_.counts.grants;
}

bool ZoneGuard::request_slot(const sim::TrafficView& view, int index) {
  if (request(view, index)) return true;
  if (view.merge_pending(index) || is_deferred(view.vehicles()[index].id)) return false;
  const sim::ObservedVehicle& v = view.vehicles()[index];
  // Only a vehicle that can still slow to its slot: one past its last point of stopping is
  // the layer's to handle, as today.
  if (!can_stop(v.speed_mps, v.d_m, view.config().idm.b_comfort_mps2)) return false;
  return grant_fastest_slot(view, index, kSlotMinSpeed_mps);
}

bool ZoneGuard::grant_fastest_slot(const sim::TrafficView& view, int index, double floor_mps) {
  const sim::ObservedVehicle& v = view.vehicles()[index];
  const double top = std::floor(v.speed_mps / kSlotSpeedStep_mps) * kSlotSpeedStep_mps;
  for (double cruise = top; cruise >= floor_mps - 1e-9; cruise -= kSlotSpeedStep_mps) {
    if (cruise >= v.speed_mps) continue;  // no slower than now: the plain request
    Plan p = plan(view, index, cruise);
    if (p.windows.empty() || !fits(v.movement, p.windows)) continue;
    if (!humans_in_the_way(view, index, p).empty()) continue;
    grant(view, index, std::move(p), cruise);
    ++s_.counts.slots;
    return true;
  }
  return false;
}

bool ZoneGuard::improve_slot(const sim::TrafficView& view, int index) {
  const sim::ObservedVehicle& v = view.vehicles()[index];
  auto it = s_.granted.find(v.id);
  if (it == s_.granted.end() || it->second.committed || it->second.cruise_mps < 0.0) return false;
  const Reservation kept = it->second;
  s_.granted.erase(it);
  const Counts before = s_.counts;
  if (request(view, index) ||
      grant_fastest_slot(view, index, kept.cruise_mps + kSlotSpeedStep_mps)) {
    // A re-grant, not a new one: the counts keep the first grant (and count the request).
    const std::int64_t requests = s_.counts.requests;
    s_.counts = before;
    s_.counts.requests = requests;
    ++s_.counts.slot_upgrades;
    return true;
  }
  s_.granted[v.id] = kept;
  return false;
}

int ZoneGuard::ask_ahead(const sim::TrafficView& view) {
  int granted = 0;
  for (int h : heads_in_order(view)) granted += request(view, h) ? 1 : 0;
  return granted;
}

bool ZoneGuard::is_deferred(sim::VehicleId id) const { return contains(s_.ordering.deferred, id); }

std::vector<int> ZoneGuard::heads_in_order(const sim::TrafficView& view) const {
  const double control = view.config().layout.control_distance_m;
  std::vector<int> heads;
  for (int link : view.layout().controlled_approach_links()) {
    const int h = view.lane_head(link);
    if (h < 0) continue;
    const sim::ObservedVehicle& v = view.vehicles()[h];
    if (!v.controlled || v.movement >= sim::kNumControlledMovements ||
        !v.in_control_zone(control) || is_granted(v.id))
      continue;
    heads.push_back(h);
  }
  if (s_.ordering.first.empty()) return heads;
  // Stable: the listed heads in the list's order, then the rest as they were.
  auto rank = [&](int h) {
    const auto& first = s_.ordering.first;
    const auto it = std::find(first.begin(), first.end(), view.vehicles()[h].id);
    return static_cast<std::size_t>(it - first.begin());
  };
  std::stable_sort(heads.begin(), heads.end(), [&](int a, int b) { return rank(a) < rank(b); });
  return heads;
}

void ZoneGuard::forget_finished(const sim::TrafficView& view) {
  const double t = view.time_s();
  for (auto it = s_.granted.begin(); it != s_.granted.end();) {
    double last = -1;
    for (const Window& w : it->second.windows) last = std::max(last, w.t_out_s);
    if (view.index_of(it->first) < 0 || last + res_.buffer_s < t)
      it = s_.granted.erase(it);
    else
      ++it;
  }
  const auto& vs = view.vehicles();
  auto gone = [&](sim::VehicleId id) {
    const int i = view.index_of(id);
    return i < 0 || vs[i].crossed;
  };
  // A waiver holds while every driver in it still stands held at its line: one that has set
  // off was not waiting for the vehicle after all (after a standstill its own rule may let it
  // go once the box moves again), and a request that still left it out would ignore a driver
  // on its way into the zones.
  auto set_off = [&](sim::VehicleId id) {
    const int i = view.index_of(id);
    return i >= 0 && (vs[i].crossed || vs[i].command.kind != sim::Command::Kind::kHold ||
                      vs[i].speed_mps >= units::kStoppedSpeed_mps);
  };
  for (auto it = s_.waited_for.begin(); it != s_.waited_for.end();) {
    if (gone(it->first) || std::any_of(it->second.begin(), it->second.end(), set_off))
      it = s_.waited_for.erase(it);
    else
      ++it;
  }
  for (auto it = s_.blocked_by.begin(); it != s_.blocked_by.end();)
    it = gone(it->first) ? s_.blocked_by.erase(it) : std::next(it);
}

void ZoneGuard::break_cycles(const sim::TrafficView& view) {
  const auto& vs = view.vehicles();
  const double now = view.time_s();
  // One at a time: a vehicle let go for a waiting human crosses before the next is.
  if (!s_.waited_for.empty()) return;
  const DriverTraits cautious = human_.most_cautious();
  const double control = view.config().layout.control_distance_m;
  // Standing at its line, held by its own rule this sub-step (the 'human' model has run), for
  // longer than any driver's reaction time.
  auto standing = [&](const sim::ObservedVehicle& h) {
    return h.command.kind == sim::Command::Kind::kHold && h.stopped_at_line_s >= 0 && !h.crossed &&
           h.speed_mps < units::kStoppedSpeed_mps &&
           now - h.stopped_at_line_s >= cautious.reaction_s + kCycleWait_s;
  };
  // Nothing moves: the box is empty and every lane head in the control zone stands. Human
  // drivers alone always have one who may go (stop times, right before left, the coin), so
  // a standstill like this one is the held controlled vehicles' doing.
  bool frozen = true;
  for (const auto& v : vs)
    if (v.crossed && !v.left_box) frozen = false;
  for (int link : view.layout().controlled_approach_links()) {
    const int h = view.lane_head(link);
    if (h >= 0 && vs[h].in_control_zone(control) && vs[h].speed_mps >= units::kStoppedSpeed_mps)
      frozen = false;
  }
  for (const auto& [cid, humans] : s_.blocked_by) {
    const int ci = view.index_of(cid);
    if (ci < 0) continue;
    const sim::ObservedVehicle& c = vs[ci];
    if (c.stopped_at_line_s < 0 || c.speed_mps >= units::kStoppedSpeed_mps) continue;
    if (c.stopped_for_s < kCycleWait_s) continue;
    std::vector<sim::VehicleId> waiting;
    for (sim::VehicleId hid : humans) {
      const int hi = view.index_of(hid);
      // A driver held for room beyond the box (a network's queue) waits for that, not for c.
      if (hi < 0 || !standing(vs[hi]) || !rules::exit_room(view, hi)) break;
      // With c left out, even the most cautious driver would go (ties with anyone else that
      // only the coin breaks count against it): c is what it waits for. In a standstill, c is
      // what they all wait for, directly or through one another; but not a driver the rule
      // puts before c without the coin (it stopped first): that one waits for another held
      // vehicle and goes once that one has, c or no c.
      HumanController::Judgement j{cautious, cid, HumanController::Judgement::CoinTie::kFoeFirst};
      const bool before_c = HumanController::priority_without_coin(view, ci, hi) == 0;
      if ((!frozen || before_c) && !rule_.may_enter(view, hi, j)) break;
      waiting.push_back(hid);
    }
    if (waiting.size() != humans.size() || waiting.empty()) continue;
    s_.waited_for[cid] = std::move(waiting);
    ++s_.counts.cycle_breaks;
    return;
  }
}

std::int64_t ZoneGuard::take_braked() {
  const auto n = static_cast<std::int64_t>(s_.braked.size());
  s_.braked.clear();
  return n;
}

void ZoneGuard::apply(const sim::TrafficView& view, sim::CommandSink& sink) {
  set_merge_headways(view);
  forget_finished(view);
  break_cycles(view);
  const sim::ScenarioConfig& sc = view.config();
  const double control = sc.layout.control_distance_m;
  const double b = sc.idm.b_comfort_mps2, dt = sc.world.dt_s;
  const sim::IdmModel idm(sim::idm_params(sc));
  const auto& vs = view.vehicles();
  bool humans = false;
  for (const auto& v : vs) humans = humans || !v.controlled;
  sim::CommandSink mine = sink.with(sim::CommandSink::Accept::kControlled);
  // The fastest the vehicle may go this sub-step under its command (the world applies no
  // more: a leader only lowers it).
  auto upper_accel = [&](const sim::ObservedVehicle& v) {
    double a = sim::idm_free(idm.p, v.speed_mps);
    if (v.command.kind == sim::Command::Kind::kHold)
      a = sim::hold_accel_mps2(idm, v.speed_mps, v.d_m);
    else if (v.command.kind == sim::Command::Kind::kAccel)
      a = std::min(a, v.command.acc_mps2);
    return std::clamp(a, -sc.idm.emergency_decel_mps2, sc.idm.a_max_mps2);
  };
  auto commits_next_step = [&](const sim::ObservedVehicle& v, double a) {
    double speed = v.speed_mps;
    const double d1 = v.d_m + integrate(speed, a, dt, sc.world.v_max_mps);
    return d1 >= 0.0 || !can_stop(speed, d1, b);
  };
  // Brakes to a stop before the line: the hold when it does that, else the constant
  // deceleration that stops the front kStopMargin_m before the line.
  auto brake = [&](int i) {
    const sim::ObservedVehicle& v = vs[i];
    if (!contains(s_.braked, v.id)) s_.braked.push_back(v.id);
    const double hold_a = sim::hold_accel_mps2(idm, v.speed_mps, v.d_m);
    if (!commits_next_step(v,
                           std::clamp(hold_a, -sc.idm.emergency_decel_mps2, sc.idm.a_max_mps2))) {
      mine.set(i, sim::Command::hold());
      return;
    }
    const double room = std::max(-v.d_m - kStopMargin_m, kMinBrakeRoom_m);
    mine.set(i, sim::Command::accel(-sim::stopping_decel_mps2(v.speed_mps, room, kMinBrakeRoom_m)));
  };

  for (int i = 0; i < static_cast<int>(vs.size()); ++i) {
    const sim::ObservedVehicle& v = vs[i];
    if (!v.controlled || v.movement >= sim::kNumControlledMovements) continue;
    auto it = s_.granted.find(v.id);
    if (v.crossed) {
      // Through the box on its reservation, whatever its controller says now.
      if (it != s_.granted.end()) mine.set(i, sim::Command::reserved_pass());
      continue;
    }
    if (!v.in_control_zone(control)) continue;
    if (it != s_.granted.end()) {
      Reservation& r = it->second;
      if (!r.committed && !can_stop(v.speed_mps, v.d_m, b)) r.committed = true;
      if (!r.committed && humans) {
        const Plan p = plan(view, i, r.cruise_mps);
        std::vector<sim::VehicleId> in_way =
            p.windows.empty() ? std::vector<sim::VehicleId>{} : humans_in_the_way(view, i, p);
        if (!in_way.empty()) {
          s_.granted.erase(it);
          s_.blocked_by[v.id] = std::move(in_way);
          ++s_.counts.withdrawn;
          brake(i);
          continue;
        }
      }
      if (r.cruise_mps >= 0.0 && v.d_m < 0.0)
        mine.set(
            i, {sim::Command::Kind::kAccel, true, slot_accel_mps2(v.speed_mps, r.cruise_mps, dt)});
      else
        mine.set(i, sim::Command::reserved_pass());
      continue;
    }
    if (!commits_next_step(v, upper_accel(v))) continue;
    if (!s_.ordering.deferred.empty() && is_deferred(v.id) && can_stop(v.speed_mps, v.d_m, b)) {
      brake(i);
      ++s_.counts.holds;
      continue;
    }
    const bool head = view.lane_head(view.layout().route(v.movement).approach_link) == i;
    if (head && request(view, i)) {
      mine.set(i, sim::Command::reserved_pass());
      continue;
    }
    if (!can_stop(v.speed_mps, v.d_m, b)) {
      // Past its last point of stopping without a reservation (placed there, or the layer
      // started late): it goes on, and its plan is a reservation the others respect.
      const Plan p = plan(view, i);
      s_.granted[v.id] = {v.movement, p.windows, true, -1.0, {}};
      ++s_.counts.forced;
      mine.set(i, sim::Command::reserved_pass());
      continue;
    }
    brake(i);
    ++s_.counts.holds;
  }
}

}  // namespace sacrwb::control
