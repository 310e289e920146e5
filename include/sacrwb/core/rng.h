// Random number streams: xoshiro256** seeded through SplitMix64 from (seed, stream index).
// Each world and component owns its own Rng (no global RNG); the state is plain data, so
// snapshots and checkpoints copy it and a restored stream continues bit for bit.
#pragma once

#include <array>
#include <cstdint>

namespace sacrwb {

// Mixes a seed and a stream index into an independent 64-bit seed.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

class Rng {
 public:
  Rng() : Rng(0, 0) {}
  Rng(std::uint64_t seed, std::uint64_t stream);

  std::uint64_t next_u64();
  // Uniform in [0, 1).
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Exponential with rate 1.
  double exponential();
  // Standard normal (Box-Muller; no cached second value so the state stays minimal).
  double normal();
  bool bernoulli(double p) { return uniform() < p; }

  using State = std::array<std::uint64_t, 4>;
  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }
  bool operator==(const Rng& o) const { return s_ == o.s_; }

 private:
  State s_{};
};

}  // namespace sacrwb
