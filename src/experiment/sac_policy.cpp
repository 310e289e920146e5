// The trained SAC policy as a controller, and checkpoint file handling.
#include <dlfcn.h>
#include <malloc.h>

#include <filesystem>

#include "checkpoint.h"
#include "sacrwb/agents/dqn.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/error.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/env/wang.h"
#include "sacrwb/experiment/policy.h"
#include "shielding.h"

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

namespace {

// The controlled vehicles in the zone and their observations, for one batched forward pass;
// right turns (uncontrolled) are told to drive on.
struct AgentBatch {
  env::TrafficSummary summary;
  std::vector<int> index;
  std::vector<sim::MovementId> movement;
  std::vector<float> obs;
};

void collect_agents(const sim::TrafficView& view, const env::ObservationBuilder& builder,
                    sim::CommandSink& sink, AgentBatch& out) {
  const double control = view.config().layout.control_distance_m;
  const int dim = builder.dim();
  out.summary = builder.summarize(view);
  out.index.clear();
  out.movement.clear();
  out.obs.clear();
  const auto& vs = view.vehicles();
  for (int i = 0; i < static_cast<int>(vs.size()); ++i) {
    if (!vs[i].in_control_zone(control)) continue;
    if (vs[i].movement >= env::kDirections) {
      sink.set(i, sim::Command::free());
      continue;
    }
    out.index.push_back(i);
    out.movement.push_back(vs[i].movement);
    out.obs.resize(out.index.size() * dim);
    builder.write(out.summary, vs[i], out.obs.data() + (out.index.size() - 1) * dim);
  }
}

// A learned policy acting once per decision step on the observations of its agents.
class LearnedController : public control::Controller {
 public:
  explicit LearnedController(const TrainConfig& cfg) : cfg_(cfg) {}
  bool every_substep() const override { return false; }

 protected:
  // Builds this step's agent batch (the builder is made on first use, from the view's layout).
  const AgentBatch& observe(const sim::TrafficView& view, sim::CommandSink& sink) {
    if (!builder_)
      builder_ = std::make_unique<env::ObservationBuilder>(cfg_.env.obs, cfg_.env.reward,
                                                           view.config(), view.layout());
    collect_agents(view, *builder_, sink, batch_);
    return batch_;
  }
  TrainConfig cfg_;

 private:
  std::unique_ptr<env::ObservationBuilder> builder_;
  AgentBatch batch_;
};

// The SAC policy, behind the run's shield (shield.mode; off = the paper): the risk rule scores
// candidate actions with the run's predictor on each agent's (state, applied action) history.
class SacPolicyController final : public LearnedController {
 public:
  SacPolicyController(std::unique_ptr<agents::Sac> sac, std::unique_ptr<agents::RiskPredictor> risk,
                      const TrainConfig& cfg)
      : LearnedController(cfg),
        sac_(std::move(sac)),
        risk_(std::move(risk)),
        history_(cfg.risk.history, sac_->obs_dim()),
        shield_(cfg.env.shield, cfg.env.reward.acc_max_mps2,
                risk_ ? RiskModel([this](const float* x, const bool* valid, std::int64_t n) {
                  return risk_->predict(x, valid, n);
                })
                      : RiskModel()) {}
  std::string name() const override { return "sac"; }

  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    const AgentBatch& batch = observe(view, sink);
    const std::int64_t n = static_cast<std::int64_t>(batch.index.size());
    const std::vector<float> a = sac_->act(batch.obs.data(), n, true);
    if (!shield_.active()) {
      for (std::int64_t k = 0; k < n; ++k)
        sink.set(batch.index[k], sim::Command::accel(cfg_.env.reward.acc_max_mps2 * a[k]));
      return;
    }
    std::vector<sim::VehicleId> ids;
    for (int i : batch.index) ids.push_back(view.vehicles()[i].id);
    shield_.apply(view, ids, batch.obs.data(), a, history_,
                  view.config().world.decision_interval_s);
    const std::int64_t dim = sac_->obs_dim();
    for (std::int64_t k = 0; k < n; ++k) {
      sink.set(batch.index[k], shield_.commands()[k]);
      if (risk_) history_.append(ids[k], batch.obs.data() + k * dim, shield_.recorded()[k]);
    }
    // Agents are in the zone until they cross: histories of the others are complete.
    for (sim::VehicleId id : seen_)
      if (std::find(ids.begin(), ids.end(), id) == ids.end()) history_.forget(id);
    seen_ = ids;
  }

