#include "sacrwb/env/observation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sacrwb::env {
namespace {

float clip01(double x) { return static_cast<float>(std::clamp(x, 0.0, 1.0)); }

// Time to cover dist_m at the vehicle's speed (at least kManagerMinSpeed_mps), as a feature.
float time_to(double dist_m, double speed_mps) {
  return clip01(dist_m / std::max(speed_mps, kManagerMinSpeed_mps) / kManagerTimeNorm_s);
}

}  // namespace

void ObsConfig::visit(config::Visitor& v) {
  v.real("waiting_norm_s", waiting_norm_s, 1.0, 1e5,
         "T_max: U_S is the mean waiting time divided by this, clipped to 1, s (paper: 300).");
  v.real("occupancy_floor", occupancy_floor, 0.0, 1.0,
         "An occupied U_G block shows max(v / v_max, this), so a stopped car stays visible.");
  v.flag("movement_onehot", movement_onehot,
         "Append 2 floats (GS, GL) for the ego movement (observation grows to 100).");
  v.flag("manager_features", manager_features,
         "Append the learned manager's 53 floats: the ego's grant, progress through the box, "
         "lane head flag and time to its first conflict zone; for each other direction the "
         "nearest vehicle that has not cleared the zone it shares with the ego (distance, "
         "speed, time to the zone, human-driven, granted).");
  v.flag("foe_features", foe_features,
         "Append 77 floats: for each other direction the ego's distance and time to the zone "
         "they share and the two nearest vehicles within 150 m of it (distance, speed, time).");
}

void RewardConfig::visit(config::Visitor& v) {
  v.real("lambda_eff", lambda_eff, 0.0, 1e3, "Weight of the efficiency reward (paper: 1).");
  v.real("lambda_risk", lambda_risk, 0.0, 1e3, "Weight of the risk reward (paper: 3).");
  v.real("lambda_safe", lambda_safe, 0.0, 1e3, "Weight of the conflict reward (paper: 10).");
  v.real("acc_max_mps2", acc_max_mps2, 0.1, 10.0,
         "Action a in [-1, 1] commands acc_max a, m/s^2 (paper: 3).");
  v.real("conflict_progress", conflict_progress, 0.0, 1.0,
         "A conflicting vehicle in the box counts until it has passed this fraction of its path.");
  v.real("outcome_penalty", outcome_penalty, 0.0, 1e3,
         "Outcome credit (not in the paper): subtracted from the last transition of a "
         "controlled vehicle that collides, or stops in the box in training; its terminal "
         "transition waits for the outcome. 0 = the paper.");
  v.real("lambda_delay", lambda_delay, 0.0, 1e3,
         "Weight of the delay reward: distance driven over the interval / (v_max interval) - 1, "
         "the share of the interval lost against free flow (not in the paper; 0 = the paper).");
  v.real("lambda_social", lambda_social, 0.0, 1e3,
         "Weight of the social reward: the delay reward averaged over every vehicle in the "
         "control zone or the box, human drivers included (not in the paper; 0 = the paper).");
  v.real("lambda_override", lambda_override, 0.0, 1e3,
         "Weight of the override penalty: -1 when the safety layer braked the agent against "
         "its proposal during the interval (not in the paper; 0 = the paper).");
  v.real("lambda_near_miss", lambda_near_miss, 0.0, 1e3,
         "Weight of the red team's near-miss reward: 1 - PET / 3 s for the closest pass through "
         "a shared conflict zone the agent took part in over the interval, 1 for a collision "
         "(docs/safety.md; the built-in simulator only; 0 = off).");
  v.real("social_reach_m", social_reach_m, 0.0, 1e4,
         "The social reward counts every vehicle this far before the stop line and in the box, "
         "m; 0 = the control zone (queues beyond it count with a longer reach).");
  v.real("social_scale_veh", social_scale_veh, 0.0, 1e4,
         "0 = the social reward is the mean over the vehicles it counts; above 0, their sum "
         "divided by this many vehicles, so that a longer queue costs more.");
  v.integer("social_tail_steps", social_tail_steps, 0, 100000,
            "0 = an agent's social reward ends when it leaves the box; above 0, its terminal "
            "transition goes on receiving its intersection's social reward, discounted, for "
            "this many decision steps and then the last value for ever in closed form, so that "
            "leaving early does not end the penalty.");
}

void EnvConfig::visit(config::Visitor& v) {
  v.section("obs", obs, "Observation (paper section II-C).");
  v.section("reward", reward, "Reward components and weights.");
  v.section("shield", shield, "Safety shield at decision time (not in the paper).");
  v.integer("episode_steps", episode_steps, 1, 100000000,
            "Decision steps per episode; the end is a truncation (paper: 1000).");
}

