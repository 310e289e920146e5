#include "sacrwb/control/aim.h"

#include <algorithm>
#include <cmath>

#include "sacrwb/sim/idm.h"

namespace sacrwb::control {

void AimConfig::visit(config::Visitor& v) {
  v.real("buffer_s", buffer_s, 0.0, 10.0,
         "Safety buffer added on both sides of every reserved window, s.");
  v.real("max_plan_s", max_plan_s, 5.0, 300.0,
         "A plan that does not clear its zones within this time is not requested, s.");
}

std::vector<AimController::Window> AimController::plan(const sim::TrafficView& view,
                                                       int index) const {
  // Earliest entry: free road. Latest exit: behind the leader as if it kept its current speed
  // (a granted leader never slows down: it drives free on its own reservation).
  std::vector<Window> fast = simulate(view, index, false), slow = simulate(view, index, true);
  if (fast.empty() || slow.empty()) return {};
  for (std::size_t k = 0; k < fast.size(); ++k) fast[k].t_out_s = slow[k].t_out_s;
  return fast;
}

std::vector<AimController::Window> AimController::simulate(const sim::TrafficView& view, int index,
                                                           bool behind_leader) const {
  const sim::ScenarioConfig& c = view.config();
  const sim::ObservedVehicle& v = view.vehicles()[index];
  const sim::IdmModel idm({c.idm.a_max_mps2, c.idm.time_headway_s, c.idm.b_comfort_mps2, c.idm.s0_m,
                           c.world.v_max_mps});
  const double dt = c.world.dt_s;
  const auto& zones = view.layout().zones(v.movement);
  std::vector<Window> w;
  for (const auto& z : zones) w.push_back({z.other, -1.0, -1.0});
  double last_end = 0;
  for (const auto& z : zones) last_end = std::max(last_end, z.end_m);
  // Replays the simulator's own integration (IDM), optionally behind the current leader
  // extrapolated at its current speed, and behind every granted vehicle of a movement that
  // merges into the same exit lane once it is on that lane ahead (the world makes it the
  // leader then, and its IDM interaction slows this vehicle behind its windows).
  double d = v.d_m, speed = v.speed_mps, t = view.time_s();
  const sim::Leader leader = view.leader(index);
  double gap = behind_leader ? leader.gap_m : sim::kNoLeaderGap_m;
  const double lead_speed = leader.speed_mps;
  struct MergeLeader {
    double exit_pos_m, speed_mps, length_m;  // exit_pos_m: front's position past the exit start
  };
  std::vector<MergeLeader> merging;
  if (behind_leader)
    for (const auto& [id, r] : granted_) {
      const int k = view.index_of(id);
      if (merge_headway_s_[v.movement][r.movement] <= 0.0 || k < 0) continue;
      const sim::ObservedVehicle& u = view.vehicles()[k];
      merging.push_back(
          {u.pos_m - view.layout().route(u.movement).exit_start_m, u.speed_mps, u.length_m});
    }
  double exit_pos = v.pos_m - view.layout().route(v.movement).exit_start_m;
  while (d < last_end) {
    if (t - view.time_s() > cfg_.max_plan_s) return {};
    double gap_now = gap, speed_ahead = lead_speed;
    for (const MergeLeader& u : merging) {
      const double front = u.exit_pos_m + u.speed_mps * (t - view.time_s());
      const double g = front - u.length_m - exit_pos;
      if (front >= 0.0 && front > exit_pos && g < gap_now) {
        gap_now = g;
        speed_ahead = u.speed_mps;
      }
    }
    const double a = std::clamp(idm.accel(speed, gap_now, speed_ahead), -c.idm.emergency_decel_mps2,
                                c.idm.a_max_mps2);
    double v1 = std::min(std::max(speed + a * dt, 0.0), c.world.v_max_mps);
    const double dist = 0.5 * (speed + v1) * dt;
    if (gap < sim::kNoLeaderGap_m) gap += lead_speed * dt - dist;
    const double prev = d;
    d += dist;
    exit_pos += dist;
    speed = v1;
    t += dt;
    for (std::size_t k = 0; k < zones.size(); ++k) {
      if (prev < zones[k].begin_m && d >= zones[k].begin_m) w[k].t_in_s = t;
      if (prev < zones[k].end_m && d >= zones[k].end_m) w[k].t_out_s = t;
    }
  }
  for (std::size_t k = 0; k < zones.size(); ++k) {
    if (w[k].t_in_s < 0) w[k].t_in_s = view.time_s();  // already inside at the start
    if (w[k].t_out_s < 0) w[k].t_out_s = t;
  }
  return w;
}

bool AimController::fits(sim::MovementId m, const std::vector<Window>& windows) const {
  for (const auto& [id, r] : granted_) {
    for (const Window& w : windows) {
      if (w.other != r.movement) continue;
      const double buffer = cfg_.buffer_s + merge_headway_s_[m][r.movement];
      for (const Window& g : r.windows)
        if (g.other == m && w.t_in_s - buffer < g.t_out_s && g.t_in_s - buffer < w.t_out_s)
          return false;
    }
  }
  return true;
}

bool AimController::try_grant(sim::VehicleId id, sim::MovementId m, std::vector<Window> windows) {
  if (windows.empty() || !fits(m, windows)) return false;
  granted_[id] = {id, m, std::move(windows)};
  return true;
}

void AimController::command(const sim::TrafficView& view, sim::CommandSink& sink) {
  if (!merge_headway_set_) {
    const sim::ScenarioConfig& c = view.config();
    const double headway_s = c.idm.time_headway_s + c.idm.s0_m / c.world.v_max_mps;
    for (int a = 0; a < sim::kNumMovements; ++a)
      for (int b = 0; b < sim::kNumMovements; ++b)
        merge_headway_s_[a][b] =
            a != b && view.layout().route(a).exit_link == view.layout().route(b).exit_link
                ? headway_s
                : 0.0;
    merge_headway_set_ = true;
  }
  const double t = view.time_s();
  const double dt = view.config().world.dt_s;
  const double interval = view.config().world.decision_interval_s;
  // Forget the reservations of vehicles that are gone or past all their windows.
  for (auto it = granted_.begin(); it != granted_.end();) {
    double last = -1;
    for (const Window& w : it->second.windows) last = std::max(last, w.t_out_s);
    if (view.index_of(it->first) < 0 || last + cfg_.buffer_s < t)
      it = granted_.erase(it);
    else
      ++it;
  }
  const bool decision_due = std::fmod(t + 0.5 * dt, interval) < dt;
  rules::for_each_lane(view, sink, [&](int head) {
    const sim::ObservedVehicle& v = view.vehicles()[head];
    if (granted_.count(v.id)) return true;
    const bool just_entered = v.zone_entered_s >= 0 && t - v.zone_entered_s < dt;
    if (!decision_due && !just_entered) return false;
    return try_grant(v.id, v.movement, plan(view, head));
  });
  // Granted vehicles drive on their reservation (for_each_lane gave them plain Free).
  const auto& vs = view.vehicles();
  for (int i = 0; i < static_cast<int>(vs.size()); ++i)
    if (!vs[i].crossed && granted_.count(vs[i].id)) sink.set(i, sim::Command::reserved_pass());
}

}  // namespace sacrwb::control
