#include "mirror.h"

#include <algorithm>
#include <utility>

#include "sacrwb/core/error.h"
#include "sacrwb/sim/kinematics.h"
#include "sacrwb/sim/progress.h"

namespace sacrwb::sumo {
namespace {

// How far ahead SUMO looks for a vehicle's leader, m: the built-in world's look-ahead, beyond
// which a leader does not affect IDM.
constexpr double kLeaderSearch_m = 150.0;

// The route position of a vehicle on a box lane: SUMO's path through the box scaled to the
// built-in length; `fallback_m` when the lane is not on movement m's path.
double box_position_m(const sim::Route& r, const LanePlace* lane, sim::MovementId m,
                      double lane_pos_m, double fallback_m) {
  const LanePlace::OnPath* p = lane ? lane->path_of(m) : nullptr;
  return p ? r.box_entry_m + (p->offset_m + lane_pos_m) / p->path_m * r.box_length_m : fallback_m;
}

// A new record of a vehicle entering on movement m's approach, its front at route position
// pos_m.
sim::Vehicle entering_vehicle(const sim::Layout& layout, sim::MovementId m, sim::VehicleId id,
                              double pos_m, double speed_mps) {
  const sim::Route& r = layout.route(m);
  sim::Vehicle v;
  v.id = id;
  v.movement = m;
  v.link = r.approach_link;
  v.pos_m = pos_m;
  v.d_m = pos_m - r.box_entry_m;
  v.speed_mps = speed_mps;
  v.length_m = layout.config().vehicle_length_m;
  v.width_m = layout.config().vehicle_width_m;
  return v;
}

// Moves v's record to `link` at route position pos_m with SUMO's speed: acceleration, its
// integral, standstills, waiting before the line.
void mirror_motion(sim::Vehicle& v, const sim::Route& r, int link, double pos_m, double speed_mps,
                   double dt_s) {
  v.link = link;
  v.pos_m = pos_m;
  v.link_start_m = link == r.approach_link ? 0.0
                   : link == r.box_link    ? r.box_entry_m
                                           : r.exit_start_m;
  v.d_m = v.pos_m - r.box_entry_m;
  sim::record_motion(v, speed_mps, dt_s);
}

// True when `u` drives ahead of `ego` on the same lanes: the same movement, the same approach
// lane before the line, a movement sharing the ego's lane (shared layout), or the ego's exit.
bool on_own_path(const sim::Layout& layout, const sim::Vehicle& ego, const sim::Vehicle& u) {
  const sim::Route &re = layout.route(ego.movement), &ru = layout.route(u.movement);
  if (u.movement == ego.movement) return true;
  if (!u.crossed) return ru.approach_link == re.approach_link;
  if (u.link == ru.exit_link) return ru.exit_link == re.exit_link;
  return layout.siblings(u.movement, ego.movement);  // in the box, not yet off the ego's lane
}

// Hands SUMO vehicle `name` the command of its record v for the next step: in the control zone
// a speed (SUMO's safe speed behind the leader still applies), elsewhere SUMO's own IDM.
void apply_command(Session& session, const std::string& name, const sim::Vehicle& v,
                   const sim::ScenarioConfig& cfg, const sim::IdmModel& idm, double dt_s) {
  if (!v.in_control_zone(cfg.layout.control_distance_m) ||
      v.command.kind == sim::Command::Kind::kFree) {
    session.set_speed(name, -1.0);
    if (v.command.reserved)
      session.set_speed_mode(name, kSpeedModeIgnoreJunction);  // the manager keeps foes out
    return;
  }
  double a = v.command.acc_mps2;
  if (v.command.kind == sim::Command::Kind::kHold)
    a = sim::hold_accel_mps2(idm, v.speed_mps, v.d_m);
  a = std::min(a, idm.accel(v.speed_mps, v.gap_m, v.leader_speed_mps));
  session.set_speed(name, std::clamp(v.speed_mps + a * dt_s, 0.0, cfg.world.v_max_mps));
}

}  // namespace

NodeMirror::NodeMirror(const sim::ScenarioConfig& node_cfg, const sim::GridNode& g,
                       const double* now)
    : cfg(node_cfg), layout_(g.layout), demand_profile(g.demand), time_(now) {
  const std::uint64_t world_seed = derive_seed(g.seed, g.world_index);  // as sim::World
  demand = sim::DemandGenerator(demand_profile.get(), world_seed);
  rng = Rng(world_seed, 1);
  backlog.resize(static_cast<std::size_t>(layout_->num_links()));
  occupants.resize(sim::kNumMovements);
  metrics.window_start_s = cfg.world.warmup_s;
  for (bool inner : g.inner) boundary |= !inner;
}

int NodeMirror::index_of(sim::VehicleId id) const {
  const auto it = index.find(id);
  return it == index.end() ? -1 : it->second;
}

int NodeMirror::lane_head(int approach_link) const {
  int head = -1;
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i) {
    const sim::Vehicle& v = vehicles[i];
    if (v.link == approach_link && !v.crossed && !merging[i] &&
        (head < 0 || v.pos_m > vehicles[head].pos_m))
      head = i;
  }
  return head;
}

