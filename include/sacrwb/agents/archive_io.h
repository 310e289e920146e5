// Reading and writing the parts of a checkpoint (a torch archive) that the agents own: every
// RNG stream as a tensor, and reads that check what they get. A checkpoint that passed the
// container's checksum (core/checkpoint_file.h) can still come from another build or config;
// these checks make that an Error naming the entry, never a read past a tensor's end or a
// network of the wrong shape.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "sacrwb/core/rng.h"

namespace sacrwb::agents {

torch::Tensor rng_to_tensor(const Rng& r);
// Throws Error unless t holds the 4 int64 words of an Rng state.
Rng rng_from_tensor(const torch::Tensor& t);

// t itself (contiguous) when it is a tensor of `type` whose shape matches `shape` (-1: any size
// in that dimension); throws Error naming `key` otherwise.
torch::Tensor checked(const torch::Tensor& t, const std::string& key, torch::ScalarType type,
                      const std::vector<std::int64_t>& shape);
// The entry `key`, which must be a tensor of `type` whose shape matches `shape` (-1: any size
// in that dimension); throws Error naming the key otherwise.
torch::Tensor read_checked(torch::serialize::InputArchive& in, const std::string& key,
                           torch::ScalarType type, const std::vector<std::int64_t>& shape);
// `n` int64 / double values (a 1-D tensor of exactly n).
std::vector<std::int64_t> int64s(const torch::Tensor& t, const std::string& key, std::int64_t n);
std::vector<std::int64_t> read_int64s(torch::serialize::InputArchive& in, const std::string& key,
                                      std::int64_t n);
std::vector<double> read_doubles(torch::serialize::InputArchive& in, const std::string& key,
                                 std::int64_t n);

// module->load(in), then every parameter and buffer must have the shape and type it had before
// and hold finite values; throws Error naming `what` and the tensor otherwise.
void load_module_checked(torch::nn::Module& module, torch::serialize::InputArchive& in,
                         const std::string& what);

}  // namespace sacrwb::agents
