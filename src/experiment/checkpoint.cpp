// Run checkpoints: atomic archive I/O, the trained networks of a checkpoint, and export (as a
// checkpoint, or the actor as safetensors).
#include "checkpoint.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sacrwb/agents/archive_io.h"
#include "sacrwb/agents/dqn.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/checkpoint_file.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/algorithms.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/nn/sac_nets.h"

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

namespace {
namespace fs = std::filesystem;

// Keys that make the policy another function from observation to command: an export may
// change the setting a policy runs in, not the policy (whole sections end in '.').
constexpr const char* kPolicyKeys[] = {"algorithm",
                                       "variant",
                                       "obs.",
                                       "sac.",
                                       "dqn.",
                                       "risk.",
                                       "manager.policy",
                                       "manager.action",
                                       "manager.action_offset",
                                       "manager.action_scale",
                                       "manager.fixed_action",
                                       "reward.acc_max_mps2"};

// The config of the run an export reads, once both directories are checked, with the
// overrides applied.
TrainConfig export_source(const fs::path& src, const fs::path& dst,
                          const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    const std::string key = o.substr(0, o.find('='));
    for (const std::string policy_key : kPolicyKeys)
      if (policy_key.back() == '.' ? key.rfind(policy_key, 0) == 0 : key == policy_key)
        throw ConfigError("", key,
                          "is part of the exported policy; --set changes only the setting it "
                          "runs in (the scenario, the safety layer)");
  }
  run_config_path(src.string());
  if (fs::weakly_canonical(src) == fs::weakly_canonical(dst))
    throw ConfigError("", "", "--out: must differ from --run");
  refuse_foreign_results_dir(dst.string(), "export", "use another --out");
  return load_train_config((src / kConfigFile).string(), overrides);
}

// The exported config.toml: the run's own, or with overrides the config they give.
std::string export_config_text(const fs::path& src, TrainConfig cfg,
                               const std::vector<std::string>& overrides) {
  if (!overrides.empty()) return config::to_toml(config::visitor_of(cfg));
  std::ifstream in(src / kConfigFile);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The config and the run's metrics.csv, beside the exported policy.
void write_run_files(const fs::path& src, const fs::path& dst, const std::string& config_text) {
  fs::create_directories(dst);
  write_text_atomically((dst / kConfigFile).string(), config_text);
  if (fs::exists(src / kMetricsFile))
    fs::copy_file(src / kMetricsFile, dst / kMetricsFile, fs::copy_options::overwrite_existing);
}

}  // namespace

void export_sac_actor(const std::string& run_dir, const TrainConfig& cfg, const std::string& path) {
  torch::serialize::OutputArchive out, agent;
  read_checkpoint(
      (fs::path(run_dir) / kCheckpointFile).string(),
      [&](torch::serialize::InputArchive& in) { load_actor(in, run_dir, cfg)->save_actor(agent); });
  out.write("sac", agent);
  save_archive_atomically(out, path);
}

void export_q_network(const std::string& run_dir, const TrainConfig& cfg, const std::string& path) {
  torch::serialize::OutputArchive out, agent, q;
  read_checkpoint(
      (fs::path(run_dir) / kCheckpointFile).string(),
      [&](torch::serialize::InputArchive& in) { load_q_network(in, run_dir, cfg)->save_q(q); });
  agent.write("q", q);
  out.write("dqn", agent);
  save_archive_atomically(out, path);
}

std::uintmax_t export_policy(const std::string& run_dir, const std::string& out_dir,
                             const std::vector<std::string>& overrides) {
  const fs::path src(run_dir), dst(out_dir);
  const TrainConfig cfg = export_source(src, dst, overrides);
  const LearnedAlgorithm& learner = learned_algorithm(cfg.algorithm);
  if (!learner.export_checkpoint)
    throw InputError(run_dir + ": algorithm = \"" + cfg.algorithm + "\" has no export");
  // A source checkpoint that cannot be read leaves no export directory behind.
  const bool existed = fs::exists(dst);
  fs::create_directories(dst);
  try {
    learner.export_checkpoint(run_dir, cfg, (dst / kCheckpointFile).string());
  } catch (...) {
    if (!existed) fs::remove_all(dst);
    throw;
  }
  write_run_files(src, dst, export_config_text(src, cfg, overrides));
  return fs::file_size(dst / kCheckpointFile);
}