ObservationBuilder::ObservationBuilder(const ObsConfig& obs, const RewardConfig& reward,
                                       const sim::ScenarioConfig& scenario,
                                       const sim::Layout& layout)
    : cfg_(obs),
      conflict_progress_(reward.conflict_progress),
      control_distance_m_(scenario.layout.control_distance_m),
      v_max_mps_(scenario.world.v_max_mps),
      layout_(&layout) {
  // Cars that fit in the zone at jam spacing: 2 with the paper's s0 = 10 m.
  const double spacing = scenario.layout.vehicle_length_m + scenario.idm.s0_m;
  q_max_ = std::max(1.0, std::floor(control_distance_m_ / spacing));
}

std::array<sim::MovementId, kDirections> ObservationBuilder::direction_order(sim::MovementId ego) {
  const sim::Movement e = sim::movement_of(ego);
  std::array<sim::MovementId, kDirections> order{};
  order[0] = ego;
  order[1] = sim::movement_id(
      e.approach, e.turn == sim::Turn::kStraight ? sim::Turn::kLeft : sim::Turn::kStraight);
  int k = 2;
  for (int step = 1; step < sim::kNumApproaches; ++step) {
    const auto a = static_cast<sim::Approach>((static_cast<int>(e.approach) + step) % 4);
    order[k++] = sim::movement_id(a, sim::Turn::kStraight);
    order[k++] = sim::movement_id(a, sim::Turn::kLeft);
  }
  return order;
}

TrafficSummary ObservationBuilder::summarize(const sim::TrafficView& view) const {
  TrafficSummary s;
  std::array<double, kDirections> wait_sum{};
  for (const sim::ObservedVehicle& v : view.vehicles()) {
    if (v.movement >= kDirections) continue;
    const int m = v.movement;
    if (v.in_control_zone(control_distance_m_)) {
      ++s.in_zone[m];
      wait_sum[m] += v.waiting_s;
    }
    const double len = layout_->route(m).box_length_m;
    if (v.d_m >= 0 && v.d_m < len) {
      const int b = std::min(kBlocks - 1, static_cast<int>(v.d_m / len * kBlocks));
      const float occ = static_cast<float>(
          std::max(cfg_.occupancy_floor, std::min(1.0, v.speed_mps / v_max_mps_)));
      s.blocks[m][b] = std::max(s.blocks[m][b], occ);
      if (v.d_m < conflict_progress_ * len) s.active_in_box[m] = true;
    }
  }
  for (int m = 0; m < kDirections; ++m)
    s.mean_wait_s[m] = s.in_zone[m] ? wait_sum[m] / s.in_zone[m] : 0.0;
  return s;
}

int obs_dim(const ObsConfig& obs) {
  return kBaseObsDim + (obs.movement_onehot ? 2 : 0) +
         (obs.manager_features ? kManagerFeatures : 0) + (obs.foe_features ? kFoeFeatures : 0);
}

void ObservationBuilder::write(const TrafficSummary& s, const sim::TrafficView& view, int index,
                               const GrantLookup& granted, float* out) const {
  const sim::ObservedVehicle& ego = view.vehicles()[index];
  write(s, ego, out);
  float* p = out + kBaseObsDim + (cfg_.movement_onehot ? 2 : 0);
  if (cfg_.manager_features) {
    write_manager(view, index, granted, p);
    p += kManagerFeatures;
  }
  if (cfg_.foe_features) write_foes(view, index, p);
}

void ObservationBuilder::write_foes(const sim::TrafficView& view, int index, float* out) const {
  const auto& vs = view.vehicles();
  const sim::ObservedVehicle& ego = vs[index];
  const sim::Layout& layout = view.layout();
  const auto order = direction_order(ego.movement);
  for (int i = 1; i < kDirections; ++i) {
    float* f = out + (i - 1) * kFoeFeaturesPerDirection;
    std::fill(f, f + kFoeFeaturesPerDirection, 0.0f);
    const sim::ConflictZone* zone = layout.zone(ego.movement, order[i]);
    if (!zone) continue;
    const double ego_m = std::max(0.0, zone->begin_m - ego.d_m);
    f[0] = 1.0f;
    f[1] = clip01(ego_m / kFoeRange_m);
    f[2] = time_to(ego_m, ego.speed_mps);
    // The nearest two that have not cleared the shared zone, by distance to it.
    std::array<std::pair<double, int>, kFoesPerDirection> nearest;
    nearest.fill({std::numeric_limits<double>::infinity(), -1});
    for (int k = 0; k < static_cast<int>(vs.size()); ++k) {
      const sim::ObservedVehicle& u = vs[k];
      if (u.movement != order[i] || u.d_m >= zone->other_end_m) continue;
      const double dist = std::max(0.0, zone->other_begin_m - u.d_m);
      if (dist > kFoeRange_m || dist >= nearest.back().first) continue;
      nearest.back() = {dist, k};
      std::sort(nearest.begin(), nearest.end());
    }
    for (int j = 0; j < kFoesPerDirection; ++j) {
      if (nearest[j].second < 0) continue;
      const sim::ObservedVehicle& u = vs[nearest[j].second];
      float* g = f + 3 + 4 * j;
      g[0] = 1.0f;
      g[1] = clip01(nearest[j].first / kFoeRange_m);
      g[2] = clip01(u.speed_mps / v_max_mps_);
      g[3] = time_to(nearest[j].first, u.speed_mps);
    }
  }
}

