#include "sacrwb/experiment/analyze.h"

#include <filesystem>
#include <fstream>
#include <limits>

#include "checkpoint.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/core/bool_buffer.h"
#include "sacrwb/core/error.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;
namespace {

std::unique_ptr<agents::RiskPredictor> load_predictor(const std::string& run_dir,
                                                      TrainConfig* cfg_out) {
  const fs::path dir(run_dir);
  if (!fs::exists(dir / kConfigFile))
    throw ConfigError("", "", "--run: " + run_dir + " is not a run directory (no config.toml)");
  TrainConfig cfg = load_train_config((dir / kConfigFile).string(), {});
  if (!cfg.uses_risk()) throw Error(run_dir + ": variant no-risk has no risk predictor");
  torch::serialize::InputArchive in;
  load_archive(in, (dir / kCheckpointFile).string());
  torch::serialize::InputArchive risk_in;
  if (!in.try_read("risk", risk_in)) throw Error(run_dir + ": checkpoint has no risk predictor");
  const int dim = env::obs_dim(cfg.env.obs);
  auto p = std::make_unique<agents::RiskPredictor>(cfg.risk_for_variant(), dim, 0);
  p->load(risk_in);
  if (p->replay().risk().size() == 0)
    throw Error(run_dir +
                ": the checkpoint holds no risk sequences (train with "
                "train.save_replay = true)");
  if (cfg_out) *cfg_out = cfg;
  return p;
}

void write_matrix(const fs::path& path, const torch::Tensor& m) {
  std::ofstream out(path);
  out.precision(8);
  const auto a = m.accessor<float, 2>();
  for (std::int64_t i = 0; i < m.size(0); ++i) {
    for (std::int64_t j = 0; j < m.size(1); ++j) {
      if (j) out << ',';
      if (std::isinf(a[i][j]))
        out << (a[i][j] < 0 ? "-inf" : "inf");
      else
        out << a[i][j];
    }
    out << '\n';
  }
}

}  // namespace

AttentionReport analyze_attention(const std::string& run_dir, std::int64_t sample) {
  auto p = load_predictor(run_dir, nullptr);
  const auto& buf = p->replay().risk();
  const std::int64_t n = p->config().history, d = p->dim();
  torch::Tensor x = torch::empty({1, n, d});
  torch::Tensor valid = torch::empty({1, n}, torch::kBool);
  if (sample < 0) {  // default: the first stored sequence with a full history
    std::int64_t best_len = -1;
    for (std::int64_t i = 0; i < buf.size() && best_len < n; ++i) {
      buf.get(i, x.data_ptr<float>(), valid.data_ptr<bool>());
      const std::int64_t len = valid.sum().item<std::int64_t>();
      if (len > best_len) {
        best_len = len;
        sample = i;
      }
    }
  }
  if (sample >= buf.size())
    throw ConfigError("", "",
                      "--sample: " + std::to_string(sample) + " is outside [0, " +
                          std::to_string(buf.size() - 1) + "]");
  buf.get(sample, x.data_ptr<float>(), valid.data_ptr<bool>());
  std::vector<nn::AttentionMap> maps;
  torch::NoGradGuard no_grad;
  p->model()->eval();
  const torch::Tensor logit = p->model()->forward(x, valid, &maps);

  AttentionReport r;
  r.out_dir = (fs::path(run_dir) / "analysis").string();
  fs::create_directories(r.out_dir);
  r.sample = sample;
  r.valid_steps = valid.sum().item<std::int64_t>();
  r.layers = static_cast<std::int64_t>(maps.size());
  r.heads = maps.empty() ? 0 : maps[0].weights.size(1);
  r.risk = torch::sigmoid(logit).item<double>();
  for (std::size_t l = 0; l < maps.size(); ++l) {
    for (std::int64_t h = 0; h < r.heads; ++h) {
      const std::string stem = "attention_l" + std::to_string(l) + "_h" + std::to_string(h) + "_";
      write_matrix(fs::path(r.out_dir) / (stem + "raw.csv"), maps[l].raw[0][h]);
      write_matrix(fs::path(r.out_dir) / (stem + "bias.csv"), maps[l].bias[0][h].contiguous());
      write_matrix(fs::path(r.out_dir) / (stem + "biased.csv"), maps[l].biased[0][h]);
      write_matrix(fs::path(r.out_dir) / (stem + "weights.csv"), maps[l].weights[0][h]);
    }
    const torch::Tensor last = maps[l].weights[0].select(1, n - 1).mean(0);  // [N]
    std::vector<double> w(static_cast<std::size_t>(n));
    for (std::int64_t j = 0; j < n; ++j) w[j] = last[j].item<double>();
    r.last_query_weights.push_back(w);
  }
  return r;
}

SensitivityReport analyze_sensitivity(const std::string& run_dir, std::int64_t points) {
  TrainConfig cfg;
  auto p = load_predictor(run_dir, &cfg);
  const auto& buf = p->replay().risk();
  const std::int64_t n = p->config().history, d = p->dim();
  // The riskiest stored situation, by the predictor's own judgement.
  std::vector<float> all(static_cast<std::size_t>(buf.size() * n * d));
  BoolBuffer valid(static_cast<std::size_t>(buf.size() * n));
  for (std::int64_t i = 0; i < buf.size(); ++i)
    buf.get(i, all.data() + i * n * d, valid.data() + i * n);
  const auto risk = p->predict(all.data(), valid.data(), buf.size());
  // Prefer situations where braking can still matter: the ego at least 15 m before the line
  // (stopping from 10 m/s at 3 m/s^2 takes 16.7 m). The observation's first float is d/30.
  constexpr float kMinDistanceShare = 0.5f;
  std::int64_t best = -1;
  for (int pass = 0; pass < 2 && best < 0; ++pass)
    for (std::int64_t i = 0; i < buf.size(); ++i) {
      const float d_share = all[i * n * d + (n - 1) * d];
      if (pass == 0 && d_share < kMinDistanceShare) continue;
      if (best < 0 || risk[i] > risk[best]) best = i;
    }

  std::vector<float> sweep(static_cast<std::size_t>(points * n * d));
  BoolBuffer sweep_valid(static_cast<std::size_t>(points * n));
  const double acc_max = cfg.env.reward.acc_max_mps2;
  for (std::int64_t k = 0; k < points; ++k) {
    std::copy_n(all.data() + best * n * d, n * d, sweep.data() + k * n * d);
    std::copy_n(valid.data() + best * n, n, sweep_valid.data() + k * n);
    const double a = -1.0 + 2.0 * k / static_cast<double>(points - 1);
    sweep[k * n * d + (n - 1) * d + (d - 1)] = static_cast<float>(a);  // the last action
  }
  const auto p_sweep = p->predict(sweep.data(), sweep_valid.data(), points);
  SensitivityReport r;
  const fs::path dir = fs::path(run_dir) / "analysis";
  fs::create_directories(dir);
  r.path = (dir / "sensitivity.csv").string();
  std::ofstream out(r.path);
  out << "acc_mps2,risk\n";
  for (std::int64_t k = 0; k < points; ++k) {
    const double acc = acc_max * (-1.0 + 2.0 * k / static_cast<double>(points - 1));
    r.curve.push_back({acc, p_sweep[k]});
    out << acc << ',' << p_sweep[k] << '\n';
  }
  return r;
}

}  // namespace sacrwb::experiment
