// What data-parallel training needs from a process group (docs/distributed.md): averaged
// gradients, parameters copied from rank 0, and sums of small per-rank values. The learners
// hold a Collective* that is null in a single process, where nothing is exchanged. The
// implementation over c10d and Gloo lives in the experiment layer (distributed.h).
#pragma once

#include <torch/torch.h>

#include <vector>

namespace sacrwb::agents {

class Collective {
 public:
  virtual ~Collective() = default;
  virtual int rank() const = 0;
  virtual int world_size() const = 0;

  // Replaces the gradients of `params` by their mean over the ranks: the gradients are packed
  // into one flat buffer and reduced in one call (a bucket per network, not a call per tensor).
  void average_gradients(const std::vector<torch::Tensor>& params);
  // Copies rank 0's values of `tensors` to every rank, packed into one buffer.
  void broadcast_from_rank0(const std::vector<torch::Tensor>& tensors);
  // Sums `values` over the ranks, in place.
  void sum(std::vector<double>& values);
  // True when `flag` holds on every rank: the collective decision of a gate, so that every
  // rank takes part in the same number of reductions.
  bool all(bool flag);

 protected:
  // Sums a contiguous CPU tensor over the ranks, in place.
  virtual void allreduce_sum(torch::Tensor& flat) = 0;
  // Copies rank 0's contents of a contiguous CPU tensor to every rank.
  virtual void broadcast(torch::Tensor& flat) = 0;
};

}  // namespace sacrwb::agents
