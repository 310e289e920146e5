#include "sacrwb/agents/collective.h"

namespace sacrwb::agents {
namespace {

// Writes consecutive slices of `flat` back into `tensors` (in their own dtypes).
void unpack(const torch::Tensor& flat, const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  std::int64_t offset = 0;
  for (const auto& t : tensors) {
    const std::int64_t n = t.numel();
    t.copy_(flat.narrow(0, offset, n).view(t.sizes()).to(t.dtype()));
    offset += n;
  }
}

}  // namespace

void Collective::average_gradients(const std::vector<torch::Tensor>& params) {
  if (world_size() <= 1 || params.empty()) return;
  std::vector<torch::Tensor> grads;
  grads.reserve(params.size());
  for (const auto& p : params) {
    // A parameter the loss did not reach has no gradient yet; on another rank it may have one.
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  std::vector<torch::Tensor> flat;
  flat.reserve(grads.size());
  for (const auto& g : grads) flat.push_back(g.reshape({-1}));
  torch::Tensor bucket = torch::cat(flat).contiguous();
  allreduce_sum(bucket);
  bucket.div_(static_cast<double>(world_size()));
  unpack(bucket, grads);
}

void Collective::broadcast_from_rank0(const std::vector<torch::Tensor>& tensors) {
  if (world_size() <= 1 || tensors.empty()) return;
  std::vector<torch::Tensor> flat;
  for (const auto& t : tensors) flat.push_back(t.detach().reshape({-1}));
  torch::Tensor bucket = torch::cat(flat).contiguous();
  broadcast(bucket);
  unpack(bucket, tensors);
}

void Collective::sum(std::vector<double>& values) {
  if (world_size() <= 1 || values.empty()) return;
  torch::Tensor t = torch::tensor(values, torch::kFloat64);
  allreduce_sum(t);
  const double* p = t.data_ptr<double>();
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = p[i];
}

bool Collective::all(bool flag) {
  std::vector<double> failing{flag ? 0.0 : 1.0};
  sum(failing);
  return failing[0] == 0.0;
}

}  // namespace sacrwb::agents
