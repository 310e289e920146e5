// The learned ordering policy's network (docs/ordering.md): it reads the vehicles within reach
// as a set (control/ordering_observation.h) and scores each candidate order of the lookahead
// manager.
//   h = Blocks(Linear(F -> d)(x))          pre-LN Transformer blocks, no positional encoding:
//                                          permutation-equivariant over the vehicles
//   a_c = sum_n (deferred_cn W_d h_n + first_cn W_f h_n)   the vehicles the candidate moves
//   logit_c = MLP(a_c + W_g mean_n h_n + W_r rule_c)
//   approach_c = MLP'(the same): applying candidate c, approach at the other blend (a logit)
// A candidate acts on few vehicles (one to four), so they are summed, not averaged with the
// rest: a mean over every vehicle would dilute the one head a candidate makes wait.
// Padded vehicles and candidates are masked; a padded candidate's logit is -inf.
#pragma once

#include <torch/torch.h>

#include "sacrwb/nn/risk_transformer.h"

namespace sacrwb::nn {

struct OrderingNetOptions {
  std::int64_t features = 13, rules = 7;  // flags: deferred, first rank (fixed)
  std::int64_t d_model = 64, heads = 4, layers = 2, ffn = 128;
};

struct OrderingLogits {
  torch::Tensor order;     // [B, C]: which candidate; -inf for padding
  torch::Tensor approach;  // [B, C]: with candidate c, whether to approach at the other blend
};

class OrderingNetImpl : public torch::nn::Module {
 public:
  explicit OrderingNetImpl(const OrderingNetOptions& o);
  // vehicles [B, N, F], valid [B, N] bool (each sample with at least one vehicle), flags
  // [B, C, N, G], rules [B, C, R], candidate_valid [B, C] bool.
  OrderingLogits forward(const torch::Tensor& vehicles, const torch::Tensor& valid,
                         const torch::Tensor& flags, const torch::Tensor& rules,
                         const torch::Tensor& candidate_valid);
  const OrderingNetOptions& options() const { return opt_; }

 private:
  OrderingNetOptions opt_;
  torch::nn::Linear embed_{nullptr}, deferred_{nullptr}, first_{nullptr}, context_{nullptr},
      rule_{nullptr};
  torch::nn::ModuleList blocks_;
  torch::nn::LayerNorm norm_{nullptr};
  torch::nn::Sequential head_{nullptr}, approach_{nullptr};
};
TORCH_MODULE(OrderingNet);

}  // namespace sacrwb::nn
