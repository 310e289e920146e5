#include "sacrwb/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sacrwb/core/error.h"
#include "sacrwb/core/units.h"

namespace sacrwb::sim {

World::World(const ScenarioConfig& cfg, std::uint64_t seed, std::uint64_t world_index)
    : World(cfg, std::make_shared<const Layout>(cfg.layout),
            std::make_shared<const DemandProfile>(DemandProfile::from_config(cfg.demand)), seed,
            world_index) {}

World::World(const ScenarioConfig& cfg, std::shared_ptr<const Layout> layout,
             std::shared_ptr<const DemandProfile> demand, std::uint64_t seed,
             std::uint64_t world_index)
    : cfg_(cfg), layout_(std::move(layout)), demand_(std::move(demand)) {
  cfg_.validate();
  idm_ = IdmModel({cfg.idm.a_max_mps2, cfg.idm.time_headway_s, cfg.idm.b_comfort_mps2, cfg.idm.s0_m,
                   cfg.world.v_max_mps});
  training_ = cfg.world.training();
  dt_ = cfg.world.dt_s;
  const std::uint64_t world_seed = derive_seed(seed, world_index);
  s_.rng = Rng(world_seed, 1);
  s_.demand = DemandGenerator(demand_.get(), world_seed);
  s_.link_members.resize(layout_->num_links());
  s_.backlog.resize(layout_->num_links());
  s_.metrics.window_start_s = cfg.world.warmup_s;
  s_.last_clear_s.assign(kNumMovements * kNumMovements, -1.0);
  occupants_.resize(kNumMovements);
}

int World::index_of(VehicleId id) const {
  if (id < 0 || id >= static_cast<VehicleId>(s_.index_of_id.size())) return -1;
  return s_.index_of_id[id];
}

int World::lane_head(int approach_link) const {
  const auto& members = s_.link_members[approach_link];
  return members.empty() ? -1 : index_of(members.front());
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
}

void World::remove_vehicle(int index) {
  Vehicle& v = s_.vehicles[index];
  auto& members = s_.link_members[v.link];
  members.erase(std::find(members.begin(), members.end(), v.id));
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
  v.rl = spec.rl;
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
