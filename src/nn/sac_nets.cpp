#include "sacrwb/nn/sac_nets.h"

#include <cmath>

namespace sacrwb::nn {

MlpImpl::MlpImpl(const MlpOptions& o) {
  torch::nn::Sequential seq;
  std::int64_t width = o.in;
  for (std::int64_t i = 0; i < o.layers; ++i) {
    seq->push_back(torch::nn::Linear(width, o.hidden));
    seq->push_back(torch::nn::ReLU());
    width = o.hidden;
  }
  seq->push_back(torch::nn::Linear(width, o.out));
  net_ = register_module("net", seq);
}

torch::Tensor MlpImpl::forward(torch::Tensor x) { return net_->forward(x); }

torch::Tensor squashed_log_prob(const torch::Tensor& u, const torch::Tensor& mean,
                                const torch::Tensor& log_std) {
  const double half_log_2pi = 0.5 * std::log(2.0 * M_PI);
  const torch::Tensor z = (u - mean) * torch::exp(-log_std);
  const torch::Tensor gauss = -0.5 * z * z - log_std - half_log_2pi;
  const torch::Tensor log_det = 2.0 * (std::log(2.0) - u - torch::softplus(-2.0 * u));
  return gauss - log_det;
}

SquashedGaussianActorImpl::SquashedGaussianActorImpl(const ActorOptions& o) : opt_(o) {
  body_ = register_module("body", Mlp(MlpOptions{o.obs_dim, o.hidden, 2, 2}));
}

std::pair<torch::Tensor, torch::Tensor> SquashedGaussianActorImpl::forward(torch::Tensor obs) {
  const torch::Tensor out = body_->forward(obs);
  const torch::Tensor mean = out.slice(1, 0, 1);
  const torch::Tensor log_std = out.slice(1, 1, 2).clamp(opt_.log_std_min, opt_.log_std_max);
  return {mean, log_std};
}

std::pair<torch::Tensor, torch::Tensor> SquashedGaussianActorImpl::sample(torch::Tensor obs,
                                                                          at::Generator& gen) {
  auto [mean, log_std] = forward(obs);
  const torch::Tensor eps = torch::randn(mean.sizes(), gen, mean.options());
  const torch::Tensor u = mean + eps * torch::exp(log_std);
  return {torch::tanh(u), squashed_log_prob(u, mean, log_std)};
}

torch::Tensor SquashedGaussianActorImpl::deterministic(torch::Tensor obs) {
  return torch::tanh(forward(obs).first);
}

torch::Tensor SquashedGaussianActorImpl::with_noise(torch::Tensor obs, torch::Tensor noise) {
  auto [mean, log_std] = forward(obs);
  return torch::tanh(mean + noise * torch::exp(log_std));
}

TwinCriticImpl::TwinCriticImpl(std::int64_t obs_dim, std::int64_t hidden) {
  q1_ = register_module("q1", Mlp(MlpOptions{obs_dim + 1, hidden, 1, 2}));
  q2_ = register_module("q2", Mlp(MlpOptions{obs_dim + 1, hidden, 1, 2}));
}

std::pair<torch::Tensor, torch::Tensor> TwinCriticImpl::forward(torch::Tensor obs,
                                                                torch::Tensor action) {
  const torch::Tensor x = torch::cat({obs, action}, 1);
  return {q1_->forward(x), q2_->forward(x)};
}

}  // namespace sacrwb::nn
