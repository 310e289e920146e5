// `sacrwb report` (stub, being written).
#include "commands.h"

namespace sacrwb::cli {

Runner add_report(CLI::App& app) {
  app.add_subcommand("report", "(not yet available)");
  return [] { return kExitFailure; };
}

}  // namespace sacrwb::cli
