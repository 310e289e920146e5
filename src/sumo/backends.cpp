#include "sacrwb/sumo/backends.h"

#include "sacrwb/core/error.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/sumo_backend.h"

namespace sacrwb::sumo {

std::string sumo_junction_of(const std::string& controller) {
  const std::string prefix = "sumo:";
  if (controller.rfind(prefix, 0) != 0) return "";
  const std::string type = controller.substr(prefix.size());
  if (type != "allway_stop" && type != "priority" && type != "traffic_light")
    throw ConfigError(
        "", "", "--controller: '" + controller + "' is not allowed; allowed: " + kSumoBaselines);
  return type;
}

std::unique_ptr<sim::Backend> make_backend(sim::BackendKind backend,
                                           const sim::ScenarioConfig& scenario, std::uint64_t seed,
                                           const std::string& sumo_junction) {
  if (backend == sim::BackendKind::kBuiltin) {
    if (!sumo_junction.empty())
      throw ConfigError("", "", "--controller sumo:" + sumo_junction + " needs --backend sumo");
    return std::make_unique<sim::World>(scenario, seed);
  }
  SumoBackendOptions o;
  if (!sumo_junction.empty()) {
    o.junction_type = sumo_junction;
    o.sumo_drives = true;
  }
  return std::make_unique<SumoBackend>(scenario, seed, o);
}

}  // namespace sacrwb::sumo
