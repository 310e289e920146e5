#include "sacrwb/experiment/distributed.h"

#include <cstdlib>

#include "sacrwb/core/error.h"

namespace sacrwb::experiment {
namespace {

int parse_int(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0')
    throw ConfigError("", "", what + ": '" + text + "' is not an integer");
  return static_cast<int>(v);
}

}  // namespace

void DistributedOptions::read_environment() {
  auto env = [](const char* name) -> const char* { return std::getenv(name); };
  if (const char* w = env("WORLD_SIZE")) {
    world_size = parse_int(w, "WORLD_SIZE");
    enabled = true;
  }
  if (const char* r = env("RANK")) rank = parse_int(r, "RANK");
  if (const char* a = env("MASTER_ADDR")) master_addr = a;
  if (const char* p = env("MASTER_PORT")) master_port = parse_int(p, "MASTER_PORT");
}

void DistributedOptions::set_master(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw ConfigError("", "", "--master: '" + host_port + "' is not HOST:PORT");
  master_addr = host_port.substr(0, colon);
  master_port = parse_int(host_port.substr(colon + 1), "--master port");
}

void DistributedOptions::validate() const {
  if (world_size < 1)
    throw ConfigError("", "", "--world-size: " + std::to_string(world_size) + " is not >= 1");
  if (rank < 0 || rank >= world_size)
    throw ConfigError("", "",
                      "--rank: " + std::to_string(rank) + " is outside [0, " +
                          std::to_string(world_size - 1) + "] for world size " +
                          std::to_string(world_size));
  if (master_port < 1 || master_port > 65535)
    throw ConfigError("", "",
                      "--master: port " + std::to_string(master_port) + " is outside [1, 65535]");
  if (master_addr.empty()) throw ConfigError("", "", "--master: the host is empty");
  if (!(timeout_s >= 1.0 && timeout_s <= 86400.0))
    throw ConfigError("", "",
                      "--dist-timeout: " + std::to_string(timeout_s) + " s is outside [1, 86400]");
}

}  // namespace sacrwb::experiment
