// Backends by name, for the commands that take `--backend builtin|sumo`, and SUMO's own
// junction control as baselines (`--controller sumo:TYPE`).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/sim/backend.h"
#include "sacrwb/sim/config.h"

namespace sacrwb::sumo {

// "sumo:allway_stop" -> "allway_stop"; "" when `controller` is not a SUMO baseline. Throws
// ConfigError for an unknown junction type.
std::string sumo_junction_of(const std::string& controller);
inline constexpr const char* kSumoBaselines = "sumo:allway_stop, sumo:priority, sumo:traffic_light";

// The backend of a scenario and world seed (the built-in World or a SumoBackend); with
// `sumo_junction` set, SUMO drives every vehicle on a junction of that type.
std::unique_ptr<sim::Backend> make_backend(sim::BackendKind backend,
                                           const sim::ScenarioConfig& scenario, std::uint64_t seed,
                                           const std::string& sumo_junction = "");

}  // namespace sacrwb::sumo
