// The risk predictor of paper section III-C (docs/training.md): a Transformer over an
// agent's last N (state, action) pairs with *biased attention*, an additive recency bias
// B_ij = beta (j - (N - 1)) on every head's scores, so every query favours recent keys
// (beta = 0 is standard attention). Padded (missing) history keys are masked with -inf.
//   z0 = Linear(D -> d)(X) + E_pos;  z' = MSA(LN(z)) + z;  z = FFN(LN(z')) + z'  (pre-LN)
//   P(collision) = sigmoid(MLP[128, 64, 1](LN(z_N)))
// Attention is written on plain tensors because LibTorch 1.13's MultiheadAttention returns
// only post-softmax weights and its encoder layer is post-LN.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace sacrwb::nn {

struct RiskTransformerOptions {
  std::int64_t input_dim = 99, seq_len = 10, d_model = 128, heads = 4, layers = 2, ffn = 512;
  double dropout = 0.1, beta = 0.2;
};

// B_ij = beta (j - (n - 1)): 0 for the most recent key, beta per step older, for every query.
torch::Tensor recency_bias(std::int64_t n, double beta);

// What one attention call computed, each [B, H, N, N].
struct AttentionMap {
  torch::Tensor raw;      // Q K^T / sqrt(d_k)
  torch::Tensor bias;     // B (broadcast)
  torch::Tensor biased;   // raw + B + mask
  torch::Tensor weights;  // softmax of biased
};

// softmax(Q K^T / sqrt(d_k) + B + mask) V for q, k, v [B, H, N, d_k]; valid [B, N] (true =
// a real history step). Returns the output and, when `map` is given, fills it.
torch::Tensor biased_attention(const torch::Tensor& q, const torch::Tensor& k,
                               const torch::Tensor& v, const torch::Tensor& bias,
                               const torch::Tensor& valid, AttentionMap* map);

class BiasedSelfAttentionImpl : public torch::nn::Module {
 public:
  BiasedSelfAttentionImpl(std::int64_t d_model, std::int64_t heads, double dropout);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& bias,
                        const torch::Tensor& valid, AttentionMap* map);
  // Attention of the last position's query only: [B, 1, d].
  torch::Tensor forward_last(const torch::Tensor& x, const torch::Tensor& bias,
                             const torch::Tensor& valid);

 private:
  std::int64_t heads_, d_k_;
  torch::nn::Linear q_{nullptr}, k_{nullptr}, v_{nullptr}, out_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(BiasedSelfAttention);

class EncoderBlockImpl : public torch::nn::Module {
 public:
  explicit EncoderBlockImpl(const RiskTransformerOptions& o);
  torch::Tensor forward(const torch::Tensor& z, const torch::Tensor& bias,
                        const torch::Tensor& valid, AttentionMap* map);
  // The same block evaluated for the last position only ([B, 1, d]): all the predictor's head
  // reads, at a fraction of the cost.
  torch::Tensor forward_last(const torch::Tensor& z, const torch::Tensor& bias,
                             const torch::Tensor& valid);

 private:
  torch::nn::LayerNorm ln1_{nullptr}, ln2_{nullptr};
  BiasedSelfAttention msa_{nullptr};
  torch::nn::Linear ff1_{nullptr}, ff2_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(EncoderBlock);

class RiskTransformerImpl : public torch::nn::Module {
 public:
  explicit RiskTransformerImpl(const RiskTransformerOptions& o);
  // x [B, N, D] left-padded histories, valid [B, N] bool. Returns logits [B, 1]; with `maps`,
  // one AttentionMap per layer.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& valid,
                        std::vector<AttentionMap>* maps = nullptr);
  const RiskTransformerOptions& options() const { return opt_; }

 private:
  RiskTransformerOptions opt_;
  torch::nn::Linear embed_{nullptr};
  torch::Tensor pos_, bias_;
  torch::nn::ModuleList blocks_{nullptr};
  torch::nn::LayerNorm final_ln_{nullptr};
  torch::nn::Sequential head_{nullptr};
};
TORCH_MODULE(RiskTransformer);

}  // namespace sacrwb::nn
