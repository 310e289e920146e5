// Run checkpoints: a torch archive inside the checksummed container of core/checkpoint_file.h,
// written atomically (a failed write keeps the previous file), read with every failure an
// InputError naming the file, and the trained networks they hold.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <utility>

#include "sacrwb/core/error.h"
#include "sacrwb/experiment/run_files.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::agents {
class Dqn;
class Sac;
}  // namespace sacrwb::agents

namespace sacrwb::experiment {

// Throws Error naming the file when it cannot be written; the previous file is kept.
void save_archive_atomically(torch::serialize::OutputArchive& archive, const std::string& path);
// Throws InputError naming the file when it is missing, fails the container's checks or is not
// a torch archive.
void load_archive(torch::serialize::InputArchive& archive, const std::string& path);
// The same from a payload already unpacked (core/checkpoint_file.h); `path` names it in errors.
void load_archive_payload(torch::serialize::InputArchive& archive, const std::string& payload,
                          const std::string& path);

// read(archive), with whatever it throws (an entry missing or of the wrong shape, LibTorch's own
// errors) turned into an InputError naming `path`. Returns what read returns.
template <typename Read>
auto read_entries(torch::serialize::InputArchive& in, const std::string& path, Read&& read) {
  try {
    return std::forward<Read>(read)(in);
  } catch (const InputError&) {
    throw;
  } catch (const c10::Error& e) {
    throw InputError(path + ": checkpoint does not hold what this run needs (" +
                     std::string(e.what_without_backtrace()) + ")");
  } catch (const std::exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

// Loads `path` and reads it with read_entries.
template <typename Read>
auto read_checkpoint(const std::string& path, Read&& read) {
  torch::serialize::InputArchive in;
  load_archive(in, path);
  return read_entries(in, path, std::forward<Read>(read));
}

// A training run's progress, saved with its networks.
struct RunCounters {
  std::int64_t episodes = 0;   // episodes done
  std::int64_t env_steps = 0;  // environment steps done
  double credit = 0.0;         // the outcome-credit carry-over (env/outcome_credit.h)
  double wall_s = 0.0;         // training wall time so far
};
void write_run_counters(torch::serialize::OutputArchive& out, const RunCounters& c);
// Throws Error unless the entries are there, of the right shape, and in range.
RunCounters read_run_counters(torch::serialize::InputArchive& in);

// The trained networks of a run's checkpoint (full or exported) for evaluation, with a replay
// too small to matter. Throws Error when the checkpoint lacks them or does not match the run's
// config (call them inside read_checkpoint, which names the file).
std::unique_ptr<agents::Dqn> load_q_network(torch::serialize::InputArchive& in,
                                            const std::string& run_dir, const TrainConfig& cfg);
std::unique_ptr<agents::Sac> load_actor(torch::serialize::InputArchive& in,
                                        const std::string& run_dir, const TrainConfig& cfg);

// The evaluation-only checkpoint of `sacrwb export` at `path`, from RUN_DIR/checkpoint.pt: the
// SAC actor alone (sac, safe-sac) or the Q-network alone (wang).
void export_sac_actor(const std::string& run_dir, const TrainConfig& cfg, const std::string& path);
void export_q_network(const std::string& run_dir, const TrainConfig& cfg, const std::string& path);

}  // namespace sacrwb::experiment
