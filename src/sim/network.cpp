#include "sacrwb/sim/network.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/thread_team.h"
#include "sacrwb/core/units.h"
#include "sacrwb/sim/progress.h"

namespace sacrwb::sim {
namespace {

constexpr std::uint64_t kRouteStream = 0x726f757465;  // "route": the network's own RNG stream

// The sides of an intersection in the order of their neighbours' indices (row-major grid).
constexpr Approach kByIndex[] = {Approach::kNorth, Approach::kWest, Approach::kEast,
                                 Approach::kSouth};

Approach opposite(Approach a) {
  return static_cast<Approach>((static_cast<int>(a) + 2) % kNumApproaches);
}

// Turn shares from the demand's largest flow per movement, summed over the approaches.
TurnShares demand_shares(const DemandProfile& demand) {
  double by_turn[3] = {0, 0, 0};
  for (MovementId m = 0; m < kNumMovements; ++m)
    by_turn[static_cast<int>(movement_of(m).turn)] += demand.max_rate_vph(m);
  const double total = by_turn[0] + by_turn[1] + by_turn[2];
  if (total <= 0) return {};
  return {by_turn[0] / total, by_turn[1] / total, by_turn[2] / total};
}

}  // namespace

std::vector<TurnShares> turning_ratios(const ScenarioConfig& cfg, const DemandProfile& demand) {
  const NetworkConfig& net = cfg.network;
  std::vector<TurnShares> out(static_cast<std::size_t>(net.nodes()), demand_shares(demand));
  if (net.turning.empty()) return out;
  const CsvTable t = read_csv(net.turning);
  const char* kColumns[] = {"row", "col", "straight", "left", "right"};
  int col[5];
  for (int i = 0; i < 5; ++i) {
    col[i] = t.column(kColumns[i]);
    if (col[i] < 0)
      throw InputError(t.path + ": missing column '" + kColumns[i] +
                       "' (columns: row,col,straight,left,right)");
  }
  std::vector<char> seen(out.size(), 0);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::string where = t.path + ":" + std::to_string(t.row_lines[i]) + ": ";
    const double row = parse_csv_number(t, i, col[0]), c = parse_csv_number(t, i, col[1]);
    if (row != std::floor(row) || c != std::floor(c) || row < 0 || c < 0 ||
        row >= static_cast<double>(net.rows) || c >= static_cast<double>(net.cols))
      throw InputError(where + "row and col must name an intersection of the " +
                       std::to_string(net.rows) + " x " + std::to_string(net.cols) +
                       " grid (from 0)");
    const std::size_t k = static_cast<std::size_t>(row) * static_cast<std::size_t>(net.cols) +
                          static_cast<std::size_t>(c);
    if (seen[k]) throw InputError(where + "intersection listed twice");
    seen[k] = 1;
    const double s = parse_csv_number(t, i, col[2]), l = parse_csv_number(t, i, col[3]),
                 r = parse_csv_number(t, i, col[4]);
    if (s < 0 || l < 0 || r < 0 || s + l + r <= 0)
      throw InputError(where + "straight, left and right must be >= 0 with a positive sum");
    out[k] = {s / (s + l + r), l / (s + l + r), r / (s + l + r)};
  }
  return out;
}

std::vector<std::pair<std::string, double>> NetworkMetrics::items() const {
  auto out = totals.items();
  out.emplace_back("travel_time_s", travel_time_s);
  out.emplace_back("trip_delay_s", trip_delay_s);
  out.emplace_back("stops_per_vehicle", stops_per_vehicle);
  out.emplace_back("hops_per_trip", hops_per_trip);
  out.emplace_back("crossings", static_cast<double>(crossings));
  return out;
}

