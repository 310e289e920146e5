#include "ordering_policy.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "checkpoint.h"
#include "sacrwb/agents/archive_io.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/nn/ordering_net.h"
#include "sacrwb/sim/world.h"

namespace sacrwb::experiment {
namespace {

using control::OrderingObservation;

// Scores this close to the least count as tied with it, vehicle-seconds.
constexpr double kScoreTie = 1e-9;

// Records the rollouts' labels and applies the driver's choices (or the rollouts').
class LabelRecorder final : public control::LookaheadController::Chooser {
 public:
  LabelRecorder(const control::ControlConfig& cfg, OrderingPolicy* driver)
      : cfg_(cfg), driver_(driver) {}
  bool wants_label(const sim::TrafficView&) override { return true; }
  Choice choose(const sim::TrafficView& view, const control::ZoneGuard& guard,
                const control::OrderingRules& rules,
                const control::LookaheadController::Decision& planner, bool) override {
    Choice choice{planner.chosen, planner.approach_blend};
    OrderingLabel label;
    label.approach_scored = !std::isnan(planner.approach_score);
    if (planner.candidates.size() < 2 && !label.approach_scored) return choice;
    label.observation =
        control::observe_ordering(view, guard, rules, planner.candidates, kOrderingReach_m);
    if (label.observation.rows() == 0) return choice;
    label.scores = planner.scores;
    label.chosen = planner.chosen;
    label.approach_blended = planner.approach_blend != cfg_.aim.approach_blend;
    if (driver_) {
      const OrderingPolicy::Pick pick = driver_->pick(label.observation);
      choice.candidate = pick.candidate;
      if (label.approach_scored)
        choice.approach_blend =
            pick.blend ? cfg_.lookahead.approach_blend : cfg_.aim.approach_blend;
    }
    labels.push_back(std::move(label));
    return choice;
  }
  std::vector<OrderingLabel> labels;

