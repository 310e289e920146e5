// The stages of one World sub-step, in the order substep() runs them.
#include <algorithm>
#include <cmath>

#include "sacrwb/core/units.h"
#include "sacrwb/sim/kinematics.h"
#include "sacrwb/sim/progress.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::sim {
namespace {

constexpr double kLeaderLookahead_m = 150.0;  // beyond this a leader does not affect IDM
// Marks a vehicle that left this intersection (an exit or a hand-over) among the removals.
constexpr auto kLeft = static_cast<RemovalReason>(255);

}  // namespace

void World::substep(CommandSource& source) {
  stage_insert();
  stage_observe();
  CommandSink sink(s_.vehicles);
  source.command(*this, sink);
  stage_integrate();
  stage_detect_collisions();
  stage_advance();
  stage_record();
}

// ---- insert: arrivals join their lane's backlog; a lane's first waiting vehicle enters when
// the lane start has at least the jam distance free.
void World::stage_insert() {
  auto& arrivals = arrivals_scratch_;
  arrivals.clear();
  s_.demand.generate(s_.time_s, arrivals);
  for (const auto& a : arrivals) {
    s_.backlog[layout_->route(a.movement).approach_link].push_back({a.time_s, a.movement});
    ++s_.backlogged;
    s_.metrics.record_arrival(a.movement, a.time_s);
  }
  if (s_.backlogged == 0) return;

  const int approach_links = kNumApproaches * layout_->lanes_per_road();
  for (int link = 0; link < approach_links; ++link) {
    auto& queue = s_.backlog[link];
    if (queue.empty()) continue;
    const auto& members = s_.link_members[link];
    double gap = kNoLeaderGap_m, v_leader = 0;
    if (!members.empty()) {
      const Vehicle& u = s_.vehicles[s_.index_of_id[members.back()]];
      gap = u.pos_m - u.length_m;  // approach links start at route position 0
      v_leader = u.speed_mps;
    }
    if (gap < idm_.p.s0_m) continue;
    const double speed = insertion_speed_mps(idm_, gap, v_leader);

    const Pending p = queue.front();
    queue.pop_front();
    --s_.backlogged;
    Vehicle v;
    v.id = s_.next_id++;
    v.movement = p.movement;
    v.link = link;
    v.pos_m = 0.0;
    v.d_m = -layout_->route(p.movement).box_entry_m;
    v.speed_mps = speed;
    v.length_m = cfg_.layout.vehicle_length_m;
    v.width_m = cfg_.layout.vehicle_width_m;
    v.scheduled_s = p.scheduled_s;
    v.inserted_s = s_.time_s;
    v.controlled = cfg_.world.rv_rate >= 1.0 || s_.rng.bernoulli(cfg_.world.rv_rate);
    v.tiebreak = s_.rng.uniform();
    s_.index_of_id.push_back(static_cast<std::int32_t>(s_.vehicles.size()));
    s_.vehicles.push_back(v);
    add_to_link(link, v.id);
    s_.events.inserted.push_back({s_.time_s, v.id, v.movement});
    ++s_.metrics.inserted;
  }
}

// ---- observe: leaders along each route, and the conflict zone each in-box vehicle yields at.
void World::stage_observe() {
  rebuild_occupants();
  remote_leaders_.clear();
  if (s_.vehicles.empty()) return;  // an idle intersection of a network costs next to nothing
  if (node_links_) {
    // Vehicles in the box, granted, or on the weaving section, by the lane they will take.
    committed_.fill(0);
    merging_lanes_.fill(0);
    for (const Vehicle& v : s_.vehicles) {
      if (!(v.crossed || v.command.reserved) || !transfer_[v.movement] || v.trip.next_lane < 0)
        continue;
      const int k = exit_slot_[v.movement] + v.trip.next_lane;
      ++committed_[k];
      merging_lanes_[k] |= exit_lane_bit_[v.movement];
    }
  }
  for (std::uint64_t links = s_.occupied_links; links != 0; links &= links - 1) {
    const auto& members = s_.link_members[__builtin_ctzll(links)];
    const int n = static_cast<int>(members.size());
    for (int k = 0; k < n; ++k) find_leader(s_.vehicles[s_.index_of_id[members[k]]], k);
  }
  for (auto& v : s_.vehicles) {
    if (v.crossed) {
      find_yield_target(v);
    } else {
      v.yielding = false;
      v.yield_to = kNoVehicle;
    }
  }
}