std::vector<GridNode> grid_nodes(const ScenarioConfig& cfg, const DemandProfile& demand,
                                 std::uint64_t seed, std::uint64_t world_index) {
  const int rows = static_cast<int>(cfg.network.rows), cols = static_cast<int>(cfg.network.cols);
  const std::uint64_t network_seed = derive_seed(seed, world_index);
  // Intersections with neighbours on the same sides share one layout and one demand profile.
  const Layout base(cfg.layout);
  std::map<int, std::shared_ptr<const Layout>> layouts;
  std::map<int, std::shared_ptr<const DemandProfile>> profiles;
  std::vector<GridNode> out;
  for (int k = 0; k < rows * cols; ++k) {
    GridNode node;
    int mask = 0;
    for (int a = 0; a < kNumApproaches; ++a) {
      node.inner[a] = grid_neighbour(rows, cols, k, static_cast<Approach>(a)) >= 0;
      mask |= node.inner[a] << a;
    }
    if (!layouts.count(mask)) {
      RoadLengths roads = RoadLengths::uniform(cfg.layout);
      std::array<bool, kNumApproaches> boundary{};
      for (int a = 0; a < kNumApproaches; ++a) {
        boundary[a] = !node.inner[a];
        if (!node.inner[a]) continue;
        roads.approach_m[a] = cfg.network.block_m - kWeaveLength_m;
        roads.exit_m[a] = kWeaveLength_m;
      }
      layouts[mask] = std::make_shared<const Layout>(base.with_roads(roads));
      profiles[mask] = std::make_shared<const DemandProfile>(demand.entering_from(boundary));
    }
    node.layout = layouts[mask];
    node.demand = profiles[mask];
    node.seed = k == 0 ? seed : network_seed;
    node.world_index = k == 0 ? world_index : static_cast<std::uint64_t>(k);
    out.push_back(std::move(node));
  }
  return out;
}

Rng grid_route_rng(std::uint64_t seed, std::uint64_t world_index) {
  return Rng(derive_seed(derive_seed(seed, world_index), kRouteStream), 0);
}

Network::Network(const ScenarioConfig& cfg, std::uint64_t seed, std::uint64_t world_index)
    : cfg_(cfg) {
  cfg_.validate();
  rows_ = static_cast<int>(cfg_.network.rows);
  cols_ = static_cast<int>(cfg_.network.cols);
  const DemandProfile demand = DemandProfile::from_config(cfg_.demand);
  turning_ = turning_ratios(cfg_, demand);
  rng_ = grid_route_rng(seed, world_index);
  ScenarioConfig node_cfg = cfg_;  // each world is one intersection
  node_cfg.network = NetworkConfig{};
  for (const GridNode& g : grid_nodes(cfg_, demand, seed, world_index)) {
    nodes_.push_back(std::make_unique<World>(node_cfg, g.layout, g.demand, g.seed, g.world_index));
    nodes_.back()->set_node_links(this, g.inner);
    if (!std::all_of(g.inner.begin(), g.inner.end(), [](bool inner) { return inner; }))
      boundary_nodes_.push_back(size() - 1);
  }
  const int threads = static_cast<int>(std::min<std::int64_t>(cfg_.network.threads, rows_));
  if (threads > 1) {
    team_ = std::make_unique<ThreadTeam>(threads);
    ending_.resize(static_cast<std::size_t>(threads));
    transfers_.resize(static_cast<std::size_t>(threads));
  }
}

Network::~Network() = default;

int grid_neighbour(int rows, int cols, int node, Approach side) {
  const int r = node / cols, c = node % cols;
  switch (side) {
    case Approach::kNorth:
      return r > 0 ? node - cols : -1;
    case Approach::kSouth:
      return r + 1 < rows ? node + cols : -1;
    case Approach::kEast:
      return c + 1 < cols ? node + 1 : -1;
    case Approach::kWest:
      return c > 0 ? node - 1 : -1;
  }
  return -1;
}