sim::Vehicle& NodeMirror::add(sim::MovementId m, double pos_m, double speed_mps, double scheduled_s,
                              const std::string& name) {
  sim::Vehicle v = entering_vehicle(*layout_, m, next_id++, pos_m, speed_mps);
  v.scheduled_s = v.inserted_s = scheduled_s;
  index[v.id] = static_cast<int>(vehicles.size());
  vehicles.push_back(v);
  names.push_back(name);
  merging.push_back(0);
  events.inserted.push_back({*time_, v.id, m});
  ++metrics.inserted;
  return vehicles.back();
}

void NodeMirror::compact(const std::vector<char>& gone) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    if (gone[i]) continue;
    vehicles[kept] = vehicles[i];
    names[kept] = names[i];
    merging[kept] = merging[i];
    ++kept;
  }
  vehicles.resize(kept);
  names.resize(kept);
  merging.resize(kept);
  index.clear();
  for (auto& occ : occupants) occ.clear();
  for (int i = 0; i < static_cast<int>(vehicles.size()); ++i) {
    const sim::Vehicle& v = vehicles[i];
    index[v.id] = i;
    if (v.d_m >= 0 && v.d_m < layout_->route(v.movement).box_length_m + v.length_m)
      occupants[v.movement].push_back(i);
  }
}

std::vector<double> NodeMirror::backlog_scheduled_s() const {
  std::vector<double> out;
  for (const auto& q : backlog)
    for (const Pending& p : q) out.push_back(p.scheduled_s);
  return out;
}

sim::Metrics NodeMirror::summary() const {
  return sim::summarize(metrics,
                        {vehicles, backlog_scheduled_s(),
                         static_cast<int>(layout_->controlled_approach_links().size()), *time_},
                        cfg);
}

int speed_mode(const sim::ScenarioConfig& cfg, bool sumo_drives) {
  return sumo_drives                 ? kSpeedModeSumo
         : cfg.world.in_box_yielding ? kSpeedModeIgnoreRightOfWay
                                     : kSpeedModeIgnoreJunction;
}

void validate_for_sumo(const sim::ScenarioConfig& cfg) {
  cfg.validate();
  if (cfg.world.rv_rate < 1.0)
    throw ConfigError("", "world.rv_rate", "the SUMO backend drives every vehicle (rv_rate 1)");
}

SessionOptions session_options(const sim::ScenarioConfig& cfg, std::uint64_t seed) {
  SessionOptions so;
  so.step_length_s = cfg.world.dt_s;
  so.junction_blocker_s = cfg.world.deadlock_timeout_s;
  so.seed = seed;
  return so;
}