void World::rebuild_occupants() {
  // A counting sort by movement, in vehicle order within each.
  std::array<std::uint16_t, kNumMovements + 1> count{};
  occupant_scratch_.clear();
  const double len = progress_.vehicle_length_m;
  for (int i = 0; i < static_cast<int>(s_.vehicles.size()); ++i) {
    const Vehicle& v = s_.vehicles[i];
    if (v.d_m >= 0 && v.d_m < layout_->route(v.movement).box_length_m + len) {
      occupant_scratch_.push_back(i);
      ++count[v.movement + 1];
    }
  }
  for (MovementId m = 0; m < kNumMovements; ++m) count[m + 1] += count[m];
  occupant_start_ = count;
  occupant_index_.resize(occupant_scratch_.size());
  for (int i : occupant_scratch_) occupant_index_[count[s_.vehicles[i].movement]++] = i;
}

void World::find_leader(Vehicle& v, int rank_in_link) {
  v.leader = kNoVehicle;
  v.gap_m = kNoLeaderGap_m;
  v.leader_speed_mps = 0;
  v.leader_beside = false;
  const auto& members = s_.link_members[v.link];
  const double own_local = v.pos_m - v.link_start_m;
  const Route& r = layout_->route(v.movement);
  double dist_to_end = -1;  // >= 0: the route ahead is empty up to its end this far away
  if (rank_in_link > 0) {
    const Vehicle& u = s_.vehicles[s_.index_of_id[members[rank_in_link - 1]]];
    v.leader = u.id;
    v.gap_m = (u.pos_m - u.link_start_m) - u.length_m - own_local;
    v.leader_speed_mps = u.speed_mps;
  } else {
    // Front-most on its link: look along the rest of its own route.
    const int route_links[3] = {r.approach_link, r.box_link, r.exit_link};
    int k = 0;
    while (route_links[k] != v.link) ++k;
    double dist = layout_->link(v.link).length_m - own_local;
    for (++k; k < 3 && dist < kLeaderLookahead_m; ++k) {
      const int next = route_links[k];
      const auto& ahead = s_.link_members[next];
      if (!ahead.empty()) {
        const Vehicle& u = s_.vehicles[s_.index_of_id[ahead.back()]];
        v.leader = u.id;
        v.gap_m = dist + (u.pos_m - u.link_start_m) - u.length_m;
        v.leader_speed_mps = u.speed_mps;
        break;
      }
      dist += layout_->link(next).length_m;
    }
    if (v.leader == kNoVehicle && k == 3) dist_to_end = dist;
  }
  // A vehicle clears the box before it reacts to a merge or to the next intersection's queue:
  // every rule controller lets it in only with room to stop beyond the box
  // (TrafficView::exit_space_m), and braking inside would hold up the foes planned after it.
  const bool clearing_box = v.d_m - v.length_m < r.box_length_m;
  if (node_links_ && v.link != r.approach_link && !clearing_box && transfer_[v.movement] &&
      v.trip.next_lane >= 0) {
    // Weaving section: a vehicle in another lane of the exit road that is bound for the same
    // next lane and ahead of this one merges in front of it (ties: the lane nearer the centre
    // line goes first).
    const Link& exit = layout_->link(r.exit_link);
    const double own_road = v.pos_m - r.exit_start_m;  // negative inside the box
    for (int lane = 0; lane < layout_->lanes_per_road(); ++lane) {
      if (lane == exit.lane) continue;
      const auto& beside = s_.link_members[layout_->exit_link(exit.road, lane)];
      for (auto it = beside.rbegin(); it != beside.rend(); ++it) {
        const Vehicle& u = s_.vehicles[s_.index_of_id[*it]];
        const double u_road = u.pos_m - u.link_start_m;
        if (u.trip.next_lane != v.trip.next_lane) continue;
        if (u_road < own_road || (u_road == own_road && lane > exit.lane)) continue;
        const double gap = u_road - u.length_m - own_road;
        if (gap < v.gap_m) {
          v.leader = u.id;
          v.gap_m = gap;
          v.leader_speed_mps = u.speed_mps;
          v.leader_beside = true;
        }
        break;
      }
    }
    // Nothing ahead up to the hand-over: the last vehicle on the next intersection's lane.
    if (v.leader == kNoVehicle && dist_to_end >= 0 && dist_to_end < kLeaderLookahead_m) {
      const NodeLinks::Beyond b = node_links_->beyond(*this, v);
      if (b.index >= 0) {
        v.gap_m = dist_to_end + b.rear_m;
        v.leader_speed_mps = b.speed_mps;
        remote_leaders_.push_back({index_of(v.id), b.node, b.index});
      }
    }
  }
  // Shared lane: a vehicle that turned off the same lane is followed until it has diverged.
  if (!layout_->shared_lanes() || v.d_m >= layout_->route(v.movement).box_length_m) return;
  if (!v.crossed && rank_in_link > 0) return;
  for (MovementId s = 0; s < kNumMovements; ++s) {
    if (!layout_->siblings(s, v.movement)) continue;
    for (int idx : box_occupants(s)) {
      const Vehicle& u = s_.vehicles[idx];
      if (u.d_m <= v.d_m || u.d_m >= layout_->sibling_end_m(s, v.movement)) continue;
      const double gap = u.d_m - u.length_m - v.d_m;
      if (gap < v.gap_m) {
        v.leader = u.id;
        v.gap_m = gap;
        v.leader_speed_mps = u.speed_mps;
      }
    }
  }
}