void draw_route(int rows, int cols, const Layout& layout, const std::vector<TurnShares>& turning,
                int node, MovementId first, Rng& rng, std::vector<Hop>& route) {
  route.clear();
  route.push_back({node, first});
  // Random turns until a boundary exit; past the cap only straight on, which always leaves.
  const int max_hops = 4 * (rows + cols);
  MovementId m = first;
  for (int at = node;;) {
    const Approach exit_road = layout.link(layout.route(m).exit_link).road;
    const int next = grid_neighbour(rows, cols, at, exit_road);
    if (next < 0) break;
    Turn turn = Turn::kStraight;
    if (static_cast<int>(route.size()) < max_hops) {
      const TurnShares& s = turning[static_cast<std::size_t>(next)];
      const double u = rng.uniform();
      turn = u < s.straight            ? Turn::kStraight
             : u < s.straight + s.left ? Turn::kLeft
                                       : Turn::kRight;
    }
    m = movement_id(opposite(exit_road), turn);
    at = next;
    route.push_back({at, m});
  }
}

void TripSums::finish(const Vehicle& v, double t, double free_flow_s, std::size_t n_hops) {
  const double delay = (t - v.trip.scheduled_s) - free_flow_s;
  ++done;
  travel_s += t - v.trip.scheduled_s;
  delay_s += delay;
  ++(v.controlled ? done_controlled : done_human);
  (v.controlled ? delay_controlled_s : delay_human_s) += delay;
  waiting_s += v.trip.waiting_s + v.waiting_s;
  stops += v.trip.stops + v.stops;
  hops += static_cast<double>(n_hops);
}

void Network::set_next(Vehicle& v, const std::vector<Hop>& route, std::size_t after) const {
  if (after >= route.size()) {
    v.trip.next_lane = v.trip.next_node = v.trip.next_link = -1;
    return;
  }
  const Hop& h = route[after];
  const Layout& layout = nodes_[h.node]->layout();
  v.trip.next_node = h.node;
  v.trip.next_link = layout.route(h.movement).approach_link;
  v.trip.next_lane = layout.link(v.trip.next_link).lane;
}

void Network::start_trip(int node, Vehicle& v) {
  std::int32_t slot;
  if (free_slots_.empty()) {
    slot = static_cast<std::int32_t>(routes_.size());
    routes_.emplace_back();
  } else {
    slot = free_slots_.back();
    free_slots_.pop_back();
  }
  std::vector<Hop>& route = routes_[slot];
  draw_route(rows_, cols_, nodes_[node]->layout(), turning_, node, v.movement, rng_, route);
  v.trip.slot = slot;
  v.trip.hop = 0;
  v.trip.scheduled_s = v.scheduled_s;
  set_next(v, route, 1);
  if (v.scheduled_s >= cfg_.world.warmup_s) ++trips_.arrived;
}

NodeLinks::Beyond Network::beyond(const World&, const Vehicle& v) const {
  World& w = *nodes_[v.trip.next_node];
  Beyond b;
  b.node = &w;
  b.lane_length_m = w.layout().link(v.trip.next_link).length_m;
  const auto& members = w.s_.link_members[v.trip.next_link];
  if (!members.empty()) {
    b.index = w.s_.index_of_id[members.back()];
    const Vehicle& u = w.s_.vehicles[b.index];
    b.rear_m = u.pos_m - u.length_m;
    b.speed_mps = u.speed_mps;
  }
  return b;
}

void Network::hand_over(int from, const Vehicle& v) {
  const std::vector<Hop>& route = routes_[v.trip.slot];
  const Route& r = nodes_[from]->layout().route(v.movement);
  Vehicle next = v;
  ++next.trip.hop;
  next.trip.free_flow_s += free_flow_time_s(r.end_m, cfg_);
  next.trip.waiting_s += v.waiting_s;
  next.trip.stops += v.stops;
  set_next(next, route, static_cast<std::size_t>(next.trip.hop) + 1);
  const Hop& h = route[next.trip.hop];
  nodes_[h.node]->accept(next, h.movement, v.pos_m - r.end_m);
}

