// How a training process joins a data-parallel run (docs/distributed.md): torchrun's
// conventions (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT, LOCAL_RANK) or the same values as
// flags of `sacrwb train`. Torch-free: the process group itself lives in the experiment layer.
#pragma once

#include <string>

namespace sacrwb::experiment {

struct DistributedOptions {
  bool enabled = false;  // false: a plain single-process run (no process group at all)
  int rank = 0;
  int world_size = 1;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  // A collective, or joining the rendezvous, that takes longer fails with this message.
  double timeout_s = 60.0;

  // Takes what the environment sets (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT) and enables
  // the run when WORLD_SIZE is present; flags are applied after this and win. Throws
  // ConfigError for a value that is not a number.
  void read_environment();
  // "HOST:PORT" of the rendezvous store (rank 0 serves it).
  void set_master(const std::string& host_port);
  // Throws ConfigError for a rank outside [0, world size), a bad port or timeout.
  void validate() const;
};

}  // namespace sacrwb::experiment
