#include "sacrwb/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "sacrwb/core/error.h"
#include "sacrwb/core/units.h"
#include "sacrwb/sim/kinematics.h"

namespace sacrwb::sim {

World::World(const ScenarioConfig& cfg, std::uint64_t seed, std::uint64_t world_index)
    : World(cfg, std::make_shared<const Layout>(cfg.layout),
            std::make_shared<const DemandProfile>(DemandProfile::from_config(cfg.demand)), seed,
            world_index) {}

World::World(const ScenarioConfig& cfg, std::shared_ptr<const Layout> layout,
             std::shared_ptr<const DemandProfile> demand, std::uint64_t seed,
             std::uint64_t world_index)
    : layout_(std::move(layout)), cfg_(cfg), demand_(std::move(demand)) {
  cfg_.validate();
  // A world is one intersection; sim::Network builds grids (and gives its worlds 1 x 1).
  if (cfg_.network.nodes() > 1)
    throw ConfigError("", "network.rows",
                      "a " + std::to_string(cfg_.network.rows) + " x " +
                          std::to_string(cfg_.network.cols) +
                          " network: this command takes one intersection (simulate, eval, compare, "
                          "crosscheck, train and replay take grids)");
  idm_ = IdmModel(idm_params(cfg));
  training_ = cfg.world.training();
  dt_ = cfg.world.dt_s;
  const std::uint64_t world_seed = derive_seed(seed, world_index);
  s_.rng = Rng(world_seed, 1);
  s_.demand = DemandGenerator(demand_.get(), world_seed);
  // Stages visit only the links that hold a vehicle (State::occupied_links).
  if (layout_->num_links() > 64)
    throw Error("world: a layout of " + std::to_string(layout_->num_links()) +
                " links (at most 64)");
  s_.link_members.resize(layout_->num_links());
  s_.backlog.resize(layout_->num_links());
  s_.metrics.window_start_s = cfg.world.warmup_s;
  s_.last_clear_s.assign(kNumMovements * kNumMovements, -1.0);
  s_.last_clear_id.assign(kNumMovements * kNumMovements, 0);
  in_box_yielding_ = cfg_.world.in_box_yielding;
  emergency_decel_mps2_ = cfg_.idm.emergency_decel_mps2;
  deadlock_timeout_s_ = cfg_.world.deadlock_timeout_s;
  progress_ = ProgressParams(cfg_);
}

int World::index_of(VehicleId id) const {
  if (id < 0 || id >= static_cast<VehicleId>(s_.index_of_id.size())) return -1;
  return s_.index_of_id[id];
}

int World::lane_head(int approach_link) const {
  const auto& members = s_.link_members[approach_link];
  return members.empty() ? -1 : index_of(members.front());
}

void World::set_node_links(const NodeLinks* links,
                           const std::array<bool, kNumApproaches>& internal) {
  node_links_ = links;
  for (MovementId m = 0; m < kNumMovements; ++m) {
    const Link& exit = layout_->link(layout_->route(m).exit_link);
    transfer_[m] = internal[static_cast<int>(exit.road)];
    exit_slot_[m] = static_cast<int>(exit.road) * layout_->lanes_per_road();
    exit_lane_bit_[m] = static_cast<std::uint8_t>(1u << exit.lane);
  }
  if (kNumApproaches * layout_->lanes_per_road() > kMaxExitSlots)
    throw Error("world: a network's roads have at most " +
                std::to_string(kMaxExitSlots / kNumApproaches) + " lanes");
}

double World::exit_space_m(int index) const {
  const Vehicle& v = s_.vehicles[index];
  if (!node_links_ || !transfer_[v.movement] || v.trip.next_lane < 0)
    return std::numeric_limits<double>::infinity();
  const NodeLinks::Beyond b = node_links_->beyond(*this, v);
  const double weave_m = layout_->link(layout_->route(v.movement).exit_link).length_m;
  const double free_m = weave_m + (b.index < 0 ? b.lane_length_m : b.rear_m);
  const int k = exit_slot_[v.movement] + v.trip.next_lane;
  int ahead = committed_[k];
  if (v.crossed || v.command.reserved) --ahead;  // counted itself
  return free_m - ahead * (v.length_m + idm_.p.s0_m);
}

bool World::merge_pending(int index) const {
  const Vehicle& v = s_.vehicles[index];
  if (!node_links_ || !transfer_[v.movement] || v.trip.next_lane < 0) return false;
  return (merging_lanes_[exit_slot_[v.movement] + v.trip.next_lane] &
          ~exit_lane_bit_[v.movement]) != 0;
}

void World::accept(const Vehicle& from, MovementId m, double pos_m) {
  const Route& r = layout_->route(m);
  Vehicle v;  // a fresh record at this intersection; the motion and the trip carry over
  v.id = s_.next_id++;
  v.movement = m;
  v.link = r.approach_link;
  v.link_start_m = 0.0;
  v.pos_m = pos_m;
  v.d_m = pos_m - r.box_entry_m;
  v.speed_mps = from.speed_mps;
  v.acc_mps2 = from.acc_mps2;
  v.acc_integral = from.acc_integral;
  v.length_m = from.length_m;
  v.width_m = from.width_m;
  v.controlled = from.controlled;
  v.tiebreak = from.tiebreak;
  v.stopped_for_s = from.stopped_for_s;
  // Delay at this intersection counts from when it would have been at the lane's start at the
  // speed limit, so a vehicle that never slows has none.
  v.inserted_s = v.scheduled_s = s_.time_s - pos_m / cfg_.world.v_max_mps;
  v.trip = from.trip;
  s_.index_of_id.push_back(static_cast<std::int32_t>(s_.vehicles.size()));
  s_.vehicles.push_back(v);
  add_to_link(v.link, v.id);
  s_.events.inserted.push_back({s_.time_s, v.id, v.movement});
  ++s_.metrics.inserted;
  ++s_.metrics.transfers_in;
  s_.metrics.record_arrival(m, v.scheduled_s);
}

void World::begin_decision_interval() {
  for (auto& v : s_.vehicles) v.acc_integral = 0.0;
}

double World::link_offset(MovementId m, int link) const {
  const Route& r = layout_->route(m);
  if (link == r.approach_link) return 0.0;
  if (link == r.box_link) return r.box_entry_m;
  return r.exit_start_m;
}

void World::add_to_link(int link, VehicleId id) {
  auto& members = s_.link_members[link];
  const Vehicle& v = s_.vehicles[s_.index_of_id[id]];
  const double local = v.pos_m - v.link_start_m;
  // Keep front-most first; a newcomer is usually the rearmost, so search from the back.
  auto it = members.end();
  while (it != members.begin()) {
    const Vehicle& u = s_.vehicles[s_.index_of_id[*(it - 1)]];
    if (u.pos_m - u.link_start_m >= local) break;
    --it;
  }
  members.insert(it, id);
  s_.occupied_links |= std::uint64_t{1} << link;
}

void World::leave_link(int link, VehicleId id) {
  auto& members = s_.link_members[link];
  members.erase(std::find(members.begin(), members.end(), id));
  if (members.empty()) s_.occupied_links &= ~(std::uint64_t{1} << link);
}

void World::remove_vehicle(int index) {
  Vehicle& v = s_.vehicles[index];
  leave_link(v.link, v.id);
  s_.index_of_id[v.id] = -1;
  const int last = static_cast<int>(s_.vehicles.size()) - 1;
  if (index != last) {
    s_.vehicles[index] = s_.vehicles[last];
    s_.index_of_id[s_.vehicles[index].id] = index;
  }
  s_.vehicles.pop_back();
}

VehicleId World::spawn(const SpawnSpec& spec) {
  if (spec.movement < 0 || spec.movement >= kNumMovements)
    throw Error("spawn: movement out of range");
  const Route& r = layout_->route(spec.movement);
  Vehicle v;
  v.id = s_.next_id++;
  v.movement = spec.movement;
  v.pos_m = r.box_entry_m + spec.d_m;
  v.d_m = spec.d_m;
  if (v.pos_m < 0 || v.pos_m >= r.end_m) throw Error("spawn: position outside the route");
  v.speed_mps = std::clamp(spec.speed_mps, 0.0, cfg_.world.v_max_mps);
  v.length_m = cfg_.layout.vehicle_length_m;
  v.width_m = cfg_.layout.vehicle_width_m;
  v.scheduled_s = v.inserted_s = s_.time_s;
  v.controlled = spec.controlled;
  v.tiebreak = s_.rng.uniform();
  v.link = spec.d_m < 0 ? r.approach_link : spec.d_m < r.box_length_m ? r.box_link : r.exit_link;
  if (spec.d_m >= 0) {
    v.crossed = true;
    v.crossed_s = spec.crossed_s >= 0 ? spec.crossed_s : s_.time_s;
    v.zone_entered_s = v.line_reached_s = v.crossed_s;
  }
  v.link_start_m = link_offset(v.movement, v.link);
  v.in_box = v.d_m > 0 && v.d_m - v.length_m < r.box_length_m;
  s_.index_of_id.push_back(static_cast<std::int32_t>(s_.vehicles.size()));
  s_.vehicles.push_back(v);
  add_to_link(v.link, v.id);
  ++s_.metrics.inserted;
  // A vehicle placed past the line never arrives at it: it counts in neither arrived nor
  // crossed.
  if (spec.d_m < 0) s_.metrics.record_arrival(v.movement, v.scheduled_s);
  return v.id;
}

void World::adopt(const ObservedVehicle& observed, double tiebreak) {
  if (observed.id < 0) throw Error("adopt: a vehicle without an id");
  if (observed.link < 0 || observed.link >= layout_->num_links())
    throw Error("adopt: link " + std::to_string(observed.link) + " outside the layout");
  const auto id = static_cast<std::size_t>(observed.id);
  if (id < s_.index_of_id.size() && s_.index_of_id[id] >= 0)
    throw Error("adopt: vehicle " + std::to_string(observed.id) + " is already here");
  Vehicle v;
  static_cast<ObservedVehicle&>(v) = observed;
  v.tiebreak = tiebreak;
  v.scheduled_s = observed.inserted_s;
  if (s_.index_of_id.size() <= id) s_.index_of_id.resize(id + 1, -1);
  s_.index_of_id[id] = static_cast<std::int32_t>(s_.vehicles.size());
  s_.vehicles.push_back(v);
  s_.next_id = std::max(s_.next_id, observed.id + 1);
  add_to_link(v.link, v.id);
}

void World::restore(const Snapshot& snap) {
  s_ = snap;
  rebuild_occupants();
}

std::uint64_t World::state_hash() const {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  mix(&s_.time_s, sizeof s_.time_s);
  for (const auto& v : s_.vehicles) {
    mix(&v.id, sizeof v.id);
    mix(&v.movement, sizeof v.movement);
    mix(&v.pos_m, sizeof v.pos_m);
    mix(&v.speed_mps, sizeof v.speed_mps);
  }
  return h;
}

Metrics World::metrics() const {
  std::vector<double> backlog_scheduled_s;
  for (const auto& q : s_.backlog)
    for (const Pending& p : q) backlog_scheduled_s.push_back(p.scheduled_s);
  return summarize(s_.metrics,
                   {s_.vehicles, backlog_scheduled_s,
                    static_cast<int>(layout_->controlled_approach_links().size()), s_.time_s},
                   cfg_);
}

}  // namespace sacrwb::sim