void Network::finish_trip(const Vehicle& v) {
  const double t = time_s();
  if (t > cfg_.world.warmup_s) {
    const Route& r = nodes_[routes_[v.trip.slot].back().node]->layout().route(v.movement);
    const double free_flow_s = v.trip.free_flow_s + free_flow_time_s(r.end_m + v.length_m, cfg_);
    trips_.finish(v, t, free_flow_s, routes_[v.trip.slot].size());
  }
  free_slots_.push_back(v.trip.slot);
}

void Network::substep(const std::vector<CommandSource*>& sources) {
  if (sources.size() != nodes_.size())
    throw Error("network: " + std::to_string(sources.size()) + " command sources for " +
                std::to_string(nodes_.size()) + " intersections");
  if (team_) {
    substep_parallel(sources);
    return;
  }
  // Two sweeps over the grid do the work, the second backward, so that it starts with the
  // intersections whose data the first left in the cache (a grid's state is larger than a
  // core's L2; docs/performance.md); a third, light one hands vehicles over. First insertion,
  // leaders and commands, one intersection at a time:
  // insertion happens on boundary approaches, which no neighbour reads, and draws routes from
  // the network's RNG in intersection order; leaders and commands read neighbours' positions,
  // which change only in integrate.
  const int n = size();
  for (int k = 0; k < n; ++k) {
    World& w = *nodes_[k];
    const std::size_t before = w.s_.vehicles.size();
    w.stage_insert();
    for (std::size_t i = before; i < w.s_.vehicles.size(); ++i) start_trip(k, w.s_.vehicles[i]);
    w.stage_observe();
    CommandSink sink(w.s_.vehicles);
    sources[k]->command(w, sink);
  }
  // Integrate, collisions and advance in one sweep, the later stages `lag` intersections (the
  // farthest neighbour) behind: the rear-end check across a hand-over needs both sides
  // integrated and neither advanced, and advance needs every check that may mark one of its
  // vehicles. What a stage of one intersection reads of another is then exactly what it read
  // when each stage swept the whole grid, and the sweep's working set is a few rows.
  const int lag = rows_ > 1 ? cols_ : 1;
  auto at = [&](int p) -> World& { return *nodes_[n - 1 - p]; };  // p-th of the sweep
  for (int p = 0; p < n + 2 * lag; ++p) {
    if (p < n) {
      at(p).stage_integrate();
      at(p).stage_detect_collisions();
    }
    if (p >= lag && p - lag < n) at(p - lag).detect_remote_collisions();
    if (p >= 2 * lag && p - 2 * lag < n) at(p - 2 * lag).stage_advance();
  }
  // Hand-overs append to the receiving intersection's vehicles: in intersection order. An
  // intersection has all of this sub-step's arrivals once the loop has passed its farthest
  // neighbour (`lag` further on); then its sub-step is recorded and its vehicles counted, while
  // its data is still in the cache.
  std::int64_t in = 0, out = 0;
  auto finish_node = [&](int j) {
    World& w = *nodes_[j];
    w.stage_record();
    check_conservation(j);
    in += w.recorder().transfers_in;
    out += w.recorder().transfers_out;
  };
  for (int k = 0; k < n; ++k) {
    World& w = *nodes_[k];
    for (const Vehicle& v : w.outbound_) hand_over(k, v);
    for (const Vehicle& v : w.finished_) finish_trip(v);
    for (std::int32_t trip : w.dropped_trips_) free_slots_.push_back(trip);
    w.outbound_.clear();
    w.finished_.clear();
    w.dropped_trips_.clear();
    if (k >= lag) finish_node(k - lag);
  }
  for (int j = std::max(0, n - lag); j < n; ++j) finish_node(j);
  if (in != out)
    throw Error("network: " + std::to_string(out) + " vehicles handed over but " +
                std::to_string(in) + " taken over");
}