// safetensors (docs/python.md): an 8-byte little-endian header length, a JSON header naming
// each tensor's dtype, shape and byte range, then the raw little-endian data. The architecture
// and the run's config go into the header's string-valued __metadata__.
std::uintmax_t export_safetensors(const std::string& run_dir, const std::string& out_dir,
                                  const std::vector<std::string>& overrides) {
  static_assert(sizeof(float) == 4, "safetensors F32");
  const fs::path src(run_dir), dst(out_dir);
  const TrainConfig cfg = export_source(src, dst, overrides);
  if (const LearnedAlgorithm& learner = learned_algorithm(cfg.algorithm); !learner.sac_actor)
    throw InputError(run_dir + ": --format safetensors exports a SAC actor; a " + learner.name +
                     " run holds " + learner.holds + " (use --format checkpoint)");
  if (cfg.manager.policy != ManagerPolicy::kLearned)
    throw InputError(run_dir + ": manager.policy = \"" + to_string(cfg.manager.policy) +
                     "\" has no actor to export");
  std::unique_ptr<agents::Sac> sac;
  read_checkpoint((src / kCheckpointFile).string(),
                  [&](torch::serialize::InputArchive& in) { sac = load_actor(in, run_dir, cfg); });
  const nn::SquashedGaussianActor& actor = sac->actor();

  nlohmann::ordered_json header;
  std::string data;
  std::vector<std::string> layers;
  for (const auto& item : actor->named_parameters()) {
    const torch::Tensor t = item.value().detach().to(torch::kFloat32).contiguous();
    const std::string name = "actor." + item.key();
    const std::size_t begin = data.size(), bytes = static_cast<std::size_t>(t.numel()) * 4;
    data.append(static_cast<const char*>(t.data_ptr()), bytes);
    header[name] = {
        {"dtype", "F32"}, {"shape", t.sizes().vec()}, {"data_offsets", {begin, begin + bytes}}};
    if (name.size() > 7 && name.compare(name.size() - 7, 7, ".weight") == 0)
      layers.push_back(name.substr(0, name.size() - 7));
  }
  const nlohmann::ordered_json arch = {
      {"kind", "squashed_gaussian_mlp"},
      {"obs_dim", sac->obs_dim()},
      {"hidden", cfg.sac.hidden},
      {"activation", "relu"},
      {"layers", layers},  // Linear layers in order, ReLU between them
      {"output",
       "mean = y[:, 0], log_std = clip(y[:, 1], log_std_min, log_std_max); "
       "deterministic action = tanh(mean), scaled by acc_max_mps2"},
      {"log_std_min", cfg.sac.log_std_min},
      {"log_std_max", cfg.sac.log_std_max},
      {"acc_max_mps2", cfg.env.reward.acc_max_mps2}};
  const std::string config_text = export_config_text(src, cfg, overrides);
  header["__metadata__"] = {{"format", "sacrwb-policy"},
                            {"algorithm", cfg.algorithm},
                            {"architecture", arch.dump()},
                            {"config", config_text}};
  std::string json = header.dump();
  json.append((8 - json.size() % 8) % 8, ' ');  // the data starts 8-byte aligned
  std::string file(8, '\0');
  std::uint64_t n = json.size();
  for (int k = 0; k < 8; ++k, n >>= 8)
    file[static_cast<std::size_t>(k)] = static_cast<char>(n & 0xff);
  file += json;
  file += data;
  write_run_files(src, dst, config_text);
  const fs::path out = dst / kSafetensorsFile;
  write_file_atomically(out.string(), file);
  return fs::file_size(out);
}

}  // namespace sacrwb::experiment