  void begin_episode() override {
    shield_.reset_counts();
    for (sim::VehicleId id : seen_) history_.forget(id);
    seen_.clear();
  }
  std::vector<std::pair<std::string, double>> episode_metrics() const override {
    return {{"shield_rate", shield_.rate()}};
  }

 private:
  std::unique_ptr<agents::Sac> sac_;
  std::unique_ptr<agents::RiskPredictor> risk_;
  agents::TrajectoryLog history_;
  std::vector<sim::VehicleId> seen_;
  DecisionShield shield_;
};

// The trained Wang et al. baseline: greedy go/stop from the DQN, then the conflict rule and the
// arbitration, once per decision step.
class WangPolicyController final : public LearnedController {
 public:
  WangPolicyController(std::unique_ptr<agents::Dqn> dqn, const TrainConfig& cfg)
      : LearnedController(cfg), dqn_(std::move(dqn)) {}
  std::string name() const override { return "wang"; }

  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    const AgentBatch& batch = observe(view, sink);
    const std::vector<int> choice =
        dqn_->act(batch.obs.data(), static_cast<std::int64_t>(batch.index.size()), 0.0);
    const env::WangDecision d = env::wang_decide(view.layout(), batch.summary, batch.movement,
                                                 choice, cfg_.env.reward.acc_max_mps2);
    for (std::size_t k = 0; k < batch.index.size(); ++k) sink.set(batch.index[k], d.commands[k]);
  }

 private:
  std::unique_ptr<agents::Dqn> dqn_;
};

// The trained networks of a run's checkpoint (full or exported), with a replay too small to
// matter: evaluation never learns.
std::unique_ptr<agents::Dqn> load_q_network(torch::serialize::InputArchive& in,
                                            const std::string& run_dir, const TrainConfig& cfg) {
  agents::DqnConfig dc = cfg.dqn;
  dc.replay_capacity = 1000;
  const int wdim = env::kBaseObsDim + (cfg.env.obs.movement_onehot ? 2 : 0);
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
  const int dim = env::kBaseObsDim + (cfg.env.obs.movement_onehot ? 2 : 0);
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

}  // namespace

std::unique_ptr<control::Controller> load_policy_controller(const std::string& run_dir,
                                                            const TrainConfig& cfg) {
  torch::serialize::InputArchive in;
  load_archive(in, (std::filesystem::path(run_dir) / kCheckpointFile).string());
  if (cfg.algorithm == "wang")
    return std::make_unique<WangPolicyController>(load_q_network(in, run_dir, cfg), cfg);
  // The risk shield needs the run's predictor, which only a full checkpoint holds.
  std::unique_ptr<agents::RiskPredictor> risk;
  if (cfg.env.shield.uses_risk() && cfg.uses_risk()) {
    agents::RiskConfig rc = cfg.risk_for_variant();
    rc.buffer_size = 64;  // the smallest: evaluation never trains it
    const int dim = env::kBaseObsDim + (cfg.env.obs.movement_onehot ? 2 : 0);
    risk = std::make_unique<agents::RiskPredictor>(rc, dim, 0);
    torch::serialize::InputArchive risk_in;
    if (!in.try_read("risk", risk_in))
      throw Error(run_dir + ": shield.mode = \"" + cfg.env.shield.mode +
                  "\" needs the risk predictor, and this checkpoint has none (an exported "
                  "policy? evaluate the training run)");
    risk->load_model(risk_in);
  }
  return std::make_unique<SacPolicyController>(load_actor(in, run_dir, cfg), std::move(risk), cfg);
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
  if (cfg.algorithm == "wang") {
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

namespace sacrwb::experiment {
void set_torch_threads(int threads) {
  torch::set_num_threads(threads);
  // glibc hands freed blocks above 128 KB straight back to the kernel, so every forward pass
  // page-faults its activations in again (a fifth of the predictor's time); keep them.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // LibTorch's setting does not reach OpenBLAS's own pool, whose idle threads spin and steal
  // the core from side-by-side processes; give it the same count.
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    f(threads);
}
}  // namespace sacrwb::experiment