void Network::substep_parallel(const std::vector<CommandSource*>& sources) {
  // The same stages as substep(), each on every intersection before the next starts, so each
  // reads of its neighbours what it reads there and the trajectories are the same bit for bit.
  // A member of the team takes a band of whole rows, the same band every stage, so that its
  // intersections stay in its core's caches. What must keep intersection order runs on this
  // thread and touches only the intersections concerned: insertion (on boundary approaches,
  // drawing routes from the network's stream) and the trips that end.
  const int members = team_->size();
  auto band = [&](int member, int& begin, int& end) {
    begin = member * rows_ / members * cols_;
    end = (member + 1) * rows_ / members * cols_;
  };
  for (int k : boundary_nodes_) {
    World& w = *nodes_[k];
    const std::size_t before = w.s_.vehicles.size();
    w.stage_insert();
    for (std::size_t i = before; i < w.s_.vehicles.size(); ++i) start_trip(k, w.s_.vehicles[i]);
  }
  // Leaders and commands read neighbours' positions, which change only in integrate.
  const bool concurrent = std::all_of(sources.begin(), sources.end(),
                                      [](const CommandSource* s) { return s->concurrent(); });
  auto observe = [&](int member) {
    int begin, end;
    band(member, begin, end);
    for (int k = begin; k < end; ++k) {
      World& w = *nodes_[k];
      w.stage_observe();
      if (!concurrent) continue;
      CommandSink sink(w.s_.vehicles);
      sources[k]->command(w, sink);
    }
  };
  team_->run(observe);
  if (!concurrent) {
    for (int k = 0; k < size(); ++k) {
      CommandSink sink(nodes_[k]->s_.vehicles);
      sources[k]->command(*nodes_[k], sink);
    }
  }
  auto integrate = [&](int member) {
    int begin, end;
    band(member, begin, end);
    for (int k = end - 1; k >= begin; --k) {  // backward: the band's last rows are in the cache
      nodes_[k]->stage_integrate();
      nodes_[k]->stage_detect_collisions();
    }
  };
  team_->run(integrate);
  // The rear-end check across a hand-over needs both sides integrated and neither advanced; a
  // leader it marks is marked by its own intersection before advance.
  auto remote = [&](int member) {
    int begin, end;
    band(member, begin, end);
    for (int k = end - 1; k >= begin; --k) nodes_[k]->detect_remote_collisions(true);
  };
  team_->run(remote);
  auto advance = [&](int member) {
    int begin, end;
    band(member, begin, end);
    std::vector<int>& ending = ending_[static_cast<std::size_t>(member)];
    ending.clear();
    for (int k = begin; k < end; ++k) {
      World& w = *nodes_[k];
      for (Approach side : kByIndex) {
        const int j = neighbour(k, side);
        if (j < 0) continue;
        for (const World::LeaderMark& m : nodes_[j]->leader_marks_)
          if (m.node == &w) w.collided_[m.index] = 1;
      }
      w.outbound_.clear();  // every neighbour has taken over last sub-step's
      w.stage_advance();
      if (!w.finished_.empty() || !w.dropped_trips_.empty()) ending.push_back(k);
    }
  };
  team_->run(advance);
  for (const std::vector<int>& ending : ending_) {
    for (int k : ending) {
      World& w = *nodes_[k];
      for (const Vehicle& v : w.finished_) finish_trip(v);
      for (std::int32_t trip : w.dropped_trips_) free_slots_.push_back(trip);
      w.finished_.clear();
      w.dropped_trips_.clear();
    }
  }
  // An intersection takes over its neighbours' vehicles bound for it in the order substep()
  // hands them over (neighbours by index, each in its order), then records its sub-step.
  auto take_over = [&](int member) {
    int begin, end;
    band(member, begin, end);
    std::int64_t in = 0, out = 0;
    for (int k = begin; k < end; ++k) {
      for (Approach side : kByIndex) {
        const int j = neighbour(k, side);
        if (j < 0) continue;
        for (const Vehicle& v : nodes_[j]->outbound_)
          if (routes_[v.trip.slot][v.trip.hop + 1].node == k) hand_over(j, v);
      }
      World& w = *nodes_[k];
      w.stage_record();
      check_conservation(k);
      in += w.recorder().transfers_in;
      out += w.recorder().transfers_out;
    }
    transfers_[static_cast<std::size_t>(member)] = {in, out};
  };
  team_->run(take_over);
  std::int64_t in = 0, out = 0;
  for (const auto& t : transfers_) {
    in += t[0];
    out += t[1];
  }
  if (in != out)
    throw Error("network: " + std::to_string(out) + " vehicles handed over but " +
                std::to_string(in) + " taken over");
}

