// `sacrwb compare` and `sacrwb ablate` (stub, being written).
#include "commands.h"

namespace sacrwb::cli {

Runner add_compare(CLI::App& app) {
  app.add_subcommand("compare", "(not yet available)");
  return [] { return kExitFailure; };
}

Runner add_ablate(CLI::App& app) {
  app.add_subcommand("ablate", "(not yet available)");
  return [] { return kExitFailure; };
}

}  // namespace sacrwb::cli
