#include "sacrwb/experiment/run_files.h"

#include <filesystem>

#include "sacrwb/core/data_path.h"
#include "sacrwb/core/error.h"

namespace sacrwb::experiment {

std::string run_config_path(const std::string& run_dir, const std::string& key,
                            const std::string& flag) {
  const std::filesystem::path path = std::filesystem::path(run_dir) / kConfigFile;
  if (!std::filesystem::exists(path))
    throw ConfigError("", key,
                      (flag.empty() ? "" : flag + ": ") + run_dir + " is not a run directory (no " +
                          kConfigFile + ")" + data_search_note(run_dir));
  return path.string();
}

}  // namespace sacrwb::experiment