Mirror::Mirror(const sim::ScenarioConfig& cfg, LaneTable lanes, const MirrorRules& rules)
    : cfg_(cfg), lanes_(std::move(lanes)), rules_(rules), dt_(cfg.world.dt_s) {}

NodeMirror& Mirror::add_node(const sim::ScenarioConfig& node_cfg, const sim::GridNode& g,
                             const double* now) {
  nodes_.push_back(std::make_unique<NodeMirror>(node_cfg, g, now));
  return *nodes_.back();
}

sim::Vehicle& Mirror::start(const std::string& name, std::vector<sim::Hop> route, double pos_m,
                            double speed_mps, double scheduled_s, double now_s) {
  NodeMirror& n = *nodes_[route.front().node];
  sim::Vehicle& v = n.add(route.front().movement, pos_m, speed_mps, scheduled_s, name);
  v.inserted_s = now_s;
  v.tiebreak = n.rng.uniform();
  travellers_[name] = {std::move(route), 0, v.id};
  return v;
}

void Mirror::apply_commands(Session& session, const sim::IdmModel& idm) const {
  for (const auto& n : nodes_)
    for (std::size_t i = 0; i < n->vehicles.size(); ++i)
      apply_command(session, n->names[i], n->vehicles[i], n->cfg, idm, dt_);
}

void Mirror::begin_decision_interval() {
  for (auto& n : nodes_)
    for (auto& v : n->vehicles) v.acc_integral = 0.0;
}

void Mirror::clear_events() {
  for (auto& n : nodes_) n->events.clear();
}

Mirror::Place Mirror::locate(const std::string& lane, double lane_pos_m) const {
  Place p;
  p.pos_m = lane_pos_m;
  p.lane = lanes_.find(lane);
  if (!p.lane) return p;
  const LanePlace& l = *p.lane;
  if (l.kind == LanePlace::Kind::kBox) {
    p.node = l.from_node;
    p.role = Place::Role::kBox;
  } else if (l.from_node < 0) {
    p.node = l.to_node;  // a boundary approach
  } else if (l.to_node >= 0 && lane_pos_m >= sim::kWeaveLength_m) {
    p.node = l.to_node;  // past the weaving section: the next intersection's approach
    p.pos_m = lane_pos_m - sim::kWeaveLength_m;
  } else {
    p.node = l.from_node;
    p.role = Place::Role::kExit;
  }
  return p;
}

Mirror::Record Mirror::record_of(const std::string& name) const {
  const auto it = travellers_.find(name);
  if (it == travellers_.end()) return {};
  const int k = it->second.route[it->second.hop].node;
  const int i = nodes_[k]->index_of(it->second.id);
  return {k, i < 0 || gone_[k][i] ? -1 : i};
}

void Mirror::remove(int k, int i, sim::RemovalReason reason, double t) {
  NodeMirror& n = *nodes_[k];
  const sim::Vehicle& v = n.vehicles[i];
  n.events.removed.push_back(
      {t, v.id, v.movement, reason, v.crossed, v.controlled, v.acc_integral});
  ++n.metrics.removed;
  gone_[k][i] = 1;
}

void Mirror::read_state(Session& session, double t) {
  gone_.resize(nodes_.size());
  for (std::size_t k = 0; k < nodes_.size(); ++k) gone_[k].assign(nodes_[k]->vehicles.size(), 0);
  read_collisions(session.collisions(), t);
  read_arrivals(session.arrived(), t);
  read_teleports(session.teleported());
  place_vehicles(session, t);
  set_leaders();
  compact_and_record(t);
}

