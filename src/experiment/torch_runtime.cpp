// LibTorch's process-wide settings for a sacrwb command.
#include <dlfcn.h>
#include <malloc.h>
#include <torch/torch.h>

#include "sacrwb/experiment/policy.h"

namespace sacrwb::experiment {

void set_torch_threads(int threads) {
  torch::set_num_threads(threads);
  // glibc hands freed blocks above 128 KB straight back to the kernel, so every forward pass
  // page-faults its activations in again (a fifth of the predictor's time); keep them.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // LibTorch's setting does not reach OpenBLAS's own pool, whose idle threads spin and steal
  // the core from side-by-side processes; give it the same count.
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    f(threads);
}
}  // namespace sacrwb::experiment
