// The Session of a build without libsumo: every use is a clear error.
#include "sacrwb/core/error.h"
#include "sacrwb/sumo/session.h"

namespace sacrwb::sumo {
namespace {
[[noreturn]] void unavailable() {
  throw Error(
      "this sacrwb was built without SUMO (libsumo not found): install `sumo` "
      "(bash scripts/setup.sh) and rebuild");
}
}  // namespace

bool Session::available() { return false; }
std::string Session::version() { return ""; }
Session::Session(const std::string&, const std::string&, const SessionOptions&) { unavailable(); }
Session::~Session() = default;
void Session::step() { unavailable(); }
double Session::time_s() const { unavailable(); }
void Session::add(const std::string&, const std::string&, int, double, double) { unavailable(); }
void Session::set_speed_mode(const std::string&, int) { unavailable(); }
void Session::set_lane_change_mode(const std::string&, int) { unavailable(); }
void Session::add_route(const std::string&, const std::vector<std::string>&) { unavailable(); }
void Session::set_speed(const std::string&, double) { unavailable(); }
void Session::remove(const std::string&) { unavailable(); }
std::pair<std::string, double> Session::leader(const std::string&, double) const { unavailable(); }
std::vector<SumoVehicle> Session::vehicles() const { unavailable(); }
std::vector<SumoCollision> Session::collisions() const { unavailable(); }
std::vector<std::string> Session::arrived() const { unavailable(); }
std::vector<std::string> Session::teleported() const { unavailable(); }
double Session::lane_length(const std::string&) const { unavailable(); }

}  // namespace sacrwb::sumo
