#include "sacrwb/sumo/session.h"

#include <libsumo/libsumo.h>

#include <iostream>
#include <limits>

#include "sacrwb/core/error.h"

namespace sacrwb::sumo {
namespace {

bool g_open = false;  // libsumo: one simulation per process

// libsumo reports failures as libsumo::TraCIException; ours are sacrwb::Error.
template <class F>
auto guarded(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const libsumo::TraCIException& e) {
    throw Error(std::string("SUMO: ") + what + ": " + e.what());
  }
}

}  // namespace

bool Session::available() { return true; }

std::string Session::version() { return libsumo::Simulation::getVersion().second; }

Session::Session(const std::string& net_file, const std::string& routes_file,
                 const SessionOptions& o) {
  if (g_open) throw Error("SUMO: a simulation is already open in this process");
  std::vector<std::string> args = {"sumo"};
  auto option = [&args](const char* name, const std::string& value) {
    args.push_back(name);
    args.push_back(value);
  };
  option("--net-file", net_file);
  option("--route-files", routes_file);
  option("--step-length", std::to_string(o.step_length_s));
  option("--default.action-step-length", std::to_string(o.step_length_s));
  option("--collision.action", "remove");
  option("--collision.check-junctions", "true");
  option("--waiting-time-memory", std::to_string(o.waiting_memory_s));
  option("--ignore-junction-blocker", std::to_string(o.junction_blocker_s));
  option("--time-to-teleport", std::to_string(o.time_to_teleport_s));
  option("--seed", std::to_string(o.seed % 2147483647ULL));
  option("--no-step-log", "true");
  option("--no-warnings", "true");
  option("--duration-log.disable", "true");
  // SUMO switches std::cout to fixed two-decimal output; our tables and JSON keep theirs.
  const std::ios_base::fmtflags flags = std::cout.flags();
  const std::streamsize precision = std::cout.precision();
  guarded("starting the simulation", [&] {
    libsumo::Simulation::start(args);
    return 0;
  });
  std::cout.flags(flags);
  std::cout.precision(precision);
  g_open = true;
}

Session::~Session() {
  try {
    libsumo::Simulation::close();
  } catch (...) {  // closing never throws out of a destructor
  }
  g_open = false;
}

void Session::step() {
  guarded("step", [] {
    libsumo::Simulation::step();
    return 0;
  });
}

double Session::time_s() const { return libsumo::Simulation::getTime(); }

void Session::add(const std::string& id, const std::string& route, int depart_lane,
                  double depart_speed_mps, double depart_pos_m) {
  guarded("adding a vehicle", [&] {
    libsumo::Vehicle::add(id, route, "sacrwb_idm", "now", std::to_string(depart_lane),
                          std::to_string(depart_pos_m),
                          depart_speed_mps < 0 ? "max" : std::to_string(depart_speed_mps));
    return 0;
  });
}

void Session::add_route(const std::string& id, const std::vector<std::string>& edges) {
  guarded("adding a route", [&] {
    libsumo::Route::add(id, edges);
    return 0;
  });
}

void Session::set_speed_mode(const std::string& id, int mode) {
  guarded("speed mode", [&] {
    libsumo::Vehicle::setSpeedMode(id, mode);
    return 0;
  });
}

void Session::set_lane_change_mode(const std::string& id, int mode) {
  guarded("lane change mode", [&] {
    libsumo::Vehicle::setLaneChangeMode(id, mode);
    return 0;
  });
}

void Session::set_speed(const std::string& id, double speed_mps) {
  guarded("speed", [&] {
    libsumo::Vehicle::setSpeed(id, speed_mps);
    return 0;
  });
}

void Session::remove(const std::string& id) {
  guarded("removing a vehicle", [&] {
    libsumo::Vehicle::remove(id);
    return 0;
  });
}

std::pair<std::string, double> Session::leader(const std::string& id, double distance_m) const {
  return guarded("leader", [&] {
    auto l = libsumo::Vehicle::getLeader(id, distance_m);
    if (l.first.empty()) l.second = std::numeric_limits<double>::infinity();
    return l;
  });
}

std::vector<SumoVehicle> Session::vehicles() const {
  return guarded("reading vehicles", [] {
    std::vector<SumoVehicle> out;
    for (const std::string& id : libsumo::Vehicle::getIDList()) {
      SumoVehicle v;
      v.id = id;
      v.lane = libsumo::Vehicle::getLaneID(id);
      v.lane_pos_m = libsumo::Vehicle::getLanePosition(id);
      v.speed_mps = libsumo::Vehicle::getSpeed(id);
      v.acc_mps2 = libsumo::Vehicle::getAcceleration(id);
      const libsumo::TraCIPosition p = libsumo::Vehicle::getPosition(id);
      v.x_m = p.x;
      v.y_m = p.y;
      v.angle_deg = libsumo::Vehicle::getAngle(id);
      v.waiting_s = libsumo::Vehicle::getAccumulatedWaitingTime(id);
      out.push_back(std::move(v));
    }
    return out;
  });
}

std::vector<SumoCollision> Session::collisions() const {
  return guarded("reading collisions", [] {
    std::vector<SumoCollision> out;
    for (const auto& c : libsumo::Simulation::getCollisions())
      out.push_back({c.collider, c.victim, c.lane});
    return out;
  });
}

std::vector<std::string> Session::arrived() const {
  return libsumo::Simulation::getArrivedIDList();
}

std::vector<std::string> Session::teleported() const {
  return libsumo::Simulation::getStartingTeleportIDList();
}

double Session::lane_length(const std::string& lane_id) const {
  return guarded("lane length", [&] { return libsumo::Lane::getLength(lane_id); });
}

}  // namespace sacrwb::sumo