void World::find_yield_target(Vehicle& v) {
  v.yielding = false;
  v.yield_to = kNoVehicle;
  if (!in_box_yielding_ || !v.crossed || v.ignore_yield || v.command.reserved) return;
  double best = kNoLeaderGap_m;
  for (const ConflictZone& z : layout_->zones(v.movement)) {
    if (z.begin_m <= v.d_m || z.begin_m - v.d_m >= best) continue;
    for (int idx : box_occupants(z.other)) {
      const Vehicle& u = s_.vehicles[idx];
      if (u.d_m >= z.other_begin_m && u.d_m < z.other_end_m) {
        best = z.begin_m - v.d_m;
        v.yield_to = u.id;
        break;
      }
    }
  }
  if (v.yield_to != kNoVehicle) {
    v.yielding = true;
    v.yield_gap_m = best;
  }
}

// ---- integrate: IDM, commands, yielding; ballistic update of speed and position.
void World::stage_integrate() {
  const double control = progress_.control_distance_m;
  const double emergency = emergency_decel_mps2_;
  const double v_max = progress_.v_max_mps;
  prev_pos_.resize(s_.vehicles.size());
  longest_yield_stop_s_ = 0.0;
  for (std::size_t i = 0; i < s_.vehicles.size(); ++i) {
    Vehicle& v = s_.vehicles[i];
    prev_pos_[i] = v.pos_m;
    double a = idm_.accel(v.speed_mps, v.gap_m, v.leader_speed_mps);
    if (v.in_control_zone(control)) {
      switch (v.command.kind) {
        case Command::Kind::kHold:
          a = std::min(a, hold_accel_mps2(idm_, v.speed_mps, v.d_m));
          break;
        case Command::Kind::kAccel:
          a = std::min(a, v.command.acc_mps2);
          break;
        case Command::Kind::kFree:
          break;
      }
    }
    if (v.yielding)
      a = std::min(a, idm_.accel(v.speed_mps, v.yield_gap_m, 0.0, units::kYieldJamGap_m));
    a = std::clamp(a, -emergency, idm_.p.a_max_mps2);

    const BallisticStep step = ballistic_step(v.speed_mps, a, dt_, v_max);
    v.pos_m += step.dist_m;
    v.d_m += step.dist_m;
    if (record_motion(v, step.speed_mps, dt_) && v.yielding)
      longest_yield_stop_s_ = std::max(longest_yield_stop_s_, v.stopped_for_s);
  }
  s_.time_s += dt_;
  ++s_.substeps;
}

