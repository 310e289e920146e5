// The training config as `train --config FILE --set K=V` reads it. Input: a TOML file,
// optionally followed by a line "--set" and one override per line. Bad input must be an
// InputError (exit 2), and an accepted config must read back from its own config.toml.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "sacrwb/core/config.h"
#include "sacrwb/core/error.h"
#include "sacrwb/experiment/train_config.h"

using sacrwb::experiment::TrainConfig;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find("\n--set\n");
  const std::string toml = input.substr(0, split);
  std::vector<std::string> overrides;
  if (split != std::string::npos) {
    std::istringstream lines(input.substr(split + 7));
    for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  }
  std::string saved;
  try {
    TrainConfig cfg;
    const auto visit = sacrwb::config::visitor_of(cfg);
    sacrwb::config::load_toml_string(toml, "fuzz.toml", visit);
    for (const auto& o : overrides) sacrwb::config::apply_override(o, visit);
    cfg.validate();
    saved = sacrwb::config::to_toml(visit);
  } catch (const sacrwb::InputError&) {
    return 0;
  }
  // What a run directory keeps (config.toml) is read back to the same config: resume and eval
  // depend on it.
  TrainConfig again;
  const auto visit = sacrwb::config::visitor_of(again);
  sacrwb::config::load_toml_string(saved, "config.toml", visit);
  again.validate();
  if (sacrwb::config::to_toml(visit) != saved) std::abort();
  return 0;
}
