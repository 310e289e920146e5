// `sacrwb replay` (stub, being written).
#include "commands.h"

namespace sacrwb::cli {

Runner add_replay(CLI::App& app) {
  app.add_subcommand("replay", "(not yet available)");
  return [] { return kExitFailure; };
}

}  // namespace sacrwb::cli
