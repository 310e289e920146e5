#include "sacrwb/nn/risk_transformer.h"

#include <cmath>
#include <limits>

namespace sacrwb::nn {

torch::Tensor recency_bias(std::int64_t n, double beta) {
  const torch::Tensor j = torch::arange(n, torch::kFloat32);
  return (beta * (j - static_cast<double>(n - 1))).unsqueeze(0).expand({n, n}).contiguous();
}

torch::Tensor biased_attention(const torch::Tensor& q, const torch::Tensor& k,
                               const torch::Tensor& v, const torch::Tensor& bias,
                               const torch::Tensor& valid, AttentionMap* map) {
  const double scale = 1.0 / std::sqrt(static_cast<double>(q.size(-1)));
  const torch::Tensor raw = torch::matmul(q, k.transpose(-2, -1)) * scale;
  // Padded keys get -inf: their weight is exactly 0 and their content cannot leak.
  const torch::Tensor key_mask = valid.unsqueeze(1).unsqueeze(2);  // [B, 1, 1, N]
  const torch::Tensor biased =
      (raw + bias).masked_fill(key_mask.logical_not(), -std::numeric_limits<float>::infinity());
  const torch::Tensor weights = torch::softmax(biased, -1);
  if (map) {
    map->raw = raw.detach();
    map->bias = bias.expand_as(raw).detach();
    map->biased = biased.detach();
    map->weights = weights.detach();
  }
  return torch::matmul(weights, v);
}

BiasedSelfAttentionImpl::BiasedSelfAttentionImpl(std::int64_t d_model, std::int64_t heads,
                                                 double dropout)
    : heads_(heads), d_k_(d_model / heads) {
  q_ = register_module("q", torch::nn::Linear(d_model, d_model));
  k_ = register_module("k", torch::nn::Linear(d_model, d_model));
  v_ = register_module("v", torch::nn::Linear(d_model, d_model));
  out_ = register_module("out", torch::nn::Linear(d_model, d_model));
  drop_ = register_module("drop", torch::nn::Dropout(dropout));
}

torch::Tensor BiasedSelfAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& bias,
                                               const torch::Tensor& valid, AttentionMap* map) {
  const auto b = x.size(0), n = x.size(1);
  auto split = [&](const torch::Tensor& t) {
    return t.view({b, n, heads_, d_k_}).transpose(1, 2);  // [B, H, N, d_k]
  };
  torch::Tensor h = biased_attention(split(q_->forward(x)), split(k_->forward(x)),
                                     split(v_->forward(x)), bias, valid, map);
  h = h.transpose(1, 2).contiguous().view({b, n, heads_ * d_k_});
  return drop_->forward(out_->forward(h));
}

torch::Tensor BiasedSelfAttentionImpl::forward_last(const torch::Tensor& x,
                                                    const torch::Tensor& bias,
                                                    const torch::Tensor& valid) {
  const auto b = x.size(0), n = x.size(1);
  auto split = [&](const torch::Tensor& t, std::int64_t len) {
    return t.view({b, len, heads_, d_k_}).transpose(1, 2);
  };
  const torch::Tensor last = x.slice(1, n - 1, n);
  torch::Tensor h =
      biased_attention(split(q_->forward(last), 1), split(k_->forward(x), n),
                       split(v_->forward(x), n), bias.slice(0, n - 1, n), valid, nullptr);
  h = h.transpose(1, 2).contiguous().view({b, 1, heads_ * d_k_});
  return drop_->forward(out_->forward(h));
}

EncoderBlockImpl::EncoderBlockImpl(const RiskTransformerOptions& o) {
  ln1_ = register_module("ln1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.d_model})));
  ln2_ = register_module("ln2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.d_model})));
  msa_ = register_module("msa", BiasedSelfAttention(o.d_model, o.heads, o.dropout));
  ff1_ = register_module("ff1", torch::nn::Linear(o.d_model, o.ffn));
  ff2_ = register_module("ff2", torch::nn::Linear(o.ffn, o.d_model));
  drop_ = register_module("drop", torch::nn::Dropout(o.dropout));
}

torch::Tensor EncoderBlockImpl::forward(const torch::Tensor& z, const torch::Tensor& bias,
                                        const torch::Tensor& valid, AttentionMap* map) {
  const torch::Tensor z1 = msa_->forward(ln1_->forward(z), bias, valid, map) + z;
  return drop_->forward(ff2_->forward(torch::relu(ff1_->forward(ln2_->forward(z1))))) + z1;
}

torch::Tensor EncoderBlockImpl::forward_last(const torch::Tensor& z, const torch::Tensor& bias,
                                             const torch::Tensor& valid) {
  const auto n = z.size(1);
  const torch::Tensor z1 = msa_->forward_last(ln1_->forward(z), bias, valid) + z.slice(1, n - 1, n);
  return drop_->forward(ff2_->forward(torch::relu(ff1_->forward(ln2_->forward(z1))))) + z1;
}

RiskTransformerImpl::RiskTransformerImpl(const RiskTransformerOptions& o) : opt_(o) {
  embed_ = register_module("embed", torch::nn::Linear(o.input_dim, o.d_model));
  pos_ = register_parameter("pos", torch::randn({o.seq_len, o.d_model}) * 0.02);
  bias_ = register_buffer("bias", recency_bias(o.seq_len, o.beta));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (std::int64_t l = 0; l < o.layers; ++l) blocks_->push_back(EncoderBlock(o));
  final_ln_ =
      register_module("final_ln", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.d_model})));
  head_ =
      register_module("head", torch::nn::Sequential(torch::nn::Linear(o.d_model, 128),
                                                    torch::nn::ReLU(), torch::nn::Linear(128, 64),
                                                    torch::nn::ReLU(), torch::nn::Linear(64, 1)));
}

torch::Tensor RiskTransformerImpl::forward(const torch::Tensor& x, const torch::Tensor& valid,
                                           std::vector<AttentionMap>* maps) {
  torch::Tensor z = embed_->forward(x) + pos_;
  if (maps) maps->assign(blocks_->size(), AttentionMap{});
  const std::size_t layers = blocks_->size();
  for (std::size_t l = 0; l < layers; ++l) {
    const auto block = blocks_->ptr<EncoderBlockImpl>(l);
    // Only the last position reaches the head: the final block computes just that one,
    // unless the attention maps of every position are asked for.
    if (l + 1 == layers && !maps)
      z = block->forward_last(z, bias_, valid);
    else
      z = block->forward(z, bias_, valid, maps ? &(*maps)[l] : nullptr);
  }
  const torch::Tensor last = final_ln_->forward(z.select(1, z.size(1) - 1));
  return head_->forward(last);
}

}  // namespace sacrwb::nn