 private:
  control::ControlConfig cfg_;
  OrderingPolicy* driver_;
};

struct Batch {
  torch::Tensor vehicles, valid, flags, rules, candidate_valid;
};

Batch make_batch(const std::vector<const OrderingObservation*>& obs) {
  using O = OrderingObservation;
  const auto b = static_cast<std::int64_t>(obs.size());
  std::int64_t n = 1, c = 1;
  for (const O* o : obs) {
    n = std::max<std::int64_t>(n, o->rows());
    c = std::max<std::int64_t>(c, o->candidates);
  }
  Batch out;
  out.vehicles = torch::zeros({b, n, O::kNumFeatures});
  out.valid = torch::zeros({b, n}, torch::kBool);
  out.flags = torch::zeros({b, c, n, O::kNumFlags});
  out.rules = torch::zeros({b, c, O::kNumRules});
  out.candidate_valid = torch::zeros({b, c}, torch::kBool);
  auto vehicles = out.vehicles.accessor<float, 3>();
  auto valid = out.valid.accessor<bool, 2>();
  auto flags = out.flags.accessor<float, 4>();
  auto rules = out.rules.accessor<float, 3>();
  auto candidate_valid = out.candidate_valid.accessor<bool, 2>();
  for (std::int64_t i = 0; i < b; ++i) {
    const O& o = *obs[i];
    for (int r = 0; r < o.rows(); ++r) {
      valid[i][r] = true;
      for (int f = 0; f < O::kNumFeatures; ++f)
        vehicles[i][r][f] = o.vehicles[r * O::kNumFeatures + f];
    }
    for (int k = 0; k < o.candidates; ++k) {
      candidate_valid[i][k] = true;
      for (int q = 0; q < O::kNumRules; ++q) rules[i][k][q] = o.rules[k * O::kNumRules + q];
      for (int r = 0; r < o.rows(); ++r)
        for (int f = 0; f < O::kNumFlags; ++f)
          flags[i][k][r][f] = o.flag(k, r, static_cast<O::Flag>(f));
    }
  }
  return out;
}

// The candidates of `label` tied with its least score.
std::vector<int> best_candidates(const OrderingLabel& label) {
  const double least = *std::min_element(label.scores.begin(), label.scores.end());
  std::vector<int> out;
  for (int k = 0; k < static_cast<int>(label.scores.size()); ++k)
    if (label.scores[k] <= least + kScoreTie) out.push_back(k);
  return out;
}

// One label's targets per candidate: its regrets (expected regret), a softmax of its scores
// (a temperature) or an equal share of the least-scoring candidates (cross-entropy).
std::vector<float> targets(const OrderingLabel& label, const ImitationOptions& options) {
  std::vector<float> out(label.scores.size(), 0.0f);
  const double least = *std::min_element(label.scores.begin(), label.scores.end());
  if (options.expected_regret) {
    for (std::size_t k = 0; k < out.size(); ++k)
      out[k] = static_cast<float>(label.scores[k] - least);
  } else if (options.temperature_vs > 0) {
    double norm = 0;
    for (double sc : label.scores) norm += std::exp(-(sc - least) / options.temperature_vs);
    for (std::size_t k = 0; k < out.size(); ++k)
      out[k] =
          static_cast<float>(std::exp(-(label.scores[k] - least) / options.temperature_vs) / norm);
  } else {
    const std::vector<int> best = best_candidates(label);
    for (int k : best) out[static_cast<std::size_t>(k)] = 1.0f / static_cast<float>(best.size());
  }
  return out;
}

}  // namespace

std::vector<OrderingLabel> collect_ordering_labels(const sim::ScenarioConfig& scenario,
                                                   const control::ControlConfig& control,
                                                   std::uint64_t seed, int steps,
                                                   OrderingPolicy* driver, sim::Metrics* metrics) {
  control::LookaheadController manager(control);
  LabelRecorder recorder(control, driver);
  manager.set_chooser(&recorder);
  sim::World world(scenario, seed);
  control::EpisodeOptions episode;
  episode.decision_steps = steps;
  const control::EpisodeResult result =
      control::run_episode(world, manager, control.human, episode);
  if (metrics) *metrics = result.metrics;
  return std::move(recorder.labels);
}

struct OrderingPolicy::Impl {
  Impl(std::uint64_t seed, const OrderingPolicyShape& shape) : net(nullptr) {
    torch::manual_seed(seed);
    nn::OrderingNetOptions o;
    o.d_model = shape.d_model;
    o.heads = shape.heads;
    o.layers = shape.layers;
    o.ffn = shape.ffn;
    o.features = OrderingObservation::kNumFeatures;
    o.rules = OrderingObservation::kNumRules;
    net = nn::OrderingNet(o);
  }
  nn::OrderingNet net;
};

OrderingPolicy::OrderingPolicy(std::uint64_t seed, OrderingPolicyShape shape)
    : impl_(std::make_unique<Impl>(seed, shape)) {}
OrderingPolicy::~OrderingPolicy() = default;
OrderingPolicy::OrderingPolicy(OrderingPolicy&&) noexcept = default;
OrderingPolicy& OrderingPolicy::operator=(OrderingPolicy&&) noexcept = default;

OrderingPolicy::Pick OrderingPolicy::pick(const OrderingObservation& observation) {
  if (observation.rows() == 0) {
    if (observation.candidates > 1) throw Error("ordering policy: candidates without vehicles");
    return {};
  }
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const Batch b = make_batch({&observation});
  const nn::OrderingLogits logits =
      impl_->net->forward(b.vehicles, b.valid, b.flags, b.rules, b.candidate_valid);
  const auto* l = logits.order[0].data_ptr<float>();
  Pick out;
  out.candidate = static_cast<int>(std::max_element(l, l + observation.candidates) - l);
  out.blend = logits.approach[0][out.candidate].item<float>() > 0.0f;
  return out;
}

double OrderingPolicy::imitate(const std::vector<OrderingLabel>& labels,
                               const ImitationOptions& options) {
  if (labels.empty()) throw Error("ordering policy: nothing to imitate");
  torch::manual_seed(options.seed);
  torch::optim::Adam adam(impl_->net->parameters(),
                          torch::optim::AdamOptions(options.learning_rate));
  impl_->net->train();
  std::vector<std::size_t> order(labels.size());
  std::iota(order.begin(), order.end(), 0);
  Rng rng(options.seed, 0x0b0eULL);
  double mean_loss = 0;
  for (std::int64_t epoch = 0; epoch < options.epochs; ++epoch) {
    for (std::size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1],
                order[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i)) % i]);
    double sum = 0;
    std::int64_t batches = 0;
    for (std::size_t start = 0; start < order.size();
         start += static_cast<std::size_t>(options.batch)) {
      const std::size_t end =
          std::min(order.size(), start + static_cast<std::size_t>(options.batch));
      std::vector<const OrderingObservation*> obs;
      for (std::size_t j = start; j < end; ++j) obs.push_back(&labels[order[j]].observation);
      const Batch b = make_batch(obs);
      torch::Tensor target = torch::zeros_like(b.candidate_valid, torch::kFloat32);
      auto t = target.accessor<float, 2>();
      // The approach: the rollouts' candidate's logit, where they scored it.
      torch::Tensor approach_at = torch::zeros_like(b.candidate_valid, torch::kFloat32);
      torch::Tensor approach_target = torch::zeros_like(approach_at);
      auto at = approach_at.accessor<float, 2>();
      auto apt = approach_target.accessor<float, 2>();
      std::int64_t approach_labels = 0;
      for (std::size_t j = start; j < end; ++j) {
        const OrderingLabel& label = labels[order[j]];
        const auto row = static_cast<std::int64_t>(j - start);
        const std::vector<float> target_row = targets(label, options);
        for (std::size_t k = 0; k < target_row.size(); ++k) t[row][k] = target_row[k];
        if (label.approach_scored) {
          at[row][label.chosen] = 1.0f;
          apt[row][label.chosen] = label.approach_blended ? 1.0f : 0.0f;
          ++approach_labels;
        }
      }
      const nn::OrderingLogits logits =
          impl_->net->forward(b.vehicles, b.valid, b.flags, b.rules, b.candidate_valid);
      const torch::Tensor logp =
          torch::log_softmax(logits.order, 1).masked_fill(b.candidate_valid.logical_not(), 0.0);
      // Expected regret: the targets hold each candidate's regret, vehicle-seconds.
      torch::Tensor loss =
          options.expected_regret
              ? (target * logp.exp().masked_fill(b.candidate_valid.logical_not(), 0.0))
                    .sum(1)
                    .mean()
              : -(target * logp).sum(1).mean();
      if (approach_labels > 0)
        loss = loss + (torch::binary_cross_entropy_with_logits(logits.approach, approach_target, {},
                                                               {}, at::Reduction::None) *
                       approach_at)
                              .sum() /
                          static_cast<double>(approach_labels);
      adam.zero_grad();
      loss.backward();
      adam.step();
      sum += loss.item<double>();
      ++batches;
    }
    mean_loss = sum / static_cast<double>(batches);
  }
  return mean_loss;
}

