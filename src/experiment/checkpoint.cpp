// Run checkpoints: atomic archive I/O, the trained networks of a checkpoint, and export.
#include "checkpoint.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "sacrwb/agents/archive_io.h"
#include "sacrwb/agents/dqn.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/checkpoint_file.h"
#include "sacrwb/core/error.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/policy.h"

namespace sacrwb::experiment {

void save_archive_atomically(torch::serialize::OutputArchive& archive, const std::string& path) {
  std::ostringstream payload;
  try {
    archive.save_to(payload);
  } catch (const c10::Error& e) {
    throw Error(path + ": cannot serialise the checkpoint (" +
                std::string(e.what_without_backtrace()) + ")");
  }
  write_checkpoint_file(path, payload.str());
}

void load_archive(torch::serialize::InputArchive& archive, const std::string& path) {
  load_archive_payload(archive, read_checkpoint_file(path), path);
}

void load_archive_payload(torch::serialize::InputArchive& archive, const std::string& payload,
                          const std::string& path) {
  try {
    archive.load_from(payload.data(), payload.size());
  } catch (const c10::Error& e) {
    throw InputError(path + ": not a readable sacrwb checkpoint (" +
                     std::string(e.what_without_backtrace()) + ")");
  } catch (const std::exception& e) {  // LibTorch's unpickler also throws std::out_of_range
    throw InputError(path + ": not a readable sacrwb checkpoint (" + std::string(e.what()) + ")");
  }
}

void write_run_counters(torch::serialize::OutputArchive& out, const RunCounters& c) {
  out.write("counters", torch::tensor({c.episodes, c.env_steps}, torch::kInt64));
  out.write("state", torch::tensor({c.credit, c.wall_s}, torch::kFloat64));
}

RunCounters read_run_counters(torch::serialize::InputArchive& in) {
  const std::vector<std::int64_t> counts = agents::read_int64s(in, "counters", 2);
  const std::vector<double> state = agents::read_doubles(in, "state", 2);
  RunCounters c{counts[0], counts[1], state[0], state[1]};
  if (c.episodes < 0 || c.env_steps < 0 || !std::isfinite(c.credit) || !std::isfinite(c.wall_s) ||
      c.wall_s < 0)
    throw Error("checkpoint counters are out of range (episodes " + std::to_string(c.episodes) +
                ", env steps " + std::to_string(c.env_steps) + ")");
  return c;
}

std::unique_ptr<agents::Dqn> load_q_network(torch::serialize::InputArchive& in,
                                            const std::string& run_dir, const TrainConfig& cfg) {
  agents::DqnConfig dc = cfg.dqn;
  dc.replay_capacity = 1000;
  const int wdim = env::obs_dim(cfg.env.obs);
  auto dqn = std::make_unique<agents::Dqn>(wdim, 2, dc, 0);
  torch::serialize::InputArchive dqn_in;
  if (!in.try_read("dqn", dqn_in)) throw InputError(run_dir + ": checkpoint has no Q-network");
  torch::serialize::InputArchive q_only;
  dqn_in.read("q", q_only);
  dqn->load_q(q_only);
  return dqn;
}

std::unique_ptr<agents::Sac> load_actor(torch::serialize::InputArchive& in,
                                        const std::string& run_dir, const TrainConfig& cfg) {
  agents::SacConfig sc = cfg.sac;
  sc.replay_capacity = 1000;
  const int dim = env::obs_dim(cfg.env.obs);
  auto sac = std::make_unique<agents::Sac>(dim, sc, 0);
  torch::serialize::InputArchive sac_in;
  if (!in.try_read("sac", sac_in)) throw InputError(run_dir + ": checkpoint has no SAC policy");
  try {
    sac->load_actor(sac_in);
  } catch (const c10::Error& e) {
    throw InputError(run_dir + ": checkpoint does not match the run's config (" +
                     std::string(e.what_without_backtrace()) + ")");
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(run_dir + ": " + e.what());
  }
  return sac;
}

std::uintmax_t export_policy(const std::string& run_dir, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const fs::path src(run_dir), dst(out_dir);
  if (!fs::exists(src / kConfigFile))
    throw ConfigError("", "", "--run: " + run_dir + " is not a run directory (no config.toml)");
  if (fs::weakly_canonical(src) == fs::weakly_canonical(dst))
    throw ConfigError("", "", "--out: must differ from --run");
  const TrainConfig cfg = load_train_config((src / kConfigFile).string(), {});
  torch::serialize::OutputArchive out, agent;
  read_checkpoint((src / kCheckpointFile).string(), [&](torch::serialize::InputArchive& in) {
    if (cfg.algorithm == Algorithm::kWang) {
      torch::serialize::OutputArchive q;
      load_q_network(in, run_dir, cfg)->save_q(q);
      agent.write("q", q);
      out.write("dqn", agent);
    } else {
      load_actor(in, run_dir, cfg)->save_actor(agent);
      out.write("sac", agent);
    }
  });
  fs::create_directories(dst);
  for (const char* f : {kConfigFile, kMetricsFile})
    if (fs::exists(src / f)) fs::copy_file(src / f, dst / f, fs::copy_options::overwrite_existing);
  save_archive_atomically(out, (dst / kCheckpointFile).string());
  return fs::file_size(dst / kCheckpointFile);
}

}  // namespace sacrwb::experiment
