// Run checkpoints: atomic archive I/O, the trained networks of a checkpoint, and export.
#include "checkpoint.h"

#include <filesystem>

#include "sacrwb/agents/dqn.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/error.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/policy.h"

namespace sacrwb::experiment {

void save_archive_atomically(torch::serialize::OutputArchive& archive, const std::string& path) {
  const std::string tmp = path + ".tmp";
  archive.save_to(tmp);
  std::filesystem::rename(tmp, path);
}

void load_archive(torch::serialize::InputArchive& archive, const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no checkpoint (train first)");
  try {
    archive.load_from(path);
    torch::Tensor version;
    archive.read("format", version);
    if (version.item<std::int64_t>() != kCheckpointVersion)
      throw Error(path + ": checkpoint format " + std::to_string(version.item<std::int64_t>()) +
                  ", this build reads " + std::to_string(kCheckpointVersion));
  } catch (const c10::Error& e) {
    throw Error(path + ": not a readable sacrwb checkpoint (" +
                std::string(e.what_without_backtrace()) + ")");
  }
}

std::unique_ptr<agents::Dqn> load_q_network(torch::serialize::InputArchive& in,
                                            const std::string& run_dir, const TrainConfig& cfg) {
  agents::DqnConfig dc = cfg.dqn;
  dc.replay_capacity = 1000;
  const int wdim = env::obs_dim(cfg.env.obs);
  auto dqn = std::make_unique<agents::Dqn>(wdim, 2, dc, 0);
  torch::serialize::InputArchive dqn_in;
  if (!in.try_read("dqn", dqn_in)) throw Error(run_dir + ": checkpoint has no Q-network");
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
  if (!in.try_read("sac", sac_in)) throw Error(run_dir + ": checkpoint has no SAC policy");
  try {
    sac->load_actor(sac_in);
  } catch (const c10::Error& e) {
    throw Error(run_dir + ": checkpoint does not match the run's config (" +
                std::string(e.what_without_backtrace()) + ")");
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
  torch::serialize::InputArchive in;
  load_archive(in, (src / kCheckpointFile).string());
  torch::serialize::OutputArchive out, agent;
  out.write("format", torch::tensor(kCheckpointVersion));
  if (cfg.algorithm == Algorithm::kWang) {
    torch::serialize::OutputArchive q;
    load_q_network(in, run_dir, cfg)->save_q(q);
    agent.write("q", q);
    out.write("dqn", agent);
  } else {
    load_actor(in, run_dir, cfg)->save_actor(agent);
    out.write("sac", agent);
  }
  fs::create_directories(dst);
  for (const char* f : {kConfigFile, kMetricsFile})
    if (fs::exists(src / f)) fs::copy_file(src / f, dst / f, fs::copy_options::overwrite_existing);
  save_archive_atomically(out, (dst / kCheckpointFile).string());
  return fs::file_size(dst / kCheckpointFile);
}

}  // namespace sacrwb::experiment
