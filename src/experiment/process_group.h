// The c10d process group behind data-parallel training: a TCPStore rendezvous served by rank
// 0 and a Gloo process group with an explicit timeout, as an agents::Collective.
#pragma once

#include <memory>
#include <string>

#include "sacrwb/agents/collective.h"
#include "sacrwb/experiment/distributed.h"

namespace sacrwb::experiment {

class ProcessGroup final : public agents::Collective {
 public:
  // Joins the run; throws Error when the store cannot be reached within the timeout.
  explicit ProcessGroup(const DistributedOptions& options);
  ~ProcessGroup() override;
  int rank() const override { return rank_; }
  int world_size() const override { return world_size_; }
  // Rank 0's `text` on every rank (through the store): the run's config, for instance.
  std::string share_text(const std::string& key, const std::string& text);

 protected:
  void allreduce_sum(torch::Tensor& flat) override;
  void broadcast(torch::Tensor& flat) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_, world_size_;
};

}  // namespace sacrwb::experiment