// ---- detect collisions: footprint overlap inside the box, bumper overlap along lanes.
void World::stage_detect_collisions() {
  const std::size_t n = s_.vehicles.size();
  collided_.assign(n, 0);
  in_box_scratch_.clear();
  obb_scratch_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vehicle& v = s_.vehicles[i];
    if (v.d_m > 0 && v.d_m - v.length_m < layout_->route(v.movement).box_length_m) {
      in_box_scratch_.push_back(static_cast<int>(i));
      obb_scratch_.push_back(layout_->footprint(v.movement, v.pos_m, v.length_m, v.width_m));
    }
  }
  const std::size_t m = in_box_scratch_.size();
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      if (overlaps(obb_scratch_[i], obb_scratch_[j]))
        record_collision(in_box_scratch_[i], in_box_scratch_[j], true);
  for (std::size_t i = 0; i < n; ++i) {
    const Vehicle& v = s_.vehicles[i];
    // The gap can only have closed by the distance the follower moved.
    if (v.leader == kNoVehicle || v.leader_beside || v.gap_m >= v.pos_m - prev_pos_[i]) continue;
    const int j = index_of(v.leader);
    if (j < 0) continue;
    const Vehicle& u = s_.vehicles[j];
    const bool both_in_box = v.d_m > 0 && u.d_m > 0 &&
                             v.d_m - v.length_m < layout_->route(v.movement).box_length_m &&
                             u.d_m - u.length_m < layout_->route(u.movement).box_length_m;
    if (both_in_box) continue;
    const double gap = v.gap_m + (u.pos_m - prev_pos_[j]) - (v.pos_m - prev_pos_[i]);
    if (gap < 0) record_collision(static_cast<int>(i), j, false);
  }
}

void World::detect_remote_collisions(bool defer) {
  leader_marks_.clear();
  for (const RemoteLeader& rl : remote_leaders_) {
    const Vehicle& v = s_.vehicles[rl.follower];
    const Vehicle& u = rl.node->s_.vehicles[rl.index];
    const double gap =
        v.gap_m + (u.pos_m - rl.node->prev_pos_[rl.index]) - (v.pos_m - prev_pos_[rl.follower]);
    if (gap >= 0) continue;
    // Recorded here, at the follower's intersection: b and movement_b are the leader's at the
    // next one.
    const Vec2 where = layout_->pose(v.movement, v.pos_m).p;
    s_.events.collisions.push_back({s_.time_s, v.id, u.id, v.movement, u.movement, where, false});
    collided_[rl.follower] = 1;
    if (defer)
      leader_marks_.push_back({rl.node, rl.index});
    else
      rl.node->collided_[rl.index] = 1;
    s_.metrics.record_collision(s_.time_s, v.controlled, u.controlled);
  }
}

void World::record_collision(int ia, int ib, bool in_box) {
  const Vehicle& a = s_.vehicles[ia];
  const Vehicle& b = s_.vehicles[ib];
  for (const auto& c : s_.events.collisions)
    if (c.time_s == s_.time_s && ((c.a == a.id && c.b == b.id) || (c.a == b.id && c.b == a.id)))
      return;
  const Vec2 pa = layout_->pose(a.movement, a.pos_m).p, pb = layout_->pose(b.movement, b.pos_m).p;
  s_.events.collisions.push_back(
      {s_.time_s, a.id, b.id, a.movement, b.movement, (pa + pb) * 0.5, in_box});
  collided_[ia] = collided_[ib] = 1;
  s_.metrics.record_collision(s_.time_s, a.controlled, b.controlled);
}

// ---- advance: crossings, box entry/exit, link transitions, exits and removals.
void World::stage_advance() {
  const double t = s_.time_s;
  const bool in_window = t > s_.metrics.window_start_s;
  window_sums_ = {};
  auto& removals = removal_scratch_;
  auto& reasons = reason_scratch_;
  removals.clear();
  reasons.clear();
  for (std::size_t i = 0; i < s_.vehicles.size(); ++i) {
    Vehicle& v = s_.vehicles[i];
    const Route& r = layout_->route(v.movement);
    const double prev_d = prev_pos_[i] - r.box_entry_m;
    record_progress(
        v, r, t, in_window, progress_, [&] { return s_.link_members[v.link].front() == v.id; },
        s_.events, s_.metrics);
    if (v.crossed && prev_d < r.box_length_m + v.length_m) update_pet(v, prev_d);

    // Link transitions: approach -> box -> exit.
    while (v.pos_m >= v.link_start_m + layout_->link(v.link).length_m) {
      const int next = v.link == r.approach_link ? r.box_link
                       : v.link == r.box_link    ? r.exit_link
                                                 : -1;
      if (next < 0) break;
      const double next_start = link_offset(v.movement, next);
      if (v.pos_m < next_start) break;
      leave_link(v.link, v.id);
      v.link = next;
      v.link_start_m = next_start;
      add_to_link(next, v.id);
    }

    // A vehicle bound for a neighbour is handed over when its front reaches the end of the
    // weaving section; one leaving the network when its rear passes the road's end.
    const bool handed_over = transfer_[v.movement] && v.pos_m >= r.end_m;
    if (handed_over || v.pos_m - v.length_m >= r.end_m) {
      s_.events.exited.push_back({t, v.id, v.movement});
      ++s_.metrics.exited;
      if (handed_over) {
        ++s_.metrics.transfers_out;
        outbound_.push_back(v);
      } else if (v.trip.slot >= 0) {
        finished_.push_back(v);
      }
      removals.push_back(static_cast<int>(i));
      reasons.push_back(kLeft);
    } else if (collided_[i]) {
      removals.push_back(static_cast<int>(i));
      reasons.push_back(RemovalReason::kCollision);
    } else if (training_ && stands_in_box(v)) {
      removals.push_back(static_cast<int>(i));
      reasons.push_back(RemovalReason::kStoppedInBox);
    } else {
      // Sums for stage_record over the vehicles that stay, gathered in this pass.
      window_sums_.add(v);
    }
  }
  break_deadlocks();

  // Remove from the highest index down so swap-removal never moves a pending index.
  for (int k = static_cast<int>(removals.size()) - 1; k >= 0; --k) {
    const int i = removals[k];
    const Vehicle& v = s_.vehicles[i];
    if (reasons[k] != kLeft) {
      if (v.trip.slot >= 0) dropped_trips_.push_back(v.trip.slot);
      s_.events.removed.push_back(
          {t, v.id, v.movement, reasons[k], v.crossed, v.controlled, v.acc_integral});
      ++s_.metrics.removed;
      if (reasons[k] == RemovalReason::kStoppedInBox && in_window) ++s_.metrics.stopped_in_box;
    }
    remove_vehicle(i);
  }
}

