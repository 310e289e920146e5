// Hierarchical experience replay and the risk predictor's trainer (docs/training.md).
// Sequences are [N, D] left-padded histories with a valid length; risk (outcome 1) and safe
// (outcome 0) sequences live in separate FIFO buffers and training batches take half from each.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "sacrwb/agents/collective.h"
#include "sacrwb/agents/risk_config.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/nn/risk_transformer.h"

namespace sacrwb::agents {

// A FIFO ring of fixed-size sequences.
class SequenceBuffer {
 public:
  SequenceBuffer(std::int64_t capacity, std::int64_t seq_len, std::int64_t dim);
  void add(const float* seq, std::int64_t valid_len);
  std::int64_t size() const { return size_; }
  std::int64_t capacity() const { return capacity_; }
  // Copies sequence i (0 = oldest kept) into x (N x D) and its valid mask.
  void get(std::int64_t i, float* x, bool* valid) const;
  void save(torch::serialize::OutputArchive& out) const;
  void load(torch::serialize::InputArchive& in);

 private:
  std::int64_t capacity_, n_, d_, size_ = 0, next_ = 0;
  std::vector<float> data_;
  std::vector<std::int32_t> valid_len_;
};

struct SequenceBatch {
  torch::Tensor x, valid, label;  // [B, N, D] float, [B, N] bool, [B, 1] float
};

class HierarchicalReplay {
 public:
  HierarchicalReplay(const RiskConfig& cfg, std::int64_t dim);
  // Stores one labelled sequence; a share `holdout` goes to the held-out buffers instead.
  void add(const float* seq, std::int64_t valid_len, bool collision, Rng& rng);
  bool ready() const;  // both training buffers hold at least min_per_buffer
  // B/2 from each buffer, with replacement.
  SequenceBatch sample_balanced(std::int64_t batch, Rng& rng) const;
  // Every held-out sequence (labels 1 then 0).
  SequenceBatch holdout() const;
  const SequenceBuffer& risk() const { return risk_; }
  const SequenceBuffer& safe() const { return safe_; }
  void save(torch::serialize::OutputArchive& out) const;
  void load(torch::serialize::InputArchive& in);

 private:
  SequenceBatch gather(const std::vector<std::pair<const SequenceBuffer*, std::int64_t>>& items,
                       const std::vector<float>& labels) const;
  RiskConfig cfg_;
  std::int64_t dim_;
  SequenceBuffer risk_, safe_, risk_held_, safe_held_;
};

// Per-vehicle (state, action) histories. When a vehicle's outcome is known its windows (every
// one, or only the last) become labelled sequences.
class TrajectoryLog {
 public:
  TrajectoryLog(std::int64_t seq_len, std::int64_t state_dim);
  std::int64_t dim() const { return state_dim_ + 1; }
  std::int64_t window_length() const { return n_; }
  void append(std::int64_t vehicle, const float* state, float action);
  // The window ending at the vehicle's latest step, left-padded with zeros.
  void window(std::int64_t vehicle, float* x, bool* valid) const;
  // The window the vehicle would have after append(vehicle, state, action), without storing
  // it: what the risk shield scores each candidate action with. An unknown vehicle has no
  // history yet.
  void window_with(std::int64_t vehicle, const float* state, float action, float* x,
                   bool* valid) const;
  void forget(std::int64_t vehicle) { steps_.erase(vehicle); }
  bool knows(std::int64_t vehicle) const { return steps_.count(vehicle) != 0; }
  // Emits the vehicle's windows with its outcome and forgets it.
  void finish(std::int64_t vehicle, bool collision, bool all_windows, bool braking_augmentation,
              HierarchicalReplay& replay, Rng& rng);
  void clear() { steps_.clear(); }
  std::size_t tracked() const { return steps_.size(); }

 private:
  void window_at(const std::vector<float>& rows, std::int64_t end, float* x, bool* valid) const;
  std::int64_t n_, state_dim_;
  std::unordered_map<std::int64_t, std::vector<float>> steps_;  // rows of state_dim + 1
};

struct RiskTrainStats {
  double loss = 0;
  std::int64_t batches = 0;
};

// The predictor, its optimiser and its replay.
class RiskPredictor {
 public:
  RiskPredictor(const RiskConfig& cfg, std::int64_t state_dim, std::uint64_t seed);

  // P(collision) for n windows (n x N x D floats, n x N validity), in one forward pass.
  std::vector<float> predict(const float* x, const bool* valid, std::int64_t n);
  // `batches` balanced batches of BCE + AdamW with gradient clipping. Needs ready().
  RiskTrainStats train_round();
  double train_step(const SequenceBatch& b);
  // Balanced accuracy (mean of per-class accuracies) on the held-out sequences; -1 if empty.
  double holdout_accuracy();

  HierarchicalReplay& replay() { return replay_; }
  TrajectoryLog& log() { return log_; }
  Rng& rng() { return rng_; }
  nn::RiskTransformer& model() { return model_; }
  const RiskConfig& config() const { return cfg_; }
  std::int64_t dim() const { return dim_; }
  bool parameters_finite();
  // Data-parallel training: gradients averaged over the ranks before clipping and every step.
  void set_collective(Collective* c) { collective_ = c; }
  void broadcast_parameters();

  void save(torch::serialize::OutputArchive& out, bool with_buffers) const;
  void load(torch::serialize::InputArchive& in);
  // The network alone (evaluation: no optimiser, RNG or buffers).
  void load_model(torch::serialize::InputArchive& in);

 private:
  RiskConfig cfg_;
  std::int64_t dim_;
  nn::RiskTransformer model_{nullptr};
  std::unique_ptr<torch::optim::AdamW> opt_;
  HierarchicalReplay replay_;
  TrajectoryLog log_;
  Rng rng_;
  Collective* collective_ = nullptr;
};

}  // namespace sacrwb::agents