double OrderingPolicy::agreement(const std::vector<OrderingLabel>& labels) {
  std::size_t agree = 0, judged = 0;
  for (const OrderingLabel& label : labels) {
    if (label.scores.size() < 2) continue;
    ++judged;
    const std::vector<int> best = best_candidates(label);
    if (std::find(best.begin(), best.end(), choose(label.observation)) != best.end()) ++agree;
  }
  return judged ? static_cast<double>(agree) / static_cast<double>(judged) : 0.0;
}

double OrderingPolicy::approach_agreement(const std::vector<OrderingLabel>& labels) {
  std::size_t agree = 0, judged = 0;
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  for (const OrderingLabel& label : labels) {
    if (!label.approach_scored) continue;
    ++judged;
    const Batch b = make_batch({&label.observation});
    const nn::OrderingLogits logits =
        impl_->net->forward(b.vehicles, b.valid, b.flags, b.rules, b.candidate_valid);
    const bool blend = logits.approach[0][label.chosen].item<float>() > 0.0f;
    if (blend == label.approach_blended) ++agree;
  }
  return judged ? static_cast<double>(agree) / static_cast<double>(judged) : 0.0;
}

OrderingPolicyController::OrderingPolicyController(std::shared_ptr<OrderingPolicy> policy,
                                                   const control::ControlConfig& cfg)
    : chooser_(std::move(policy), cfg), manager_(cfg) {
  manager_.set_chooser(&chooser_);
}