void World::update_pet(Vehicle& v, double prev_d) {
  const double t = s_.time_s;
  for (const ConflictZone& z : layout_->zones(v.movement)) {
    if (prev_d < z.end_m && v.d_m >= z.end_m) {
      s_.last_clear_s[v.movement * kNumMovements + z.other] = t;
      s_.last_clear_id[v.movement * kNumMovements + z.other] = v.id;
    }
    if (!(prev_d < z.begin_m && v.d_m >= z.begin_m)) continue;
    double pet = -1;
    VehicleId other = 0;
    for (int idx : box_occupants(z.other)) {
      const Vehicle& u = s_.vehicles[idx];
      if (u.id != v.id && u.d_m >= z.other_begin_m && u.d_m < z.other_end_m) {
        pet = 0.0;
        other = u.id;
      }
    }
    const int cleared = z.other * kNumMovements + v.movement;
    if (pet < 0 && s_.last_clear_s[cleared] >= 0) {
      pet = t - s_.last_clear_s[cleared];
      other = s_.last_clear_id[cleared];
    }
    if (pet < 0) continue;
    s_.events.pet.push_back({t, v.id, other, pet});
    if (t <= s_.metrics.window_start_s) continue;
    if (pet < kPetThreshold_s) ++s_.metrics.pet_events;
    if (s_.metrics.min_pet_s < 0 || pet < s_.metrics.min_pet_s) s_.metrics.min_pet_s = pet;
  }
}

// Vehicles stopped in the box, each yielding to a foe that is itself stuck: the one that
// entered first stops yielding (SUMO's teleport plays this role there).
void World::break_deadlocks() {
  const double timeout = deadlock_timeout_s_;
  if (longest_yield_stop_s_ < timeout) return;
  int chosen = -1;
  for (std::size_t i = 0; i < s_.vehicles.size(); ++i) {
    const Vehicle& v = s_.vehicles[i];
    if (!v.in_box || !v.yielding || v.stopped_for_s < timeout) continue;
    const int j = index_of(v.yield_to);
    if (j < 0 || s_.vehicles[j].stopped_for_s < timeout) continue;
    if (chosen < 0 || v.crossed_s < s_.vehicles[chosen].crossed_s ||
        (v.crossed_s == s_.vehicles[chosen].crossed_s && v.id < s_.vehicles[chosen].id))
      chosen = static_cast<int>(i);
  }
  if (chosen < 0) return;
  s_.vehicles[chosen].ignore_yield = true;
  s_.vehicles[chosen].yielding = false;
  if (s_.time_s > s_.metrics.window_start_s) ++s_.metrics.deadlock_breaks;
}

// ---- record: time-averaged quantities.
void World::stage_record() {
  record_window(s_.metrics, s_.time_s, dt_, s_.vehicles.size(), window_sums_);
}

}  // namespace sacrwb::sim