void Network::check_conservation(int node) const {
  const MetricsRecorder& r = nodes_[node]->recorder();
  const auto present = static_cast<std::int64_t>(nodes_[node]->vehicle_records().size());
  if (r.inserted != r.exited + r.removed + present)
    throw Error("network: intersection (" + std::to_string(node / cols_) + ", " +
                std::to_string(node % cols_) + ") does not conserve vehicles: inserted " +
                std::to_string(r.inserted) + " != exited " + std::to_string(r.exited) +
                " + removed " + std::to_string(r.removed) + " + present " +
                std::to_string(present));
}

void Network::begin_decision_interval() {
  for (auto& w : nodes_) w->begin_decision_interval();
}

void Network::clear_events() {
  for (auto& w : nodes_) w->clear_events();
}

std::int64_t Network::inserted() const {
  std::int64_t n = 0;
  for (const auto& w : nodes_) n += w->recorder().inserted - w->recorder().transfers_in;
  return n;
}

std::int64_t Network::exited() const {
  std::int64_t n = 0;
  for (const auto& w : nodes_) n += w->recorder().exited - w->recorder().transfers_out;
  return n;
}

std::int64_t Network::removed() const {
  std::int64_t n = 0;
  for (const auto& w : nodes_) n += w->recorder().removed;
  return n;
}

std::int64_t Network::present() const {
  std::int64_t n = 0;
  for (const auto& w : nodes_) n += static_cast<std::int64_t>(w->vehicle_records().size());
  return n;
}

std::uint64_t Network::state_hash() const {
  std::uint64_t h = 1469598103934665603ULL;
  for (const auto& w : nodes_) h = (h ^ w->state_hash()) * 1099511628211ULL;
  return h;
}

NetworkMetrics Network::metrics() const {
  std::vector<NodeTotals> nodes;
  for (const auto& w : nodes_) {
    NodeTotals n{w->metrics(), &w->recorder(), &w->vehicle_records(), {}};
    for (const auto& q : w->s_.backlog)
      for (const World::Pending& p : q) n.backlog_scheduled_s.push_back(p.scheduled_s);
    nodes.push_back(std::move(n));
  }
  return network_metrics(nodes, trips_, time_s(), cfg_);
}

