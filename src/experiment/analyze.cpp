#include "sacrwb/experiment/analyze.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "branching.h"
#include "checkpoint.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/bool_buffer.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/files.h"
#include "sacrwb/core/progress_meter.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {
namespace {
// A checkpoint without the predictor is most often an exported model (the shipped ones are):
// export keeps the policy alone.
constexpr const char* kNoPredictorHelp =
    "checkpoint has no risk predictor (an exported model keeps the policy alone, as the shipped "
    "models/ do); analyze the training run itself, or train one: sacrwb train --config "
    "configs/quick.toml --out runs/q, then sacrwb analyze risk-eval --run runs/q";
}  // namespace
namespace fs = std::filesystem;
namespace {

std::unique_ptr<agents::RiskPredictor> load_predictor(const std::string& run_dir,
                                                      TrainConfig* cfg_out) {
  const fs::path dir(run_dir);
  TrainConfig cfg = load_train_config(run_config_path(run_dir), {});
  if (!cfg.uses_risk())
    throw InputError(run_dir +
                     ": variant no-risk has no risk predictor; analyze a run trained "
                     "with variant full or no-bias (the quick preset: sacrwb train --config "
                     "configs/quick.toml --out runs/q)");
  auto p = std::make_unique<agents::RiskPredictor>(cfg.risk_for_variant(), cfg.risk_state_dim(), 0);
  const std::string path = (dir / kCheckpointFile).string();
  read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
    torch::serialize::InputArchive risk_in;
    if (!in.try_read("risk", risk_in)) throw InputError(path + ": " + kNoPredictorHelp);
    p->load(risk_in);
  });
  if (p->replay().risk().size() == 0)
    throw InputError(run_dir +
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
  if (points < 2)
    throw ConfigError("", "", "--points: " + std::to_string(points) + " is below 2 (a sweep)");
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

// ---- Ground-truth evaluation ----------------------------------------------------------------

double roc_auc(const std::vector<float>& p, const std::vector<char>& y) {
  if (p.size() != y.size())
    throw Error("roc_auc: " + std::to_string(p.size()) + " scores for " + std::to_string(y.size()) +
                " labels");
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&p](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  // Mann-Whitney: the positives' mean rank, tied scores sharing their mean rank.
  double positive_ranks = 0.0;
  std::int64_t positives = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j < order.size() && p[order[j]] == p[order[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + 1 + j);  // ranks i+1 .. j
    for (std::size_t k = i; k < j; ++k)
      if (y[order[k]]) {
        positive_ranks += mean_rank;
        ++positives;
      }
    i = j;
  }
  const auto negatives = static_cast<std::int64_t>(p.size()) - positives;
  if (positives == 0 || negatives == 0) return std::nan("");
  const double n1 = static_cast<double>(positives);
  return (positive_ranks - n1 * (n1 + 1.0) / 2.0) / (n1 * static_cast<double>(negatives));
}

Reliability reliability(const std::vector<float>& p, const std::vector<char>& y, int bins) {
  if (p.size() != y.size() || bins < 1)
    throw Error("reliability: " + std::to_string(p.size()) + " scores for " +
                std::to_string(y.size()) + " labels in " + std::to_string(bins) + " bins");
  Reliability r;
  r.bins.resize(static_cast<std::size_t>(bins));
  std::vector<double> sum_p(bins, 0.0), sum_y(bins, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int b = std::clamp(static_cast<int>(std::floor(p[i] * bins)), 0, bins - 1);
    ++r.bins[b].count;
    sum_p[b] += p[i];
    sum_y[b] += y[i] ? 1.0 : 0.0;
  }
  for (int b = 0; b < bins; ++b) {
    ReliabilityBin& bin = r.bins[b];
    bin.lo = static_cast<double>(b) / bins;
    bin.hi = static_cast<double>(b + 1) / bins;
    if (bin.count == 0) continue;
    bin.mean_p = sum_p[b] / static_cast<double>(bin.count);
    bin.collision_share = sum_y[b] / static_cast<double>(bin.count);
    r.ece += static_cast<double>(bin.count) / static_cast<double>(p.size()) *
             std::fabs(bin.mean_p - bin.collision_share);
  }
  return r;
}

namespace {

// One branched decision point: the window of each candidate, its P and its outcome.
struct Situation {
  std::vector<float> windows;  // candidates x N x D
  BoolBuffer valid;            // candidates x N
  std::vector<float> p;
  std::vector<char> collision;
  std::vector<float> oracle_p;   // per candidate: share of resampled futures with a collision
  std::vector<float> kinematic;  // per candidate, with RiskEvalOptions::kinematic
  float policy_action = 0.0f;    // what the policy chose there
  std::int64_t episode = 0;      // the held-out episode
  bool decisive() const {
    const auto hits = std::count_if(collision.begin(), collision.end(), [](char c) { return c; });
    return hits > 0 && hits < static_cast<std::ptrdiff_t>(collision.size());
  }
};

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void validate(const std::string& run_dir, const RiskEvalOptions& o) {
  run_config_path(run_dir);
  if (o.episodes < 1) throw ConfigError("", "", "--episodes: must be at least 1");
  if (o.steps < 0) throw ConfigError("", "", "--steps: must be at least 0 (0: the run's length)");
  if (o.branch_every < 1.0) throw ConfigError("", "", "--branch-every: must be at least 1");
  if (o.points < 2) throw ConfigError("", "", "--points: must be at least 2");
  if (o.resamples < 0) throw ConfigError("", "", "--resamples: must be at least 0");
  if (o.bootstrap < 0) throw ConfigError("", "", "--bootstrap: must be at least 0");
  if (o.fit_half_steps < 0) throw ConfigError("", "", "--fit-half: must be at least 0");
  if (!(o.resample_speed_sd_mps >= 0.0 && o.resample_speed_sd_mps <= 10.0))
    throw ConfigError("", "", "--resample-speed-sd: must be in [0, 10] m/s");
}

// The run's config, set for judging its predictor.
TrainConfig risk_eval_config(const std::string& run_dir, const RiskEvalOptions& o) {
  TrainConfig cfg = load_train_config((fs::path(run_dir) / kConfigFile).string(), {});
  if (!cfg.uses_risk())
    throw InputError(run_dir +
                     ": variant no-risk has no risk predictor; analyze a run trained "
                     "with variant full or no-bias (the quick preset: sacrwb train --config "
                     "configs/quick.toml --out runs/q)");
  if (cfg.algorithm != kSacRwb)
    throw InputError(run_dir + ": risk-eval is for algorithm = \"sac\" runs (SAC-RWB)");
  // The labels' world: a stop in the box ends the vehicle as a collision (paper IV).
  cfg.scenario.world.mode = sim::WorldMode::kTraining;
  // Branching copies one world: a run trained on a grid is judged on one intersection, which is
  // all its predictor ever observes.
  cfg.scenario.network = sim::NetworkConfig{};
  if (o.steps > 0) cfg.env.episode_steps = o.steps;
  // No decision shield: the predictor is judged on the policy it was trained with.
  cfg.env.shield.mode = env::ShieldMode::kOff;
  return cfg;
}

agents::RiskConfig untrained_risk_config(const TrainConfig& cfg) {
  agents::RiskConfig rc = cfg.risk_for_variant();
  rc.buffer_size = 64;  // never trained here
  return rc;
}

// The run's policy and predictor in two copies of its world: `main` runs the episodes, `branch`
// replays each candidate from a snapshot of it.
struct RiskEvalRun {
  const RiskEvalOptions& o;
  const TrainConfig cfg;
  const agents::RiskConfig rc;
  agents::RiskPredictor predictor;
  std::unique_ptr<agents::Sac> sac;
  TrainingEnv main, branch;
  agents::TrajectoryLog log;
  const std::vector<float> candidates;
  BranchPolicy policy;
  const std::int64_t hist, d, sd, nc;
  Rng pick;
  std::vector<Situation> decisive;
  std::vector<float> every_p;  // every branched (situation, candidate), decisive or not
  std::vector<char> every_y;
  std::int64_t unseen = 0, stopped = 0, agreeing = 0, resampled = 0;
  RiskEvalReport r;

  RiskEvalRun(const std::string& run_dir, const RiskEvalOptions& options);
  std::int64_t episode = 0;  // the one running
  void branch_situation(int k, const std::vector<float>& actions);
  void resample(Situation& s, const TrainingEnv::Snapshot& from, int k, sim::VehicleId ego,
                const std::vector<float>& actions);
  void run_episode(std::int64_t ep);
};

RiskEvalRun::RiskEvalRun(const std::string& run_dir, const RiskEvalOptions& options)
    : o(options),
      cfg(risk_eval_config(run_dir, options)),
      rc(untrained_risk_config(cfg)),
      predictor(rc, cfg.risk_state_dim(), 0),
      main(cfg, sim::BackendKind::kBuiltin),
      branch(cfg, sim::BackendKind::kBuiltin),
      log(rc.history, cfg.risk_state_dim()),
      candidates(rc.candidate_actions()),
      hist(rc.history),
      d(predictor.dim()),
      sd(d - 1),
      nc(static_cast<std::int64_t>(candidates.size())),
      pick(options.seed, 31) {
  const std::string path = (fs::path(run_dir) / kCheckpointFile).string();
  sac = read_checkpoint(path, [&](torch::serialize::InputArchive& in) {
    torch::serialize::InputArchive risk_in;
    if (!in.try_read("risk", risk_in)) throw InputError(path + ": " + kNoPredictorHelp);
    predictor.load_model(risk_in);
    return load_actor(in, run_dir, cfg);
  });
  policy = [this](const float* obs, int n) { return sac->act(obs, n, true); };
  r.episodes = o.episodes;
  r.candidates = nc;
}

// Agent k's situation, branched over every candidate and scored by the predictor; kept when
// decisive.
void RiskEvalRun::branch_situation(int k, const std::vector<float>& actions) {
  const double control_m = cfg.scenario.layout.control_distance_m;
  const TrainingEnv::Snapshot from = main.snapshot();
  Situation s;
  s.policy_action = actions[k];
  s.episode = episode;
  s.windows.resize(static_cast<std::size_t>(nc * hist * d));
  s.valid.resize(static_cast<std::size_t>(nc * hist));
  const sim::VehicleId ego = main.env.agent_ids()[k];
  const float* state = main.env.risk_observations().data() + k * sd;
  for (std::int64_t c = 0; c < nc; ++c) {
    const BranchOutcome out =
        run_branch(branch, from, k, candidates[c], actions, policy, rc.branch_horizon);
    s.collision.push_back(out.collision ? 1 : 0);
    if (out.collision) {
      // Was the vehicle it collided with out of the observation's reach (beyond the control
      // zone, or not yet in the world) when the decision was taken?
      const int pi = main.env.backend().index_of(out.partner);
      ++r.candidate_collisions;
      stopped += out.stopped_in_box ? 1 : 0;
      if (!out.stopped_in_box && (pi < 0 || main.env.backend().vehicles()[pi].d_m < -control_m))
        ++unseen;
    }
    log.window_with(ego, state, candidates[c], s.windows.data() + c * hist * d,
                    s.valid.data() + c * hist);
  }
  ++r.situations;
  s.p = predictor.predict(s.windows.data(), s.valid.data(), nc);
  if (o.kinematic) {
    std::vector<double> acc;
    for (float c : candidates) acc.push_back(c * cfg.env.reward.acc_max_mps2);
    s.kinematic = kinematic_scores({&main.env.backend().layout(), main.env.backend().vehicles(),
                                    main.env.backend().index_of(ego)},
                                   acc, cfg.scenario.world.v_max_mps);
  }
  every_p.insert(every_p.end(), s.p.begin(), s.p.end());
  every_y.insert(every_y.end(), s.collision.begin(), s.collision.end());
  if (!s.decisive()) return;
  resample(s, from, k, ego, actions);
  decisive.push_back(std::move(s));
}

// The oracle: each candidate again from the same present in other futures.
void RiskEvalRun::resample(Situation& s, const TrainingEnv::Snapshot& from, int k,
                           sim::VehicleId ego, const std::vector<float>& actions) {
  s.oracle_p.assign(static_cast<std::size_t>(nc), 0.0f);
  for (std::int64_t b = 0; b < o.resamples; ++b) {
    const TrainingEnv::Snapshot alt = with_resampled_future(
        from,
        derive_seed(derive_seed(o.seed, 50000 + static_cast<std::uint64_t>(r.situations)),
                    static_cast<std::uint64_t>(b)),
        o.resample_speed_sd_mps, ego, cfg.scenario.world.v_max_mps);
    for (std::int64_t c = 0; c < nc; ++c) {
      const bool hit =
          run_branch(branch, alt, k, candidates[c], actions, policy, rc.branch_horizon).collision;
      s.oracle_p[c] += hit ? 1.0f / static_cast<float>(o.resamples) : 0.0f;
      agreeing += hit == (s.collision[c] != 0) ? 1 : 0;
      ++resampled;
    }
  }
}

void RiskEvalRun::run_episode(std::int64_t ep) {
  const std::uint64_t seed = derive_seed(o.seed, 30000 + static_cast<std::uint64_t>(ep));
  main.reset(seed);
  branch.reset(seed);
  log.clear();
  episode = ep;
  while (!main.env.done()) {
    const int n = main.env.num_agents();
    const std::vector<float> actions =
        n > 0 ? policy(main.env.observations().data(), n) : std::vector<float>();
    const int k =
        main.env.steps() + rc.branch_horizon <= cfg.env.episode_steps
            ? pick_branch_agent(main.env.conflict_flags(), o.branch_every, rc.conflict_weight, pick)
            : -1;
    if (k >= 0) branch_situation(k, actions);
    const env::StepResult& step = main.step(actions);
    for (const env::Transition& t : step.transitions)
      log.append(t.id, main.env.prev_risk_row(step, t.obs_row), t.action);
    for (const env::Outcome& out : step.outcomes) log.forget(out.id);
  }
}

// The decisive situations as ranked by the predictor, the oracle or the kinematic scorer.
enum class By { kPredictor, kOracle, kKinematic };
std::vector<RankedSituation> ranked(const std::vector<Situation>& decisive, By by) {
  std::vector<RankedSituation> out;
  for (const Situation& s : decisive)
    out.push_back({by == By::kPredictor ? s.p
                   : by == By::kOracle  ? s.oracle_p
                                        : s.kinematic,
                   s.collision, s.episode});
  return out;
}

// A measure with its bootstrap interval.
Interval interval_of(const RiskEvalRun& e, const std::vector<RankedSituation>& s, std::uint64_t k,
                     double (*measure)(const std::vector<RankedSituation>&)) {
  return bootstrap_episodes(s, e.o.episodes, e.o.bootstrap, derive_seed(e.o.seed, 70000 + k),
                            measure);
}

RiskEvalReport::Scorer scorer_of(const RiskEvalRun& e, const std::string& name,
                                 const std::vector<RankedSituation>& s, std::uint64_t k) {
  return {name,
          safe_ranked_lower(s),
          within_situation_auc(s),
          pooled_auc(s),
          interval_of(e, s, k, safe_ranked_lower),
          interval_of(e, s, k + 1, within_situation_auc),
          interval_of(e, s, k + 2, pooled_auc)};
}

// The chance baselines and the kinematic scorer on the same situations.
void score_others(RiskEvalRun& e, const std::vector<RankedSituation>& by_predictor) {
  std::vector<float> policy_action;
  for (const Situation& s : e.decisive) policy_action.push_back(s.policy_action);
  std::uint64_t k = 10;
  for (ChanceRule rule : chance_rules()) {
    e.r.scorers.push_back(scorer_of(e, chance_rule_name(rule),
                                    scored_by(rule, by_predictor, e.candidates, policy_action), k));
    k += 3;
  }
  if (e.o.kinematic)
    e.r.scorers.push_back(scorer_of(e, "kinematic", ranked(e.decisive, By::kKinematic), k));
}

// The ceiling of fitting: a fresh predictor of the run's architecture fitted on the decisive
// situations of the even episodes (balanced batches, as in training) and scored on the odd
// ones. Whole episodes stay on one side, so no situation is seen on both.
void fit_on_half(RiskEvalRun& e) {
  const std::int64_t n = e.hist, d = e.d, nc = e.nc;
  std::vector<const Situation*> fit, test;
  for (const Situation& s : e.decisive) (s.episode % 2 == 0 ? fit : test).push_back(&s);
  e.r.fit_half_situations = static_cast<std::int64_t>(fit.size());
  e.r.fit_half_test_situations = static_cast<std::int64_t>(test.size());
  if (fit.empty() || test.empty()) return;
  const auto m = static_cast<std::int64_t>(fit.size()) * nc;
  std::vector<float> x, y;
  BoolBuffer valid(static_cast<std::size_t>(m * n));
  std::vector<std::int64_t> hits, misses;
  for (std::size_t i = 0; i < fit.size(); ++i) {
    const Situation& s = *fit[i];
    x.insert(x.end(), s.windows.begin(), s.windows.end());
    std::copy_n(s.valid.data(), nc * n, valid.data() + static_cast<std::int64_t>(i) * nc * n);
    for (std::int64_t c = 0; c < nc; ++c) {
      y.push_back(s.collision[c] ? 1.0f : 0.0f);
      (s.collision[c] ? hits : misses).push_back(static_cast<std::int64_t>(i) * nc + c);
    }
  }
  const torch::Tensor xs = torch::from_blob(x.data(), {m, n, d}, torch::kFloat32);
  const torch::Tensor vs = torch::from_blob(valid.data(), {m, n}, torch::kBool);
  const torch::Tensor ys = torch::from_blob(y.data(), {m, 1}, torch::kFloat32);
  agents::RiskPredictor fresh(e.rc, e.cfg.risk_state_dim(), derive_seed(e.o.seed, 80000));
  Rng draw(derive_seed(e.o.seed, 80001), 0);
  const std::int64_t half = std::max<std::int64_t>(1, e.rc.batch / 2);
  std::vector<std::int64_t> idx(static_cast<std::size_t>(2 * half));
  ProgressMeter progress("risk-eval fit-on-half", e.o.fit_half_steps, e.o.progress);
  double loss = 0.0;
  for (std::int64_t step = 0; step < e.o.fit_half_steps; ++step) {
    for (std::int64_t b = 0; b < 2 * half; ++b) {
      const std::vector<std::int64_t>& from = b < half ? hits : misses;
      idx[b] = from[draw.next_u64() % from.size()];
    }
    const torch::Tensor at = torch::tensor(idx, torch::kInt64);
    loss =
        fresh.train_step({xs.index_select(0, at), vs.index_select(0, at), ys.index_select(0, at)});
    progress.update(step + 1, "loss " + std::to_string(loss));
  }
  progress.finish("loss " + std::to_string(loss));
  std::vector<RankedSituation> fitted, judged;
  for (const Situation* s : fit)
    fitted.push_back(
        {fresh.predict(s->windows.data(), s->valid.data(), nc), s->collision, s->episode});
  for (const Situation* s : test)
    judged.push_back(
        {fresh.predict(s->windows.data(), s->valid.data(), nc), s->collision, s->episode});
  e.r.fit_half_train_auc = pooled_auc(fitted);
  e.r.scorers.push_back(scorer_of(e, "fit_on_half", judged, 40));
}

// AUC, ranking, calibration, the chance baselines and the oracle's bound over the decisive
// situations.
void score(RiskEvalRun& e) {
  const RiskEvalOptions& o = e.o;
  RiskEvalReport& r = e.r;
  const std::vector<Situation>& decisive = e.decisive;
  const std::vector<RankedSituation> by_predictor = ranked(decisive, By::kPredictor);
  if (o.resamples > 0 && !decisive.empty()) {
    const std::vector<RankedSituation> by_oracle = ranked(decisive, By::kOracle);
    r.oracle_auc = pooled_auc(by_oracle);
    // The oracle's scores tie often: a tie at the lowest counts as a pick at random among them.
    r.oracle_safe_ranked_lower = safe_ranked_lower(by_oracle);
    r.oracle_within_auc = within_situation_auc(by_oracle);
    r.outcome_agreement = static_cast<double>(e.agreeing) / static_cast<double>(e.resampled);
  }
  r.decisive_situations = static_cast<std::int64_t>(decisive.size());
  r.auc = pooled_auc(by_predictor);
  r.auc_all = roc_auc(e.every_p, e.every_y);
  auto of_collisions = [&r](std::int64_t n) {
    return r.candidate_collisions > 0
               ? static_cast<double>(n) / static_cast<double>(r.candidate_collisions)
               : std::nan("");
  };
  r.unseen_partner_share = of_collisions(e.unseen);
  r.stopped_in_box_share = of_collisions(e.stopped);
  std::vector<float> all_p;
  std::vector<char> all_y;
  for (const Situation& s : decisive) {
    all_p.insert(all_p.end(), s.p.begin(), s.p.end());
    all_y.insert(all_y.end(), s.collision.begin(), s.collision.end());
  }
  const Reliability rel = reliability(all_p, all_y, 10);
  r.bins = rel.bins;
  r.ece = decisive.empty() ? std::nan("") : rel.ece;
  r.safe_ranked_lower = safe_ranked_lower(by_predictor);
  r.within_auc = within_situation_auc(by_predictor);
  r.auc_ci = interval_of(e, by_predictor, 0, pooled_auc);
  r.safe_ranked_lower_ci = interval_of(e, by_predictor, 1, safe_ranked_lower);
  r.within_auc_ci = interval_of(e, by_predictor, 2, within_situation_auc);
  score_others(e, by_predictor);
  if (o.fit_half_steps > 0) fit_on_half(e);
}

// The sensitivity sweep of every decisive situation: its last action from -1 to 1.
void sweep_sensitivity(RiskEvalRun& e) {
  const RiskEvalOptions& o = e.o;
  const std::int64_t hist = e.hist, d = e.d, sd = e.sd;
  const double acc_max = e.cfg.env.reward.acc_max_mps2;
  std::vector<std::vector<double>> sweep(static_cast<std::size_t>(o.points));
  for (const Situation& s : e.decisive) {
    std::vector<float> x(static_cast<std::size_t>(o.points * hist * d));
    BoolBuffer valid(static_cast<std::size_t>(o.points * hist));
    for (std::int64_t k = 0; k < o.points; ++k) {
      std::copy_n(s.windows.data(), hist * d, x.data() + k * hist * d);
      std::copy_n(s.valid.data(), hist, valid.data() + k * hist);
      x[k * hist * d + (hist - 1) * d + sd] = static_cast<float>(
          -1.0 + 2.0 * static_cast<double>(k) / static_cast<double>(o.points - 1));
    }
    const std::vector<float> p = e.predictor.predict(x.data(), valid.data(), o.points);
    for (std::int64_t k = 0; k < o.points; ++k) sweep[k].push_back(p[k]);
  }
  if (e.decisive.empty()) return;
  for (std::int64_t k = 0; k < o.points; ++k) {
    const std::vector<double>& v = sweep[k];
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    e.r.sensitivity.push_back(
        {acc_max * (-1.0 + 2.0 * static_cast<double>(k) / static_cast<double>(o.points - 1)), mean,
         percentile(v, 0.1), percentile(v, 0.9)});
  }
}

// risk_eval.json, risk_eval_reliability.csv and risk_eval_sensitivity.csv.
void write_risk_eval(RiskEvalReport& r, const fs::path& out_dir) {
  fs::create_directories(out_dir);
  r.json_path = (out_dir / "risk_eval.json").string();
  std::string json = "{";
  for (const auto& [key, value] : risk_eval_numbers(r))
    json += (json.size() > 1 ? ", \"" : "\"") + key + "\": " + json_number(value);
  write_text_atomically(r.json_path, json + "}\n");
  std::ostringstream rel_csv;
  rel_csv << "bin_lo,bin_hi,count,mean_p,collision_share\n";
  for (const ReliabilityBin& b : r.bins)
    rel_csv << b.lo << ',' << b.hi << ',' << b.count << ',' << b.mean_p << ',' << b.collision_share
            << '\n';
  r.reliability_path = (out_dir / "risk_eval_reliability.csv").string();
  write_text_atomically(r.reliability_path, rel_csv.str());
  std::ostringstream sens_csv;
  sens_csv << "acc_mps2,mean_risk,p10_risk,p90_risk\n";
  for (const auto& row : r.sensitivity)
    sens_csv << row[0] << ',' << row[1] << ',' << row[2] << ',' << row[3] << '\n';
  r.sensitivity_path = (out_dir / "risk_eval_sensitivity.csv").string();
  write_text_atomically(r.sensitivity_path, sens_csv.str());
}

}  // namespace

std::vector<std::pair<std::string, double>> risk_eval_numbers(const RiskEvalReport& r) {
  std::vector<std::pair<std::string, double>> out = {
      {"auc", r.auc},
      {"safe_ranked_lower", r.safe_ranked_lower},
      {"ece", r.ece},
      {"decisive_situations", static_cast<double>(r.decisive_situations)},
      {"within_auc", r.within_auc}};
  auto with_interval = [&out](const std::string& key, const Interval& ci) {
    out.push_back({key + "_lo", ci.lo});
    out.push_back({key + "_hi", ci.hi});
  };
  with_interval("auc", r.auc_ci);
  with_interval("safe_ranked_lower", r.safe_ranked_lower_ci);
  with_interval("within_auc", r.within_auc_ci);
  for (const RiskEvalReport::Scorer& b : r.scorers) {
    out.push_back({b.name + "_safe_ranked_lower", b.safe_ranked_lower});
    with_interval(b.name + "_safe_ranked_lower", b.safe_ranked_lower_ci);
    out.push_back({b.name + "_within_auc", b.within_auc});
    with_interval(b.name + "_within_auc", b.within_auc_ci);
    out.push_back({b.name + "_auc", b.auc});
    with_interval(b.name + "_auc", b.auc_ci);
  }
  if (r.fit_half_situations + r.fit_half_test_situations > 0) {
    out.push_back({"fit_half_train_auc", r.fit_half_train_auc});
    out.push_back({"fit_half_situations", static_cast<double>(r.fit_half_situations)});
    out.push_back({"fit_half_test_situations", static_cast<double>(r.fit_half_test_situations)});
  }
  return out;
}

RiskEvalReport analyze_risk_eval(const std::string& run_dir, const RiskEvalOptions& o) {
  validate(run_dir, o);
  RiskEvalRun e(run_dir, o);
  ProgressMeter progress("risk-eval", o.episodes, o.progress);
  for (std::int64_t ep = 0; ep < o.episodes; ++ep) {
    e.run_episode(ep);
    progress.update(ep + 1, std::to_string(e.decisive.size()) + " decisive of " +
                                std::to_string(e.r.situations) + " branched situations");
  }
  progress.finish(std::to_string(e.decisive.size()) + " decisive situations");
  score(e);
  sweep_sensitivity(e);
  write_risk_eval(e.r, o.out_dir.empty() ? fs::path(run_dir) / "analysis" : fs::path(o.out_dir));
  return std::move(e.r);
}

}  // namespace sacrwb::experiment
