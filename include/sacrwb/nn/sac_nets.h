// LibTorch networks of SAC (docs/training.md): an MLP, the squashed-Gaussian actor
// a = tanh(u), u ~ N(mean, std), and twin Q critics. Options structs, Impl + TORCH_MODULE.
#pragma once

#include <torch/torch.h>

#include <utility>

namespace sacrwb::nn {

struct MlpOptions {
  std::int64_t in = 1, hidden = 256, out = 1, layers = 2;  // hidden layers
};

class MlpImpl : public torch::nn::Module {
 public:
  explicit MlpImpl(const MlpOptions& o);
  torch::Tensor forward(torch::Tensor x);

 private:
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(Mlp);

// log pi(a) of a = tanh(u) for u ~ N(mean, exp(log_std)), with the tanh change of variables:
// log N(u) - log(1 - tanh(u)^2), written as 2 (log 2 - u - softplus(-2u)) for stability.
torch::Tensor squashed_log_prob(const torch::Tensor& u, const torch::Tensor& mean,
                                const torch::Tensor& log_std);

struct ActorOptions {
  std::int64_t obs_dim = 98, hidden = 256;
  double log_std_min = -20.0, log_std_max = 2.0;
};

class SquashedGaussianActorImpl : public torch::nn::Module {
 public:
  explicit SquashedGaussianActorImpl(const ActorOptions& o);
  // Mean and clamped log-std of u, each [n, 1].
  std::pair<torch::Tensor, torch::Tensor> forward(torch::Tensor obs);
  // Reparameterised sample: action in (-1, 1) and its log-probability, each [n, 1].
  std::pair<torch::Tensor, torch::Tensor> sample(torch::Tensor obs, at::Generator& gen);
  torch::Tensor deterministic(torch::Tensor obs);  // tanh(mean)
  // tanh(mean + noise std), with the standard normal noise given ([n, 1]).
  torch::Tensor with_noise(torch::Tensor obs, torch::Tensor noise);

 private:
  ActorOptions opt_;
  Mlp body_{nullptr};
};
TORCH_MODULE(SquashedGaussianActor);

class TwinCriticImpl : public torch::nn::Module {
 public:
  TwinCriticImpl(std::int64_t obs_dim, std::int64_t hidden);
  std::pair<torch::Tensor, torch::Tensor> forward(torch::Tensor obs, torch::Tensor action);

 private:
  Mlp q1_{nullptr}, q2_{nullptr};
};
TORCH_MODULE(TwinCritic);

}  // namespace sacrwb::nn
