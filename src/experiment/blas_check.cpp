#include <cstdio>
#include <fstream>
#include <string>

#include "sacrwb/experiment/policy.h"

namespace sacrwb::experiment {

std::string check_blas(bool warn) {
  // The BLAS mapped into this process; Debian selects it through the libblas.so.3 alternative.
  std::ifstream maps("/proc/self/maps");
  std::string line, found;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    if (path.find("libblas") != std::string::npos ||
        path.find("libopenblas") != std::string::npos) {
      found = path;
      if (path.find("openblas") != std::string::npos) break;
    }
  }
  if (warn && !found.empty() && found.find("openblas") == std::string::npos)
    std::fprintf(stderr,
                 "sacrwb: warning: LibTorch is using the reference BLAS (%s), about 4x slower; "
                 "install libopenblas0-pthread (scripts/setup.sh does)\n",
                 found.c_str());
  return found;
}

}  // namespace sacrwb::experiment