// ---- collisions: both vehicles removed, the event at the collider's intersection.
void Mirror::read_collisions(const std::vector<SumoCollision>& collisions, double t) {
  for (const auto& c : collisions) {
    const Record ra = record_of(c.collider), rb = record_of(c.victim);
    if (ra.index < 0 || rb.index < 0) continue;
    NodeMirror &na = *nodes_[ra.node], &nb = *nodes_[rb.node];
    const sim::Vehicle &a = na.vehicles[ra.index], &b = nb.vehicles[rb.index];
    const bool same_node = ra.node == rb.node;
    const sim::Vec2 pa = na.layout().pose(a.movement, a.pos_m).p;
    const sim::Vec2 where = same_node ? (pa + nb.layout().pose(b.movement, b.pos_m).p) * 0.5 : pa;
    na.events.collisions.push_back({t, a.id, same_node ? b.id : sim::kNoVehicle, a.movement,
                                    b.movement, where, a.in_box || b.in_box});
    na.metrics.record_collision(t, a.controlled, b.controlled);
    remove(ra.node, ra.index, sim::RemovalReason::kCollision, t);
    remove(rb.node, rb.index, sim::RemovalReason::kCollision, t);
    travellers_.erase(c.collider);
    travellers_.erase(c.victim);
  }
}

// ---- arrivals: vehicles that left the network; a trip of the window ends.
void Mirror::read_arrivals(const std::vector<std::string>& arrived, double t) {
  const bool in_window = t > cfg_.world.warmup_s;
  for (const auto& name : arrived) {
    const Record at = record_of(name);
    if (at.index < 0) continue;
    NodeMirror& n = *nodes_[at.node];
    const sim::Vehicle& v = n.vehicles[at.index];
    n.events.exited.push_back({t, v.id, v.movement});
    ++n.metrics.exited;
    gone_[at.node][at.index] = 1;
    if (in_window) {
      const sim::Route& r = n.layout().route(v.movement);
      trips_.finish(v, t, v.trip.free_flow_s + sim::free_flow_time_s(r.end_m + v.length_m, cfg_),
                    travellers_[name].route.size());
    }
    travellers_.erase(name);
  }
}

// ---- teleports: SUMO's deadlock breaker, counted at the vehicle's intersection.
void Mirror::read_teleports(const std::vector<std::string>& teleported) {
  for (const auto& name : teleported) {
    const Record at = record_of(name);
    if (at.node >= 0) ++nodes_[at.node]->metrics.deadlock_breaks;
  }
}

// ---- place every vehicle: into the intersection it is at (handed over to the next one where
// the built-in network hands it over), at SUMO's position and speed; its progress events.
void Mirror::place_vehicles(Session& session, double t) {
  const bool in_window = t > cfg_.world.warmup_s;
  const bool training = cfg_.world.training();
  leaders_.clear();
  if (rules_.sums_over_reported) reported_sums_.assign(nodes_.size(), sim::WindowSums{});
  for (const SumoVehicle& s : session.vehicles()) {
    const auto it = travellers_.find(s.id);
    if (it == travellers_.end()) continue;
    Record at = record_of(s.id);
    if (at.index < 0) continue;
    const Place place = locate(s.lane, s.lane_pos_m);
    if (place.node >= 0 && place.node != at.node) at = hand_over(it->second, s.id, at, place, t);
    const int k = at.node, i = at.index;  // plain ints: the progress lambda below captures i
    NodeMirror& n = *nodes_[k];
    sim::Vehicle& v = n.vehicles[i];
    const sim::Route& r = n.layout().route(v.movement);
    const bool here = place.node == k;
    if (here && place.role == Place::Role::kBox)
      mirror_motion(v, r, r.box_link,
                    box_position_m(r, place.lane, v.movement, place.pos_m, v.pos_m), s.speed_mps,
                    dt_);
    else if (here && place.role == Place::Role::kApproach)
      mirror_motion(v, r, r.approach_link, place.pos_m, s.speed_mps, dt_);
    else if (here)
      mirror_motion(v, r, r.exit_link, r.exit_start_m + place.pos_m, s.speed_mps, dt_);
    if (rules_.track_lane_changes)
      n.merging[i] =
          here && place.role == Place::Role::kApproach &&
          place.lane->sumo_lane != sumo_lane(n.layout(), n.layout().link(r.approach_link).lane);
    const auto [leader, gap] = session.leader(s.id, kLeaderSearch_m);
    leaders_.push_back({k, i, leader, gap});
    sim::record_progress(
        v, r, t, in_window, sim::ProgressParams(n.cfg), [&] { return n.lane_head(v.link) == i; },
        n.events, n.metrics);
    if (training && sim::stands_in_box(v)) {
      session.remove(s.id);  // paper section IV: a stop in the box is a conflict
      ++n.metrics.stopped_in_box;
      remove(k, i, sim::RemovalReason::kStoppedInBox, t);
      travellers_.erase(it);
      continue;
    }
    if (rules_.sums_over_reported) reported_sums_[k].add(v);
  }
}

