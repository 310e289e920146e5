#include "sacrwb/agents/risk.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sacrwb/agents/archive_io.h"
#include "sacrwb/core/bool_buffer.h"
#include "sacrwb/core/error.h"

namespace sacrwb::agents {

void RiskConfig::visit(config::Visitor& v) {
  v.integer("history", history, 1, 100, "N: (state, action) pairs the predictor sees (paper: 10).");
  v.integer("d_model", d_model, 8, 1024, "Transformer width (paper: 128).");
  v.integer("heads", heads, 1, 32, "Attention heads (paper: 4).");
  v.integer("layers", layers, 1, 12, "Encoder blocks (paper: 2).");
  v.integer("ffn", ffn, 8, 8192, "Feed-forward width (paper: 512).");
  v.real("dropout", dropout, 0.0, 0.9, "Dropout in attention output and feed-forward.");
  v.real("beta", beta, 0.0, 10.0,
         "Recency bias B_ij = beta (j - (N - 1)) (paper: 0.2); variant no-bias uses 0.");
  v.real("lr", lr, 1e-8, 1.0, "AdamW learning rate (paper: 1e-5).");
  v.real("weight_decay", weight_decay, 0.0, 1.0, "AdamW weight decay.");
  v.real("grad_clip", grad_clip, 0.0, 1e3, "Gradient norm clip (0: none).");
  v.integer("batch", batch, 2, 65536, "Balanced batch size, half from each buffer (paper: 128).");
  v.integer("buffer_size", buffer_size, 64, 10000000,
            "Sequences per buffer, risk and safe (10,000).");
  v.integer("min_per_buffer", min_per_buffer, 1, 10000000,
            "Training starts once both buffers hold this many sequences.");
  v.integer("train_every", train_every, 1, 1000000,
            "Train the predictor every this many env steps.");
  v.integer("batches", batches, 0, 10000, "Balanced batches per training round.");
  v.choice("windows", windows, kRiskWindows,
           "Store every window of a finished trajectory (all) or only its last (reference code).");
  v.flag("braking_augmentation", braking_augmentation,
         "For each risk sequence also store a copy ending in full braking, labelled safe.");
  v.real("holdout", holdout, 0.0, 0.5, "Share of sequences held out to measure accuracy.");
  v.choice("labels", labels, kRiskLabels,
           "observed: label what the policy did (paper); counterfactual: branch the simulation "
           "and label each candidate action with its outcome (built-in simulator).");
  v.choice("input", input, kRiskInputs,
           "paper: the policy's observation; extended: plus the nearest vehicle of each "
           "conflicting movement (distance, speed, time to the shared zone).");
  v.integer("candidates", candidates, 2, 21,
            "Counterfactual labels: candidate actions, evenly spaced over [-3, 3] m/s^2.");
  v.real("branch_every", branch_every, 1.0, 1e6,
         "Counterfactual labels: mean decision steps between branched decision points.");
  v.real("conflict_weight", conflict_weight, 1.0, 1e3,
         "Counterfactual labels: weight of an ego with an active conflicting foe.");
  v.integer("branch_horizon", branch_horizon, 1, 1000,
            "Counterfactual labels and the simulated signal: decisions a branch runs at most; no "
            "outcome by then = safe.");
  v.choice("signal", signal, kRiskSignals,
           "Source of the risk reward: predictor (its P, the paper) or simulated (the share of "
           "collisions over branches of the simulator with the taken action; privileged: it reads "
           "the true world; built-in simulator).");
  v.integer("signal_futures", signal_futures, 1, 64,
            "Simulated signal: resampled futures branched per agent decision (M).");
}

std::vector<float> RiskConfig::candidate_actions() const {
  std::vector<float> a;
  for (std::int64_t k = 0; k < candidates; ++k)
    a.push_back(static_cast<float>(-1.0 + 2.0 * static_cast<double>(k) /
                                              static_cast<double>(candidates - 1)));
  return a;
}

// ---- SequenceBuffer ----------------------------------------------------------------------

SequenceBuffer::SequenceBuffer(std::int64_t capacity, std::int64_t seq_len, std::int64_t dim)
    : capacity_(capacity), n_(seq_len), d_(dim) {
  data_.resize(static_cast<std::size_t>(capacity * seq_len * dim));
  valid_len_.resize(static_cast<std::size_t>(capacity));
}

void SequenceBuffer::add(const float* seq, std::int64_t valid_len) {
  std::memcpy(data_.data() + next_ * n_ * d_, seq, sizeof(float) * n_ * d_);
  valid_len_[next_] = static_cast<std::int32_t>(valid_len);
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

void SequenceBuffer::get(std::int64_t i, float* x, bool* valid) const {
  const std::int64_t slot = size_ < capacity_ ? i : (next_ + i) % capacity_;
  std::memcpy(x, data_.data() + slot * n_ * d_, sizeof(float) * n_ * d_);
  const std::int64_t len = valid_len_[slot];
  for (std::int64_t t = 0; t < n_; ++t) valid[t] = t >= n_ - len;
}

void SequenceBuffer::save(torch::serialize::OutputArchive& out) const {
  torch::Tensor x = torch::empty({size_, n_, d_}, torch::kFloat32);
  torch::Tensor len = torch::empty({size_}, torch::kInt32);
  for (std::int64_t i = 0; i < size_; ++i) {
    const std::int64_t slot = size_ < capacity_ ? i : (next_ + i) % capacity_;
    std::memcpy(x.data_ptr<float>() + i * n_ * d_, data_.data() + slot * n_ * d_,
                sizeof(float) * n_ * d_);
    len.data_ptr<std::int32_t>()[i] = valid_len_[slot];
  }
  out.write("x", x);
  out.write("len", len);
}

void SequenceBuffer::load(torch::serialize::InputArchive& in) {
  const torch::Tensor x = read_checked(in, "x", torch::kFloat32, {-1, n_, d_});
  const torch::Tensor len = read_checked(in, "len", torch::kInt32, {x.size(0)});
  const auto* l = len.data_ptr<std::int32_t>();
  for (std::int64_t i = 0; i < len.size(0); ++i)
    if (l[i] < 1 || l[i] > n_)
      throw Error("checkpoint risk sequences: a valid length is outside [1, " + std::to_string(n_) +
                  "]");
  size_ = next_ = 0;
  for (std::int64_t i = std::max<std::int64_t>(0, x.size(0) - capacity_); i < x.size(0); ++i)
    add(x.data_ptr<float>() + i * n_ * d_, len.data_ptr<std::int32_t>()[i]);
}

// ---- HierarchicalReplay ------------------------------------------------------------------

namespace {
std::int64_t held_capacity(const RiskConfig& c) {
  return std::max<std::int64_t>(64, static_cast<std::int64_t>(c.buffer_size * c.holdout));
}
}  // namespace

HierarchicalReplay::HierarchicalReplay(const RiskConfig& cfg, std::int64_t dim)
    : cfg_(cfg),
      dim_(dim),
      risk_(cfg.buffer_size, cfg.history, dim),
      safe_(cfg.buffer_size, cfg.history, dim),
      risk_held_(held_capacity(cfg), cfg.history, dim),
      safe_held_(held_capacity(cfg), cfg.history, dim) {}

void HierarchicalReplay::add(const float* seq, std::int64_t valid_len, bool collision, Rng& rng) {
  const bool held = cfg_.holdout > 0 && rng.uniform() < cfg_.holdout;
  SequenceBuffer& b = collision ? (held ? risk_held_ : risk_) : (held ? safe_held_ : safe_);
  b.add(seq, valid_len);
}

bool HierarchicalReplay::ready() const {
  return risk_.size() >= cfg_.min_per_buffer && safe_.size() >= cfg_.min_per_buffer;
}

SequenceBatch HierarchicalReplay::gather(
    const std::vector<std::pair<const SequenceBuffer*, std::int64_t>>& items,
    const std::vector<float>& labels) const {
  const auto b = static_cast<std::int64_t>(items.size());
  const std::int64_t n = cfg_.history;
  SequenceBatch out{
      torch::empty({b, n, dim_}, torch::kFloat32), torch::empty({b, n}, torch::kBool),
      torch::from_blob(const_cast<float*>(labels.data()), {b, 1}, torch::kFloat32).clone()};
  for (std::int64_t i = 0; i < b; ++i)
    items[i].first->get(items[i].second, out.x.data_ptr<float>() + i * n * dim_,
                        out.valid.data_ptr<bool>() + i * n);
  return out;
}

SequenceBatch HierarchicalReplay::sample_balanced(std::int64_t batch, Rng& rng) const {
  if (risk_.size() == 0 || safe_.size() == 0)
    throw Error("balanced sampling needs sequences of both labels");
  std::vector<std::pair<const SequenceBuffer*, std::int64_t>> items;
  std::vector<float> labels;
  const std::int64_t half = batch / 2;
  for (std::int64_t i = 0; i < batch; ++i) {
    const bool risk = i < half;
    const SequenceBuffer& b = risk ? risk_ : safe_;
    items.push_back(
        {&b, static_cast<std::int64_t>(rng.next_u64() % static_cast<std::uint64_t>(b.size()))});
    labels.push_back(risk ? 1.0f : 0.0f);
  }
  return gather(items, labels);
}

SequenceBatch HierarchicalReplay::holdout() const {
  std::vector<std::pair<const SequenceBuffer*, std::int64_t>> items;
  std::vector<float> labels;
  for (std::int64_t i = 0; i < risk_held_.size(); ++i) {
    items.push_back({&risk_held_, i});
    labels.push_back(1.0f);
  }
  for (std::int64_t i = 0; i < safe_held_.size(); ++i) {
    items.push_back({&safe_held_, i});
    labels.push_back(0.0f);
  }
  return gather(items, labels);
}

void HierarchicalReplay::save(torch::serialize::OutputArchive& out) const {
  const std::pair<const char*, const SequenceBuffer*> all[] = {
      {"risk", &risk_}, {"safe", &safe_}, {"risk_held", &risk_held_}, {"safe_held", &safe_held_}};
  for (const auto& [name, buf] : all) {
    torch::serialize::OutputArchive a;
    buf->save(a);
    out.write(name, a);
  }
}

void HierarchicalReplay::load(torch::serialize::InputArchive& in) {
  const std::pair<const char*, SequenceBuffer*> all[] = {
      {"risk", &risk_}, {"safe", &safe_}, {"risk_held", &risk_held_}, {"safe_held", &safe_held_}};
  for (const auto& [name, buf] : all) {
    torch::serialize::InputArchive a;
    in.read(name, a);
    buf->load(a);
  }
}

// ---- TrajectoryLog -----------------------------------------------------------------------

TrajectoryLog::TrajectoryLog(std::int64_t seq_len, std::int64_t state_dim)
    : n_(seq_len), state_dim_(state_dim) {}

void TrajectoryLog::append(std::int64_t vehicle, const float* state, float action) {
  auto& rows = steps_[vehicle];
  rows.insert(rows.end(), state, state + state_dim_);
  rows.push_back(action);
}

void TrajectoryLog::window_at(const std::vector<float>& rows, std::int64_t end, float* x,
                              bool* valid) const {
  // Rows end-N+1 .. end, the current one last; missing ones are zero and invalid.
  const std::int64_t d = dim();
  std::fill(x, x + n_ * d, 0.0f);
  for (std::int64_t t = 0; t < n_; ++t) {
    const std::int64_t src = end - (n_ - 1) + t;
    valid[t] = src >= 0;
    if (src >= 0) std::memcpy(x + t * d, rows.data() + src * d, sizeof(float) * d);
  }
}

void TrajectoryLog::window(std::int64_t vehicle, float* x, bool* valid) const {
  const auto it = steps_.find(vehicle);
  if (it == steps_.end()) throw Error("TrajectoryLog::window: unknown vehicle");
  window_at(it->second, static_cast<std::int64_t>(it->second.size()) / dim() - 1, x, valid);
}

void TrajectoryLog::window_with(std::int64_t vehicle, const float* state, float action, float* x,
                                bool* valid) const {
  const std::int64_t d = dim();
  std::vector<float> rows;
  const auto it = steps_.find(vehicle);
  if (it != steps_.end()) {
    // Only the last N - 1 stored rows can appear in the window.
    const std::int64_t len = static_cast<std::int64_t>(it->second.size()) / d;
    const std::int64_t first = std::max<std::int64_t>(0, len - (n_ - 1));
    rows.assign(it->second.begin() + first * d, it->second.end());
  }
  rows.insert(rows.end(), state, state + state_dim_);
  rows.push_back(action);
  window_at(rows, static_cast<std::int64_t>(rows.size()) / d - 1, x, valid);
}

void TrajectoryLog::finish(std::int64_t vehicle, bool collision, bool all_windows,
                           bool braking_augmentation, HierarchicalReplay& replay, Rng& rng) {
  const auto it = steps_.find(vehicle);
  if (it == steps_.end()) return;
  const std::int64_t d = dim();
  const std::int64_t len = static_cast<std::int64_t>(it->second.size()) / d;
  std::vector<float> x(static_cast<std::size_t>(n_ * d));
  BoolBuffer valid(static_cast<std::size_t>(n_));
  for (std::int64_t end = all_windows ? 0 : len - 1; end < len; ++end) {
    window_at(it->second, end, x.data(), valid.data());
    const std::int64_t valid_len = std::min(end + 1, n_);
    replay.add(x.data(), valid_len, collision, rng);
    if (collision && braking_augmentation) {
      x[(n_ - 1) * d + state_dim_] = -1.0f;  // full braking at the last step
      replay.add(x.data(), valid_len, false, rng);
    }
  }
  steps_.erase(it);
}

// ---- RiskPredictor -----------------------------------------------------------------------

RiskPredictor::RiskPredictor(const RiskConfig& cfg, std::int64_t state_dim, std::uint64_t seed)
    : cfg_(cfg),
      dim_(state_dim + 1),
      replay_(cfg, state_dim + 1),
      log_(cfg.history, state_dim),
      rng_(seed, 21) {
  torch::manual_seed(derive_seed(seed, 22));
  model_ = nn::RiskTransformer(nn::RiskTransformerOptions{
      dim_, cfg.history, cfg.d_model, cfg.heads, cfg.layers, cfg.ffn, cfg.dropout, cfg.beta});
  opt_ = std::make_unique<torch::optim::AdamW>(
      model_->parameters(), torch::optim::AdamWOptions(cfg.lr).weight_decay(cfg.weight_decay));
}

std::vector<float> RiskPredictor::predict(const float* x, const bool* valid, std::int64_t n) {
  std::vector<float> p(static_cast<std::size_t>(n));
  if (n == 0) return p;
  torch::NoGradGuard no_grad;
  model_->eval();
  const torch::Tensor xs =
      torch::from_blob(const_cast<float*>(x), {n, cfg_.history, dim_}, torch::kFloat32);
  const torch::Tensor vs =
      torch::from_blob(const_cast<bool*>(valid), {n, cfg_.history}, torch::kBool);
  const torch::Tensor prob = torch::sigmoid(model_->forward(xs, vs)).contiguous();
  std::memcpy(p.data(), prob.data_ptr<float>(), sizeof(float) * n);
  return p;
}

double RiskPredictor::train_step(const SequenceBatch& b) {
  model_->train();
  const torch::Tensor loss =
      torch::binary_cross_entropy_with_logits(model_->forward(b.x, b.valid), b.label);
  opt_->zero_grad();
  loss.backward();
  if (collective_) collective_->average_gradients(model_->parameters());
  if (cfg_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model_->parameters(), cfg_.grad_clip);
  opt_->step();
  return loss.item<double>();
}

RiskTrainStats RiskPredictor::train_round() {
  RiskTrainStats s;
  for (std::int64_t i = 0; i < cfg_.batches; ++i) {
    s.loss += train_step(replay_.sample_balanced(cfg_.batch, rng_));
    ++s.batches;
  }
  if (s.batches) s.loss /= static_cast<double>(s.batches);
  return s;
}

double RiskPredictor::holdout_accuracy() {
  const SequenceBatch h = replay_.holdout();
  if (h.x.size(0) == 0) return -1.0;
  torch::NoGradGuard no_grad;
  model_->eval();
  const torch::Tensor pred =
      (torch::sigmoid(model_->forward(h.x, h.valid)) > 0.5).to(torch::kFloat32);
  const torch::Tensor correct = (pred == h.label).to(torch::kFloat32);
  const torch::Tensor pos = h.label > 0.5;
  double acc = 0;
  int classes = 0;
  for (const torch::Tensor& m : {pos, pos.logical_not()}) {
    if (m.sum().item<std::int64_t>() == 0) continue;
    acc += correct.masked_select(m).mean().item<double>();
    ++classes;
  }
  return acc / classes;
}

void RiskPredictor::broadcast_parameters() {
  if (collective_) collective_->broadcast_from_rank0(model_->parameters());
}

bool RiskPredictor::parameters_finite() {
  for (const auto& p : model_->parameters())
    if (!torch::isfinite(p).all().item<bool>()) return false;
  return true;
}

void RiskPredictor::save(torch::serialize::OutputArchive& out, bool with_buffers) const {
  torch::serialize::OutputArchive model, opt;
  model_->save(model);
  opt_->save(opt);
  out.write("model", model);
  out.write("opt", opt);
  out.write("rng", rng_to_tensor(rng_));
  out.write("sizes", torch::tensor({replay_.risk().size(), replay_.safe().size(), dim_,
                                    cfg_.history, cfg_.d_model},
                                   torch::kInt64));
  if (with_buffers) {
    torch::serialize::OutputArchive buffers;
    replay_.save(buffers);
    out.write("buffers", buffers);
  }
}

void RiskPredictor::load(torch::serialize::InputArchive& in) {
  torch::Tensor rng;
  load_model(in);
  torch::serialize::InputArchive opt;
  in.read("opt", opt);
  opt_->load(opt);
  in.read("rng", rng);
  rng_ = rng_from_tensor(rng);
  torch::serialize::InputArchive buffers;
  if (in.try_read("buffers", buffers)) replay_.load(buffers);
}

void RiskPredictor::load_model(torch::serialize::InputArchive& in) {
  const std::vector<std::int64_t> s = read_int64s(in, "sizes", 5);
  if (s[2] != dim_ || s[3] != cfg_.history || s[4] != cfg_.d_model)
    throw Error("checkpoint risk predictor does not match the config (input " +
                std::to_string(s[2]) + ", history " + std::to_string(s[3]) + ", width " +
                std::to_string(s[4]) + ")");
  torch::serialize::InputArchive model;
  in.read("model", model);
  load_module_checked(*model_, model, "risk predictor");
}

}  // namespace sacrwb::agents
