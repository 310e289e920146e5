#include "sacrwb/nn/ordering_net.h"

#include <limits>

namespace sacrwb::nn {

OrderingNetImpl::OrderingNetImpl(const OrderingNetOptions& o) : opt_(o) {
  embed_ = register_module("embed", torch::nn::Linear(o.features, o.d_model));
  RiskTransformerOptions block;
  block.d_model = o.d_model;
  block.heads = o.heads;
  block.ffn = o.ffn;
  block.dropout = 0.0;  // imitation on few labels: no dropout, deterministic decisions
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (std::int64_t l = 0; l < o.layers; ++l) blocks_->push_back(EncoderBlock(block));
  norm_ = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.d_model})));
  deferred_ = register_module("deferred", torch::nn::Linear(o.d_model, o.d_model));
  first_ = register_module("first", torch::nn::Linear(o.d_model, o.d_model));
  context_ = register_module("context", torch::nn::Linear(o.d_model, o.d_model));
  rule_ = register_module("rule", torch::nn::Linear(o.rules, o.d_model));
  head_ = register_module(
      "head", torch::nn::Sequential(torch::nn::ReLU(), torch::nn::Linear(o.d_model, o.d_model),
                                    torch::nn::ReLU(), torch::nn::Linear(o.d_model, 1)));
  approach_ = register_module(
      "approach", torch::nn::Sequential(torch::nn::ReLU(), torch::nn::Linear(o.d_model, o.d_model),
                                        torch::nn::ReLU(), torch::nn::Linear(o.d_model, 1)));
}

OrderingLogits OrderingNetImpl::forward(const torch::Tensor& vehicles, const torch::Tensor& valid,
                                        const torch::Tensor& flags, const torch::Tensor& rules,
                                        const torch::Tensor& candidate_valid) {
  const torch::Tensor no_bias = torch::zeros({1}, vehicles.options());
  torch::Tensor h = embed_->forward(vehicles);
  for (const auto& block : *blocks_)
    h = block->as<EncoderBlockImpl>()->forward(h, no_bias, valid, nullptr);
  h = norm_->forward(h);                                                         // [B, N, d]
  const torch::Tensor mask = valid.to(h.scalar_type()).unsqueeze(-1);            // [B, N, 1]
  const torch::Tensor context = (h * mask).sum(1) / mask.sum(1).clamp_min(1.0);  // [B, d]
  // flags [B, C, N, G]: each flag's weights over the vehicles, times their encodings.
  const torch::Tensor deferred = torch::matmul(flags.select(3, 0), deferred_->forward(h));
  const torch::Tensor first = torch::matmul(flags.select(3, 1), first_->forward(h));
  const torch::Tensor candidate =
      deferred + first + context_->forward(context).unsqueeze(1) + rule_->forward(rules);
  OrderingLogits out;
  out.order = head_->forward(candidate).squeeze(-1).masked_fill(
      candidate_valid.logical_not(), -std::numeric_limits<float>::infinity());
  out.approach = approach_->forward(candidate).squeeze(-1);
  return out;
}

}  // namespace sacrwb::nn
