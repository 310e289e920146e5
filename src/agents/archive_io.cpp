#include "sacrwb/agents/archive_io.h"

#include <sstream>

#include "sacrwb/core/error.h"

namespace sacrwb::agents {
namespace {

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::ostringstream os;
  os << '[';
  for (std::size_t i = 0; i < shape.size(); ++i) os << (i ? ", " : "") << shape[i];
  os << ']';
  return os.str();
}

// A loaded tensor's sizes, strides and offset are the file's word: they must stay inside its
// storage, or reading it (ours or LibTorch's kernels) runs past the end.
bool within_storage(const torch::Tensor& t) {
  if (!t.defined()) return false;
  if (t.numel() == 0) return true;
  if (!t.has_storage() || t.storage_offset() < 0) return false;
  std::int64_t last = t.storage_offset();
  for (std::int64_t d = 0; d < t.dim(); ++d) {
    if (t.stride(d) < 0) return false;
    last += (t.size(d) - 1) * t.stride(d);
  }
  const auto bytes = static_cast<std::uint64_t>(t.storage().nbytes());
  return static_cast<std::uint64_t>(last + 1) * t.element_size() <= bytes;
}

}  // namespace

torch::Tensor rng_to_tensor(const Rng& r) {
  torch::Tensor t = torch::empty({4}, torch::kInt64);
  for (int i = 0; i < 4; ++i)
    t.data_ptr<std::int64_t>()[i] = static_cast<std::int64_t>(r.state()[i]);
  return t;
}

Rng rng_from_tensor(const torch::Tensor& t) {
  const std::vector<std::int64_t> words = int64s(t, "random-number state", 4);
  Rng::State s{};
  for (int i = 0; i < 4; ++i) s[i] = static_cast<std::uint64_t>(words[i]);
  Rng r;
  r.set_state(s);
  return r;
}

torch::Tensor checked(const torch::Tensor& t, const std::string& key, torch::ScalarType type,
                      const std::vector<std::int64_t>& shape) {
  bool ok = t.defined() && t.scalar_type() == type &&
            t.dim() == static_cast<std::int64_t>(shape.size()) && within_storage(t);
  for (std::size_t i = 0; ok && i < shape.size(); ++i)
    ok = shape[i] < 0 || t.size(static_cast<std::int64_t>(i)) == shape[i];
  if (!ok)
    throw Error("checkpoint entry '" + key + "' is not a " + std::string(c10::toString(type)) +
                " tensor of shape " + shape_text(shape) + " (-1: any)");
  return t.contiguous();
}

torch::Tensor read_checked(torch::serialize::InputArchive& in, const std::string& key,
                           torch::ScalarType type, const std::vector<std::int64_t>& shape) {
  torch::Tensor t;
  in.read(key, t);
  return checked(t, key, type, shape);
}

std::vector<std::int64_t> int64s(const torch::Tensor& t, const std::string& key, std::int64_t n) {
  const torch::Tensor c = checked(t, key, torch::kInt64, {n});
  const auto* p = c.data_ptr<std::int64_t>();
  return std::vector<std::int64_t>(p, p + n);
}

std::vector<std::int64_t> read_int64s(torch::serialize::InputArchive& in, const std::string& key,
                                      std::int64_t n) {
  torch::Tensor t;
  in.read(key, t);
  return int64s(t, key, n);
}

std::vector<double> read_doubles(torch::serialize::InputArchive& in, const std::string& key,
                                 std::int64_t n) {
  const torch::Tensor t = read_checked(in, key, torch::kFloat64, {n});
  const auto* p = t.data_ptr<double>();
  return std::vector<double>(p, p + n);
}

void load_module_checked(torch::nn::Module& module, torch::serialize::InputArchive& in,
                         const std::string& what) {
  struct Expected {
    std::vector<std::int64_t> shape;
    torch::ScalarType type;
  };
  std::vector<std::pair<std::string, Expected>> before;
  for (const auto& p : module.named_parameters())
    before.push_back({p.key(), {p.value().sizes().vec(), p.value().scalar_type()}});
  for (const auto& b : module.named_buffers())
    before.push_back({b.key(), {b.value().sizes().vec(), b.value().scalar_type()}});
  module.load(in);
  auto check = [&](const std::string& name, const torch::Tensor& t) {
    for (const auto& [key, e] : before) {
      if (key != name) continue;
      if (t.sizes().vec() != e.shape || t.scalar_type() != e.type || !within_storage(t))
        throw Error("checkpoint " + what + ": '" + name + "' has shape " +
                    shape_text(t.sizes().vec()) + ", this config needs " + shape_text(e.shape));
      if (t.is_floating_point() && !torch::isfinite(t).all().item<bool>())
        throw Error("checkpoint " + what + ": '" + name + "' holds non-finite values");
      return;
    }
  };
  for (const auto& p : module.named_parameters()) check(p.key(), p.value());
  for (const auto& b : module.named_buffers()) check(b.key(), b.value());
}

}  // namespace sacrwb::agents
