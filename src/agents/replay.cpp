#include "sacrwb/agents/replay.h"

#include <cstring>

#include "sacrwb/agents/archive_io.h"
#include "sacrwb/core/error.h"

namespace sacrwb::agents {

ReplayBuffer::ReplayBuffer(std::int64_t capacity, std::int64_t obs_dim)
    : capacity_(capacity), dim_(obs_dim) {
  // torch::empty does not touch the pages: memory is committed as the buffer fills.
  const auto f = torch::TensorOptions().dtype(torch::kFloat32);
  obs_ = torch::empty({capacity, obs_dim}, f);
  next_obs_ = torch::empty({capacity, obs_dim}, f);
  action_ = torch::empty({capacity, 1}, f);
  reward_ = torch::empty({capacity, 1}, f);
  terminated_ = torch::empty({capacity, 1}, f);
}

void ReplayBuffer::add(const float* obs, float action, float reward, const float* next_obs,
                       bool terminated) {
  const std::int64_t i = next_;
  std::memcpy(obs_.data_ptr<float>() + i * dim_, obs, sizeof(float) * dim_);
  if (next_obs)
    std::memcpy(next_obs_.data_ptr<float>() + i * dim_, next_obs, sizeof(float) * dim_);
  else
    std::memset(next_obs_.data_ptr<float>() + i * dim_, 0, sizeof(float) * dim_);
  action_.data_ptr<float>()[i] = action;
  reward_.data_ptr<float>()[i] = reward;
  terminated_.data_ptr<float>()[i] = terminated ? 1.0f : 0.0f;
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

Batch ReplayBuffer::sample(std::int64_t batch, Rng& rng) const {
  if (size_ == 0) throw Error("ReplayBuffer::sample on an empty buffer");
  torch::Tensor idx = torch::empty({batch}, torch::kInt64);
  auto* p = idx.data_ptr<std::int64_t>();
  for (std::int64_t k = 0; k < batch; ++k)
    p[k] = static_cast<std::int64_t>(rng.next_u64() % static_cast<std::uint64_t>(size_));
  return {obs_.index_select(0, idx), action_.index_select(0, idx), reward_.index_select(0, idx),
          next_obs_.index_select(0, idx), terminated_.index_select(0, idx)};
}

void ReplayBuffer::save(torch::serialize::OutputArchive& out) const {
  // Rotate so the oldest transition comes first; loading then continues the ring exactly.
  auto ordered = [&](const torch::Tensor& t) {
    // clone(): serialising a view would write the whole preallocated storage.
    if (size_ < capacity_) return t.slice(0, 0, size_).clone();
    return torch::cat({t.slice(0, next_, capacity_), t.slice(0, 0, next_)});
  };
  out.write("obs", ordered(obs_));
  out.write("next_obs", ordered(next_obs_));
  out.write("action", ordered(action_));
  out.write("reward", ordered(reward_));
  out.write("terminated", ordered(terminated_));
  out.write("meta", torch::tensor({capacity_, dim_, size_}, torch::kInt64));
}

void ReplayBuffer::load(torch::serialize::InputArchive& in) {
  const std::vector<std::int64_t> m = read_int64s(in, "meta", 3);
  if (m[1] != dim_)
    throw Error("checkpoint replay has observation size " + std::to_string(m[1]) + ", expected " +
                std::to_string(dim_));
  if (m[2] < 0) throw Error("checkpoint replay has a negative size");
  const std::int64_t n = std::min(m[2], capacity_);
  for (const char* key : {"obs", "next_obs", "action", "reward", "terminated"}) {
    const bool rows_of_obs = std::string(key) == "obs" || std::string(key) == "next_obs";
    const torch::Tensor t = read_checked(in, key, torch::kFloat32, {m[2], rows_of_obs ? dim_ : 1});
    torch::Tensor& dst = std::string(key) == "obs"        ? obs_
                         : std::string(key) == "next_obs" ? next_obs_
                         : std::string(key) == "action"   ? action_
                         : std::string(key) == "reward"   ? reward_
                                                          : terminated_;
    dst.slice(0, 0, n).copy_(t.slice(0, t.size(0) - n, t.size(0)));
  }
  size_ = n;
  next_ = n % capacity_;
}

}  // namespace sacrwb::agents