control::LookaheadController::Chooser::Choice OrderingPolicyController::Chooser::choose(
    const sim::TrafficView& view, const control::ZoneGuard& guard,
    const control::OrderingRules& rules, const control::LookaheadController::Decision& planner,
    bool) {
  Choice choice{0, planner.approach_blend};
  const bool other = control::LookaheadController::scores_other_approach(view, cfg_);
  if (planner.candidates.size() < 2 && !other) return choice;
  const OrderingPolicy::Pick pick = policy_->pick(
      control::observe_ordering(view, guard, rules, planner.candidates, kOrderingReach_m));
  choice.candidate = pick.candidate;
  if (other)
    choice.approach_blend = pick.blend ? cfg_.lookahead.approach_blend : cfg_.aim.approach_blend;
  return choice;
}

OrderingPolicyShape OrderingPolicy::shape() const {
  const nn::OrderingNetOptions& o = impl_->net->options();
  OrderingPolicyShape s;
  s.d_model = o.d_model;
  s.heads = o.heads;
  s.layers = o.layers;
  s.ffn = o.ffn;
  return s;
}

void OrderingPolicy::write(torch::serialize::OutputArchive& archive) const {
  const OrderingPolicyShape s = shape();
  archive.write("ordering_policy_shape",
                torch::tensor(std::vector<std::int64_t>{s.d_model, s.heads, s.layers, s.ffn}));
  torch::serialize::OutputArchive net;
  impl_->net->save(net);
  archive.write("net", net);
}

OrderingPolicy OrderingPolicy::read(torch::serialize::InputArchive& archive,
                                    const std::string& path) {
  std::vector<std::int64_t> shape;
  try {
    shape = agents::read_int64s(archive, "ordering_policy_shape", 4);
  } catch (const Error& e) {
    throw InputError(path + ": not an ordering policy (" + e.what() + ")");
  }
  OrderingPolicyShape s;
  s.d_model = shape[0];
  s.heads = shape[1];
  s.layers = shape[2];
  s.ffn = shape[3];
  if (s.d_model < 1 || s.heads < 1 || s.layers < 0 || s.ffn < 1 || s.d_model % s.heads != 0)
    throw InputError(path + ": an ordering policy of an impossible shape");
  OrderingPolicy policy(0, s);
  torch::serialize::InputArchive net;
  archive.read("net", net);
  agents::load_module_checked(*policy.impl_->net, net, path);
  return policy;
}

void OrderingPolicy::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  write(archive);
  save_archive_atomically(archive, path);
}

OrderingPolicy OrderingPolicy::load(const std::string& path) {
  return read_checkpoint(path, [&](torch::serialize::InputArchive& in) { return read(in, path); });
}

OrderingPolicy OrderingPolicy::clone() const {
  torch::serialize::OutputArchive out;
  write(out);
  std::ostringstream bytes;
  out.save_to(bytes);
  torch::serialize::InputArchive in;
  std::istringstream source(bytes.str());
  in.load_from(source);
  return read(in, "a copy of the ordering policy");
}

double OrderingPolicy::regret_vs(const std::vector<OrderingLabel>& labels) {
  double sum = 0;
  std::size_t judged = 0;
  for (const OrderingLabel& label : labels) {
    if (label.scores.size() < 2) continue;
    ++judged;
    sum += label.scores[choose(label.observation)] -
           *std::min_element(label.scores.begin(), label.scores.end());
  }
  return judged ? sum / static_cast<double>(judged) : 0.0;
}

}  // namespace sacrwb::experiment