Mirror::Record Mirror::hand_over(Traveller& tr, const std::string& name, Record at,
                                 const Place& place, double t) {
  int next = tr.hop + 1;  // a teleport may skip intersections
  while (next < static_cast<int>(tr.route.size()) && tr.route[next].node != place.node) ++next;
  if (next >= static_cast<int>(tr.route.size())) return at;
  NodeMirror &from = *nodes_[at.node], &to = *nodes_[place.node];
  const sim::Vehicle old = from.vehicles[at.index];
  from.events.exited.push_back({t, old.id, old.movement});
  ++from.metrics.exited;
  ++from.metrics.transfers_out;
  gone_[at.node][at.index] = 1;
  const sim::MovementId m = tr.route[next].movement;
  // Delay at this intersection counts from when it would have been at the lane's start at the
  // speed limit (as sim::World::accept).
  sim::Vehicle& v =
      to.add(m, place.pos_m, old.speed_mps, t - place.pos_m / cfg_.world.v_max_mps, name);
  ++to.metrics.transfers_in;
  to.metrics.record_arrival(m, v.scheduled_s);
  v.controlled = old.controlled;
  v.tiebreak = old.tiebreak;
  v.acc_integral = old.acc_integral;
  v.stopped_for_s = old.stopped_for_s;
  v.trip = old.trip;
  v.trip.free_flow_s += sim::free_flow_time_s(from.layout().route(old.movement).end_m, cfg_);
  v.trip.waiting_s += old.waiting_s;
  v.trip.stops += old.stops;
  gone_[place.node].push_back(0);
  tr.hop = next;
  tr.id = v.id;
  return {place.node, static_cast<int>(to.vehicles.size()) - 1};
}

// ---- leaders: SUMO's leader of each vehicle, kept only when it drives on the vehicle's own
// path at its intersection. SUMO also reports a foe crossing inside the junction (a "link
// leader"), which the built-in model does not follow; a leader past the hand-over is SUMO's
// to keep (its safe speed applies).
void Mirror::set_leaders() {
  for (const LeaderOf& l : leaders_) {
    NodeMirror& n = *nodes_[l.node];
    sim::Vehicle& v = n.vehicles[l.vehicle];
    const Record u = l.leader.empty() ? Record{} : record_of(l.leader);
    const bool follows =
        u.index >= 0 && u.node == l.node && on_own_path(n.layout(), v, n.vehicles[u.index]);
    v.leader = follows ? n.vehicles[u.index].id : sim::kNoVehicle;
    v.gap_m = follows ? l.gap_m + cfg_.idm.s0_m : sim::kNoLeaderGap_m;  // SUMO's gap omits minGap
    v.leader_speed_mps = follows ? n.vehicles[u.index].speed_mps : 0.0;
  }
}

// ---- compact and record: drop the records that left, then the window integrals.
void Mirror::compact_and_record(double t) {
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    NodeMirror& n = *nodes_[k];
    n.compact(gone_[k]);
    sim::WindowSums sums;
    if (rules_.sums_over_reported)
      sums = reported_sums_[k];
    else
      for (const sim::Vehicle& v : n.vehicles) sums.add(v);
    sim::record_window(n.metrics, t, dt_, n.vehicles.size(), sums);
  }
}

}  // namespace sacrwb::sumo
