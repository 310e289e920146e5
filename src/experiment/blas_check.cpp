#include <torch/version.h>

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

std::string software_versions() {
#if defined(__clang__)
  const std::string compiler = std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  const std::string compiler = "GCC " + std::to_string(__GNUC__) + "." +
                               std::to_string(__GNUC_MINOR__) + "." +
                               std::to_string(__GNUC_PATCHLEVEL__);
#else
  const std::string compiler = "unknown";
#endif
  const std::string blas = check_blas(false);
  return std::string("LibTorch: ") + TORCH_VERSION + "\ncompiler: " + compiler +
         "\nBLAS: " + (blas.empty() ? std::string("none mapped") : blas) + "\n";
}

}  // namespace sacrwb::experiment