NetworkMetrics network_metrics(const std::vector<NodeTotals>& nodes, const TripSums& trips,
                               double now, const ScenarioConfig& cfg) {
  NetworkMetrics out;
  Metrics& t = out.totals;
  const bool end_in_window = now > cfg.world.warmup_s;
  double aql_sum = 0, speed_integral = 0, window_vehicle_s = 0, still_waiting_sum_s = 0;
  double so_far_sum_s = 0, so_far_controlled_s = 0, so_far_human_s = 0;
  std::int64_t so_far_n = 0, so_far_controlled_n = 0, so_far_human_n = 0;
  for (const NodeTotals& node : nodes) {
    const Metrics& m = node.metrics;
    const MetricsRecorder& r = *node.recorder;
    t.inserted += r.inserted - r.transfers_in;
    t.exited += r.exited - r.transfers_out;
    t.removed += m.removed;
    t.present += m.present;
    t.backlog += m.backlog;
    t.collisions += m.collisions;
    t.collisions_controlled += m.collisions_controlled;
    t.collisions_human += m.collisions_human;
    t.pet_events += m.pet_events;
    if (m.min_pet_s >= 0 && (t.min_pet_s < 0 || m.min_pet_s < t.min_pet_s))
      t.min_pet_s = m.min_pet_s;
    t.deadlock_breaks += m.deadlock_breaks;
    t.stopped_in_box += m.stopped_in_box;
    t.vehicle_seconds += m.vehicle_seconds;
    t.still_waiting += m.still_waiting;
    still_waiting_sum_s += m.still_waiting_mean_s * static_cast<double>(m.still_waiting);
    t.long_waits += m.long_waits;
    t.longest_wait_s = std::max(t.longest_wait_s, m.longest_wait_s);
    t.longest_idle_box_s = std::max(t.longest_idle_box_s, m.longest_idle_box_s);
    t.by_movement += m.by_movement;
    aql_sum += m.aql_veh;
    speed_integral += r.speed_integral;
    window_vehicle_s += r.window_vehicle_seconds;
    out.intersections.push_back(m);
    out.crossings += m.crossed;
    if (!end_in_window) continue;
    // Trips still in the network and in the backlog: their delay so far.
    for (const Vehicle& v : *node.vehicles) {
      const double so_far_s = std::max(
          0.0, now - v.trip.scheduled_s - v.trip.free_flow_s - free_flow_time_s(v.pos_m, cfg));
      so_far_sum_s += so_far_s;
      ++so_far_n;
      (v.controlled ? so_far_controlled_s : so_far_human_s) += so_far_s;
      ++(v.controlled ? so_far_controlled_n : so_far_human_n);
    }
    for (double scheduled_s : node.backlog_scheduled_s) {
      so_far_sum_s += std::max(0.0, now - scheduled_s);
      ++so_far_n;
    }
  }
  // A trip counts as arrived when it is scheduled at a boundary, inserted or still in the
  // backlog (as at a single intersection); trips.arrived counts the inserted ones.
  std::int64_t backlog_arrived = 0;
  for (const NodeTotals& node : nodes)
    for (double scheduled_s : node.backlog_scheduled_s)
      backlog_arrived += scheduled_s >= cfg.world.warmup_s;
  const double done = static_cast<double>(trips.done);
  const double window_s = nodes.empty() ? 0.0 : nodes.front().recorder->window_s;
  t.arrived = trips.arrived + backlog_arrived;
  t.crossed = trips.done;
  t.awt_s = done > 0 ? trips.waiting_s / done : 0.0;
  t.delay_crossed_s = done > 0 ? trips.delay_s / done : 0.0;
  auto mean = [](double sum, double n) { return n > 0 ? sum / n : 0.0; };
  t.delay_s = mean(trips.delay_s + so_far_sum_s, done + static_cast<double>(so_far_n));
  t.delay_controlled_s = mean(trips.delay_controlled_s + so_far_controlled_s,
                              static_cast<double>(trips.done_controlled + so_far_controlled_n));
  t.delay_human_s = mean(trips.delay_human_s + so_far_human_s,
                         static_cast<double>(trips.done_human + so_far_human_n));
  t.aql_veh = nodes.empty() ? 0.0 : aql_sum / static_cast<double>(nodes.size());
  t.collision_rate_pct = done > 0 ? 100.0 * static_cast<double>(t.collisions) / done : 0.0;
  t.service = t.by_movement.service();
  t.min_movement_service = t.by_movement.min_movement_service();
  t.still_waiting_mean_s = mean(still_waiting_sum_s, static_cast<double>(t.still_waiting));
  t.throughput_vph = window_s > 0 ? done / window_s * units::kSecondsPerHour : 0.0;
  t.mean_speed_mps = window_vehicle_s > 0 ? speed_integral / window_vehicle_s : 0.0;
  t.sim_s = now;
  out.travel_time_s = mean(trips.travel_s, done);
  out.trip_delay_s = mean(trips.delay_s, done);
  out.stops_per_vehicle = mean(trips.stops, done);
  out.hops_per_trip = mean(trips.hops, done);
  return out;
}

}  // namespace sacrwb::sim