void ObservationBuilder::write_manager(const sim::TrafficView& view, int index,
                                       const GrantLookup& granted, float* out) const {
  const auto& vs = view.vehicles();
  const sim::ObservedVehicle& ego = vs[index];
  const sim::Layout& layout = view.layout();
  auto is_granted = [&](sim::VehicleId id) { return granted && granted(id) ? 1.0f : 0.0f; };
  const auto& zones = layout.zones(ego.movement);
  double first_zone_m = std::numeric_limits<double>::infinity();
  for (const sim::ConflictZone& z : zones) first_zone_m = std::min(first_zone_m, z.begin_m);
  float* p = out;
  *p++ = is_granted(ego.id);
  *p++ = ego.d_m > 0 ? clip01(ego.d_m / layout.route(ego.movement).box_length_m) : 0.0f;
  *p++ = view.lane_head(layout.route(ego.movement).approach_link) == index ? 1.0f : 0.0f;
  *p++ = zones.empty() ? 0.0f : time_to(std::max(0.0, first_zone_m - ego.d_m), ego.speed_mps);
  const auto order = direction_order(ego.movement);
  for (int i = 1; i < kDirections; ++i) {
    float* f = p + (i - 1) * kManagerPerDirection;
    std::fill(f, f + kManagerPerDirection, 0.0f);
    const sim::ConflictZone* zone = nullptr;
    for (const sim::ConflictZone& z : zones)
      if (z.other == order[i]) {
        zone = &z;
        break;
      }
    if (!zone) continue;
    f[0] = 1.0f;
    // The foe nearest to the shared zone among those in the control zone or the box that have
    // not cleared it.
    int nearest = -1;
    double nearest_m = std::numeric_limits<double>::infinity();
    for (int k = 0; k < static_cast<int>(vs.size()); ++k) {
      const sim::ObservedVehicle& u = vs[k];
      if (u.movement != order[i] || u.d_m < -control_distance_m_ || u.d_m >= zone->other_end_m)
        continue;
      const double dist = std::max(0.0, zone->other_begin_m - u.d_m);
      if (dist < nearest_m) {
        nearest_m = dist;
        nearest = k;
      }
    }
    if (nearest < 0) continue;
    const sim::ObservedVehicle& u = vs[nearest];
    f[1] = 1.0f;
    f[2] = clip01(nearest_m / control_distance_m_);
    f[3] = clip01(u.speed_mps / v_max_mps_);
    f[4] = time_to(nearest_m, u.speed_mps);
    f[5] = u.controlled ? 0.0f : 1.0f;
    f[6] = is_granted(u.id);
  }
}

void ObservationBuilder::write(const TrafficSummary& s, const sim::ObservedVehicle& ego,
                               float* out) const {
  const auto order = direction_order(ego.movement);
  float* p = out;
  *p++ = static_cast<float>(std::clamp(-ego.d_m / control_distance_m_, 0.0, 1.0));
  *p++ = static_cast<float>(std::clamp(ego.speed_mps / v_max_mps_, 0.0, 1.0));
  for (int i = 0; i < kDirections; ++i)
    *p++ = static_cast<float>(std::min(1.0, s.mean_wait_s[order[i]] / cfg_.waiting_norm_s));
  for (int i = 0; i < kDirections; ++i)
    *p++ = static_cast<float>(std::min(1.0, s.in_zone[order[i]] / q_max_));
  for (int i = 0; i < kDirections; ++i)
    for (int b = 0; b < kBlocks; ++b) *p++ = s.blocks[order[i]][b];
  if (cfg_.movement_onehot) {
    const bool straight = sim::movement_of(ego.movement).turn == sim::Turn::kStraight;
    *p++ = straight ? 1.0f : 0.0f;
    *p++ = straight ? 0.0f : 1.0f;
  }
}

}  // namespace sacrwb::env
