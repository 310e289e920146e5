#include "sacrwb/sumo/network.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/sim/demand.h"
#include "sacrwb/sim/network.h"

namespace sacrwb::sumo {
namespace fs = std::filesystem;

TempDir::TempDir() {
  std::string pattern = (fs::temp_directory_path() / "sacrwb-sumo-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw Error("cannot create a temporary directory for SUMO");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

bool is_junction_type(const std::string& type) {
  return type == "priority" || type == "allway_stop" || type == "traffic_light" ||
         type == "right_before_left" || type == "unregulated";
}

std::string approach_edge(sim::Approach a) {
  return std::string(1, sim::approach_letter(a)) + "_in";
}
std::string exit_edge(sim::Approach a) { return std::string(1, sim::approach_letter(a)) + "_out"; }

int sumo_lane(const sim::Layout& layout, int lane) { return layout.lanes_per_road() - 1 - lane; }

NodeEdges single_edges() {
  NodeEdges e;
  for (int a = 0; a < sim::kNumApproaches; ++a) {
    e.approach[a] = approach_edge(static_cast<sim::Approach>(a));
    e.exit[a] = exit_edge(static_cast<sim::Approach>(a));
  }
  return e;
}

Connection connection_of(const sim::Layout& layout, sim::MovementId m, const NodeEdges& edges) {
  const sim::Route& r = layout.route(m);
  const sim::Link& in = layout.link(r.approach_link);
  const sim::Link& out = layout.link(r.exit_link);
  return {edges.approach[static_cast<int>(in.road)], edges.exit[static_cast<int>(out.road)],
          sumo_lane(layout, in.lane), sumo_lane(layout, out.lane)};
}

void write_plain_xml(const sim::Layout& layout, double speed_limit_mps,
                     const std::string& junction_type, const std::string& dir) {
  if (!is_junction_type(junction_type))
    throw Error("unknown SUMO junction type '" + junction_type +
                "'; allowed: priority, allway_stop, traffic_light, right_before_left, "
                "unregulated");
  const sim::LayoutConfig& c = layout.config();
  const double h = layout.box_half_size_m();
  std::ostringstream nodes, edges, cons;
  nodes.precision(10);
  edges.precision(10);
  // The box: a square whose sides are the stop lines, so approach edges end where ours do.
  nodes << "<nodes>\n  <node id=\"" << kSingleJunction << "\" x=\"0\" y=\"0\" type=\""
        << junction_type << "\" shape=\"" << -h << "," << -h << " " << h << "," << -h << " " << h
        << "," << h << " " << -h << "," << h << "\"/>\n";
  edges << "<edges>\n";
  for (int ai = 0; ai < sim::kNumApproaches; ++ai) {
    const auto a = static_cast<sim::Approach>(ai);
    // Vehicles of approach a travel along dir; their road's outer end lies against it.
    const sim::Vec2 heading = layout.route(sim::movement_id(a, sim::Turn::kStraight)).approach_dir;
    const double in_far = h + c.approach_length_m, out_far = h + c.exit_length_m;
    const std::string letter(1, sim::approach_letter(a));
    nodes << "  <node id=\"" << letter << "_start\" x=\"" << -heading.x * in_far << "\" y=\""
          << -heading.y * in_far << "\" type=\"dead_end\"/>\n";
    nodes << "  <node id=\"" << letter << "_end\" x=\"" << -heading.x * out_far << "\" y=\""
          << -heading.y * out_far << "\" type=\"dead_end\"/>\n";
    // Lanes spread to the right of the edge line (right-hand traffic), as in sim::Layout.
    for (const auto& [id, from, to] :
         {std::array<std::string, 3>{approach_edge(a), letter + "_start", kSingleJunction},
          std::array<std::string, 3>{exit_edge(a), kSingleJunction, letter + "_end"}})
      edges << "  <edge id=\"" << id << "\" from=\"" << from << "\" to=\"" << to << "\" numLanes=\""
            << layout.lanes_per_road() << "\" speed=\"" << speed_limit_mps << "\" width=\""
            << c.lane_width_m << "\" spreadType=\"right\"/>\n";
  }
  nodes << "</nodes>\n";
  edges << "</edges>\n";
  cons << "<connections>\n";
  for (sim::MovementId m = 0; m < sim::kNumMovements; ++m) {
    const Connection k = connection_of(layout, m);
    cons << "  <connection from=\"" << k.from << "\" to=\"" << k.to << "\" fromLane=\""
         << k.from_lane << "\" toLane=\"" << k.to_lane << "\"/>\n";
  }
  cons << "</connections>\n";
  std::ofstream(fs::path(dir) / "net.nod.xml") << nodes.str();
  std::ofstream(fs::path(dir) / "net.edg.xml") << edges.str();
  std::ofstream(fs::path(dir) / "net.con.xml") << cons.str();
}

namespace {

// Runs netconvert on DIR/net.{nod,edg,con}.xml; returns the path of DIR/net.net.xml.
std::string run_netconvert(const std::string& dir) {
  const fs::path d(dir), net = d / "net.net.xml", log = d / "netconvert.log";
  if (std::system("command -v netconvert >/dev/null 2>&1") != 0)
    throw Error("netconvert not found: install SUMO (bash scripts/setup.sh installs `sumo`)");
  // Only our connections; no turnarounds; no curvature speed limit (the built-in model has
  // none); fine internal lanes so their lengths match the built-in paths.
  const std::string cmd = "netconvert --node-files '" + (d / "net.nod.xml").string() +
                          "' --edge-files '" + (d / "net.edg.xml").string() +
                          "' --connection-files '" + (d / "net.con.xml").string() +
                          "' --output-file '" + net.string() +
                          "' --no-turnarounds true --offset.disable-normalization true"
                          " --junctions.limit-turn-speed -1 --junctions.internal-link-detail 20"
                          " --no-warnings true > '" +
                          log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  if (status != 0 || !fs::exists(net)) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    throw Error("netconvert failed to build the SUMO network:\n" + text.str());
  }
  return net.string();
}

}  // namespace

std::string build_network(const sim::Layout& layout, double speed_limit_mps,
                          const std::string& junction_type, const std::string& dir) {
  write_plain_xml(layout, speed_limit_mps, junction_type, dir);
  return run_netconvert(dir);
}

std::string grid_junction(int node) { return "k" + std::to_string(node); }

std::vector<NodeEdges> grid_edges(const sim::NetworkConfig& net) {
  const int rows = static_cast<int>(net.rows), cols = static_cast<int>(net.cols);
  std::vector<NodeEdges> out(static_cast<std::size_t>(rows * cols));
  for (int k = 0; k < rows * cols; ++k)
    for (int a = 0; a < sim::kNumApproaches; ++a) {
      const auto side = static_cast<sim::Approach>(a);
      const std::string letter(1, sim::approach_letter(side));
      out[k].exit[a] = grid_junction(k) + "_" + letter + "_out";
      const int from = sim::grid_neighbour(rows, cols, k, side);
      if (from < 0) {
        out[k].approach[a] = grid_junction(k) + "_" + letter + "_in";
      } else {  // the neighbour's exit toward this intersection
        const auto back = static_cast<sim::Approach>((a + 2) % sim::kNumApproaches);
        out[k].approach[a] =
            grid_junction(from) + "_" + std::string(1, sim::approach_letter(back)) + "_out";
      }
    }
  return out;
}

void write_grid_xml(const sim::Layout& layout, const sim::NetworkConfig& net,
                    double speed_limit_mps, const std::string& junction_type,
                    const std::string& dir) {
  if (!is_junction_type(junction_type))
    throw Error("unknown SUMO junction type '" + junction_type +
                "'; allowed: priority, allway_stop, traffic_light, right_before_left, "
                "unregulated");
  const sim::LayoutConfig& c = layout.config();
  const int rows = static_cast<int>(net.rows), cols = static_cast<int>(net.cols);
  const double h = layout.box_half_size_m(), pitch = net.block_m + 2 * h;
  const std::vector<NodeEdges> edges = grid_edges(net);
  std::ostringstream nodes, edge_xml, cons;
  nodes.precision(10);
  edge_xml.precision(10);
  nodes << "<nodes>\n";
  edge_xml << "<edges>\n";
  cons << "<connections>\n";
  auto edge = [&](const std::string& id, const std::string& from, const std::string& to) {
    edge_xml << "  <edge id=\"" << id << "\" from=\"" << from << "\" to=\"" << to
             << "\" numLanes=\"" << layout.lanes_per_road() << "\" speed=\"" << speed_limit_mps
             << "\" width=\"" << c.lane_width_m << "\" spreadType=\"right\"/>\n";
  };
  for (int k = 0; k < rows * cols; ++k) {
    // Row 0 is the north edge of the grid (SUMO's y grows northward).
    const double x = (k % cols) * pitch, y = -(k / cols) * pitch;
    nodes << "  <node id=\"" << grid_junction(k) << "\" x=\"" << x << "\" y=\"" << y << "\" type=\""
          << junction_type << "\" shape=\"" << x - h << "," << y - h << " " << x + h << "," << y - h
          << " " << x + h << "," << y + h << " " << x - h << "," << y + h << "\"/>\n";
    for (int a = 0; a < sim::kNumApproaches; ++a) {
      const auto side = static_cast<sim::Approach>(a);
      const std::string letter(1, sim::approach_letter(side));
      const sim::Vec2 heading =
          layout.route(sim::movement_id(side, sim::Turn::kStraight)).approach_dir;
      const int next = sim::grid_neighbour(rows, cols, k, side);
      if (next >= 0) {
        edge(edges[k].exit[a], grid_junction(k), grid_junction(next));
        continue;
      }
      const std::string start = grid_junction(k) + "_" + letter + "_start";
      const std::string end = grid_junction(k) + "_" + letter + "_end";
      const double in_far = h + c.approach_length_m, out_far = h + c.exit_length_m;
      nodes << "  <node id=\"" << start << "\" x=\"" << x - heading.x * in_far << "\" y=\""
            << y - heading.y * in_far << "\" type=\"dead_end\"/>\n";
      nodes << "  <node id=\"" << end << "\" x=\"" << x - heading.x * out_far << "\" y=\""
            << y - heading.y * out_far << "\" type=\"dead_end\"/>\n";
      edge(edges[k].approach[a], start, grid_junction(k));
      edge(edges[k].exit[a], grid_junction(k), end);
    }
    for (sim::MovementId m = 0; m < sim::kNumMovements; ++m) {
      const Connection con = connection_of(layout, m, edges[k]);
      cons << "  <connection from=\"" << con.from << "\" to=\"" << con.to << "\" fromLane=\""
           << con.from_lane << "\" toLane=\"" << con.to_lane << "\"/>\n";
    }
  }
  nodes << "</nodes>\n";
  edge_xml << "</edges>\n";
  cons << "</connections>\n";
  std::ofstream(fs::path(dir) / "net.nod.xml") << nodes.str();
  std::ofstream(fs::path(dir) / "net.edg.xml") << edge_xml.str();
  std::ofstream(fs::path(dir) / "net.con.xml") << cons.str();
}

std::string build_grid_network(const sim::Layout& layout, const sim::NetworkConfig& net,
                               double speed_limit_mps, const std::string& junction_type,
                               const std::string& dir) {
  write_grid_xml(layout, net, speed_limit_mps, junction_type, dir);
  return run_netconvert(dir);
}

std::string route_id(sim::MovementId m) { return "m" + std::to_string(m); }

sim::MovementId movement_of_route(const std::string& route) {
  for (sim::MovementId m = 0; m < sim::kNumMovements; ++m)
    if (route == route_id(m)) return m;
  return -1;
}

namespace {

std::string xml_attr(const std::string& element, const std::string& name) {
  const std::regex re("\\b" + name + "=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(element, m, re) ? m[1].str() : "";
}

}  // namespace

const LanePlace::OnPath* LanePlace::path_of(sim::MovementId m) const {
  for (const OnPath& p : paths)
    if (p.movement == m) return &p;
  return nullptr;
}

const LanePlace* LaneTable::find(const std::string& lane_id) const {
  const auto it = lanes.find(lane_id);
  return it == lanes.end() ? nullptr : &it->second;
}

namespace {

std::string read_text(const std::string& net_file) {
  std::ifstream in(net_file);
  if (!in) throw Error(net_file + ": cannot read the SUMO network");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// What a network file says of its edges, lanes and connections, read in one pass.
struct NetFile {
  struct Edge {
    bool internal = false;
    int from_node = -1, to_node = -1;
  };
  // Connection (from edge and lane, to edge and lane) -> the road it leaves and its first
  // internal lane.
  struct Via {
    std::string from, first_lane;
  };
  std::map<std::string, int> node_of;  // junction id -> intersection
  std::map<std::string, Edge> edges;
  std::map<std::string, double> length;                        // lane id -> length
  std::map<std::pair<std::string, int>, std::string> lane_of;  // (edge, index) -> lane id
  std::map<std::string, Via> via;
  std::map<std::string, std::string> next;  // internal lane -> the internal lane it continues in
  LaneTable table;

  static std::string key(const std::string& from, const std::string& from_lane,
                         const std::string& to, const std::string& to_lane) {
    return from + ":" + from_lane + ">" + to + ":" + to_lane;
  }
  int node(const std::string& junction) const {
    const auto it = node_of.find(junction);
    return it == node_of.end() ? -1 : it->second;
  }
  void parse(const std::string& xml, const std::string& net_file);
  std::vector<std::string> chain(std::string lane) const;
  void place_box_lanes();
  void add_paths(const std::string& net_file, const sim::Layout& layout,
                 const std::vector<NodeEdges>& nodes, const std::vector<std::string>& junctions);
};

// A network file lists every edge with its lanes before the connections.
void NetFile::parse(const std::string& xml, const std::string& net_file) {
  const std::regex element_re("<(edge|lane|connection) [^>]*>");
  const Edge* edge = nullptr;  // the edge whose lanes follow
  std::string edge_id;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), element_re);
       it != std::sregex_iterator(); ++it) {
    const std::string e = it->str(), tag = (*it)[1].str();
    if (tag == "edge") {
      edge_id = xml_attr(e, "id");
      Edge& d = edges[edge_id];
      d.internal = xml_attr(e, "function") == "internal";
      if (!d.internal) {
        d.from_node = node(xml_attr(e, "from"));
        d.to_node = node(xml_attr(e, "to"));
      }
      edge = &d;
    } else if (tag == "lane") {
      if (!edge) throw Error(net_file + ": a lane outside an edge");
      const std::string id = xml_attr(e, "id");
      LanePlace& p = table.lanes[id];
      p.sumo_lane = std::stoi(xml_attr(e, "index"));
      p.kind = edge->internal ? LanePlace::Kind::kBox : LanePlace::Kind::kRoad;
      p.from_node = edge->from_node;  // a box lane's intersection: set from its connection
      p.to_node = edge->to_node;
      length[id] = std::stod(xml_attr(e, "length"));
      lane_of[{edge_id, p.sumo_lane}] = id;
    } else {
      const std::string from = xml_attr(e, "from"), v = xml_attr(e, "via");
      const auto f = edges.find(from);
      if (v.empty() || f == edges.end()) continue;
      if (f->second.internal)
        next[lane_of.at({from, std::stoi(xml_attr(e, "fromLane"))})] = v;
      else
        via[key(from, xml_attr(e, "fromLane"), xml_attr(e, "to"), xml_attr(e, "toLane"))] = {from,
                                                                                             v};
    }
  }
}

// The internal lanes of a connection, in order; at most kMaxChain (a turn split at an internal
// junction has two), so a malformed file cannot loop.
std::vector<std::string> NetFile::chain(std::string lane) const {
  constexpr std::size_t kMaxChain = 8;
  std::vector<std::string> out;
  while (!lane.empty() && out.size() < kMaxChain) {
    out.push_back(lane);
    const auto n = next.find(lane);
    lane = n == next.end() ? "" : n->second;
  }
  return out;
}

// Every box lane belongs to the intersection its connection enters from a road.
void NetFile::place_box_lanes() {
  for (const auto& [k, c] : via) {
    const int at = edges.at(c.from).to_node;
    for (const std::string& lane : chain(c.first_lane)) {
      LanePlace& p = table.lanes.at(lane);
      p.from_node = p.to_node = at;
    }
  }
}

// Every path from each movement's approach lane onto its exit edge (a grid's inner exits
// connect to each lane of the road), with each box lane's offset along it.
void NetFile::add_paths(const std::string& net_file, const sim::Layout& layout,
                        const std::vector<NodeEdges>& nodes,
                        const std::vector<std::string>& junctions) {
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (sim::MovementId m = 0; m < sim::kNumMovements; ++m) {
      const Connection c = connection_of(layout, m, nodes[k]);
      bool found = false;
      for (int to_lane = 0; to_lane < layout.lanes_per_road(); ++to_lane) {
        const auto it =
            via.find(key(c.from, std::to_string(c.from_lane), c.to, std::to_string(to_lane)));
        if (it == via.end()) continue;
        const std::vector<std::string> lanes = chain(it->second.first_lane);
        double path_m = 0;
        for (const std::string& lane : lanes) path_m += length.at(lane);
        double offset = 0;
        for (const std::string& lane : lanes) {
          LanePlace& p = table.lanes.at(lane);
          if (!p.path_of(m)) p.paths.push_back({m, offset, path_m});
          offset += length.at(lane);
        }
        found = found || !lanes.empty();
      }
      if (!found)
        throw Error(net_file + ": no path through the box for " + sim::movement_name(m) +
                    (nodes.size() > 1 ? " at junction " + junctions[k] : ""));
    }
}

}  // namespace

LaneTable lane_table(const std::string& net_file, const sim::Layout& layout,
                     const std::vector<NodeEdges>& nodes,
                     const std::vector<std::string>& junctions) {
  const std::string xml = read_text(net_file);
  NetFile net;
  for (std::size_t k = 0; k < junctions.size(); ++k)
    net.node_of[junctions[k]] = static_cast<int>(k);
  net.parse(xml, net_file);
  net.place_box_lanes();
  net.add_paths(net_file, layout, nodes, junctions);
  return std::move(net.table);
}

LaneTable lane_table(const std::string& net_file, const sim::Layout& layout) {
  return lane_table(net_file, layout, {single_edges()}, {kSingleJunction});
}

std::string write_routes(const sim::ScenarioConfig& scenario, const sim::Layout& layout,
                         const std::string& dir, bool movement_routes) {
  const sim::IdmConfig& idm = scenario.idm;
  std::ostringstream r;
  r.precision(10);
  // SUMO's IDM: accel = a, decel = b, tau = T, minGap = s0, delta 4 as the built-in model.
  r << "<routes>\n  <vType id=\"" << kVehicleType << "\" carFollowModel=\"IDM\" accel=\""
    << idm.a_max_mps2 << "\" decel=\"" << idm.b_comfort_mps2 << "\" emergencyDecel=\""
    << idm.emergency_decel_mps2 << "\" tau=\"" << idm.time_headway_s << "\" minGap=\"" << idm.s0_m
    << "\" length=\"" << layout.config().vehicle_length_m << "\" width=\""
    << layout.config().vehicle_width_m << "\" maxSpeed=\"" << scenario.world.v_max_mps
    << "\" speedFactor=\"1\" speedDev=\"0\" sigma=\"0\" delta=\"4\"/>\n";
  for (sim::MovementId m = 0; m < sim::kNumMovements && movement_routes; ++m) {
    const Connection k = connection_of(layout, m);
    r << "  <route id=\"" << route_id(m) << "\" edges=\"" << k.from << " " << k.to << "\"/>\n";
  }
  r << "</routes>\n";
  const fs::path path = fs::path(dir) / "routes.rou.xml";
  std::ofstream(path) << r.str();
  return path.string();
}

int write_scenario_files(const sim::ScenarioConfig& scenario, std::uint64_t seed, double horizon_s,
                         const std::string& dir) {
  scenario.validate();
  if (!(horizon_s > 0)) throw ConfigError("", "", "horizon: must be positive");
  fs::create_directories(dir);
  const sim::Layout layout(scenario.layout);
  build_network(layout, scenario.world.v_max_mps, "priority", dir);
  write_routes(scenario, layout, dir);
  // The same arrival streams as sim::World with this seed.
  const sim::DemandProfile profile = sim::DemandProfile::from_config(scenario.demand);
  sim::DemandGenerator demand(&profile, derive_seed(seed, 0));
  std::vector<sim::DemandGenerator::Arrival> arrivals;
  demand.generate(horizon_s, arrivals);
  std::ostringstream v;
  v.precision(10);
  v << "<routes>\n";
  int n = 0;
  for (const auto& a : arrivals) {
    const int lane = sumo_lane(layout, layout.link(layout.route(a.movement).approach_link).lane);
    v << "  <vehicle id=\"" << n++ << "\" type=\"" << kVehicleType << "\" route=\""
      << route_id(a.movement) << "\" depart=\"" << a.time_s << "\" departLane=\"" << lane
      << "\" departPos=\"base\" departSpeed=\"max\"/>\n";
  }
  v << "</routes>\n";
  std::ofstream(fs::path(dir) / "vehicles.rou.xml") << v.str();
  return n;
}

}  // namespace sacrwb::sumo
