// A checkpoint's payload, as if the container's checks had passed (fuzz_run_dir fuzzes those):
// LibTorch's archive loader, then every entry `eval`, `export` and `train --resume` read, with
// the config fixed to archive_config.toml. Every failure must be an InputError (exit 2).
// LibTorch's loader is slow (a few hundred archives a second) and findings inside it are reported,
// not patched (docs/checkpoints.md).
//
// LibTorch's loader can make a tensor whose storage holds fewer bytes than it reports (it does not
// check a data record's size against the pickle's element count), and every later read of it
// runs past the buffer, ours or LibTorch's. Under AddressSanitizer the harness looks for such
// tensors before sacrwb's reads, skips the input and counts it as LibTorch's finding.
//
// SACRWB_FUZZ_REPLAY=LIST replays the inputs LIST names (one path a line) instead of fuzzing,
// each in a child forked from this process after LibTorch and the run are loaded once (a fresh
// process per input costs seconds): the child's output goes to INPUT.log, its wait status to
// INPUT.status (scripts/fuzz.sh sorts a campaign's crashes with it).
//
// Input: the payload (a LibTorch archive).
#include <fcntl.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <unordered_set>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#include <sanitizer/asan_interface.h>
#define SACRWB_FUZZ_ASAN 1
#endif
#endif

#include "checkpoint.h"
#include "sacrwb/agents/archive_io.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/core/error.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/train_config.h"

namespace fs = std::filesystem;
using namespace sacrwb;
using namespace sacrwb::experiment;

namespace {

// The run directory (its config) and the agents a resume loads into, made once: building them
// for every input would cost more than the parsing under test.
struct Run {
  fs::path dir;
  TrainConfig cfg;
  std::unique_ptr<agents::Sac> sac;
  std::unique_ptr<agents::RiskPredictor> risk;
  Run() {
    torch::set_num_threads(1);
    // Every c10::Error captures and symbolizes a backtrace: most of the time of an input that
    // LibTorch rejects, and no part of what is under test.
    c10::SetStackTraceFetcher([] { return std::string(); });
    dir = fs::temp_directory_path() / ("sacrwb-fuzz-run-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    fs::copy_file(fs::path(SACRWB_FUZZ_DIR) / "archive_config.toml", dir / kConfigFile,
                  fs::copy_options::overwrite_existing);
    cfg = load_train_config((dir / kConfigFile).string(), {});
    sac = std::make_unique<agents::Sac>(env::obs_dim(cfg.env.obs), cfg.sac, 0);
    risk = std::make_unique<agents::RiskPredictor>(cfg.risk_for_variant(), cfg.risk_state_dim(), 0);
  }
  ~Run() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

// What eval and export read (load_actor), what train --resume reads (SacTraining::restore in
// src/experiment/trainer.cpp), each on its own: a seed that holds one part exercises its checks
// without the rest (fuzz/make_archive_seeds.cpp).
void read_run(torch::serialize::InputArchive& in, const std::string& path, Run& run) {
  auto each = [&](auto&& read) {
    try {
      read_entries(in, path, read);
    } catch (const InputError&) {
    }
  };
  each([&](torch::serialize::InputArchive& a) { load_actor(a, run.dir.string(), run.cfg); });
  each([&](torch::serialize::InputArchive& a) {
    torch::serialize::InputArchive sac_in;
    a.read("sac", sac_in);
    run.sac->load(sac_in);
  });
  each([&](torch::serialize::InputArchive& a) {
    torch::serialize::InputArchive risk_in;
    if (!a.try_read("risk", risk_in)) throw InputError(path + ": no risk predictor");
    run.risk->load(risk_in);
  });
  each([&](torch::serialize::InputArchive& a) {
    read_run_counters(a);
    torch::Tensor rng, ranks;
    a.read("explore_rng", rng);
    agents::rng_from_tensor(rng);
    if (a.try_read("ranks", ranks)) agents::int64s(ranks, "ranks", 2);
  });
}

// Whether any tensor reachable from `v` has a storage shorter than it reports: ASan poisons
// the bytes past the end of each allocation. Without ASan nothing can tell, and nothing is found.
class ShortStorageFinder {
 public:
  bool any(const torch::IValue& v, int depth = 0) {
    if (depth > kMaxDepth) return false;
    if (v.isTensor()) return short_storage(v.toTensor());
    if (v.isTensorList()) {
      for (const torch::Tensor& t : v.toTensorVector())
        if (short_storage(t)) return true;
      return false;
    }
    if (v.isList()) {
      for (const torch::IValue& e : v.toListRef())
        if (any(e, depth + 1)) return true;
      return false;
    }
    if (v.isTuple()) {
      for (const torch::IValue& e : v.toTupleRef().elements())
        if (any(e, depth + 1)) return true;
      return false;
    }
    if (v.isGenericDict()) {
      for (const auto& kv : v.toGenericDict())
        if (any(kv.key(), depth + 1) || any(kv.value(), depth + 1)) return true;
      return false;
    }
    if (v.isObject()) {
      const auto object = v.toObject();
      if (!seen_.insert(object.get()).second) return false;
      for (const torch::IValue& slot : object->slots())
        if (any(slot, depth + 1)) return true;
    }
    return false;
  }

 private:
  static constexpr int kMaxDepth = 64;
  static bool short_storage(const torch::Tensor& t) {
#ifdef SACRWB_FUZZ_ASAN
    if (!t.defined() || !t.has_storage()) return false;
    const std::size_t bytes = t.storage().nbytes();
    const void* data = t.storage().data();
    return bytes > 0 && data != nullptr &&
           __asan_region_is_poisoned(const_cast<void*>(data), bytes);
#else
    (void)t;
    return false;
#endif
  }
  std::unordered_set<const void*> seen_;
};

bool has_short_storage(torch::serialize::InputArchive& in) {
  ShortStorageFinder finder;
  try {
    for (const std::string& key : in.keys()) {
      torch::IValue v;
      if (in.try_read(key, v) && finder.any(v)) return true;
    }
  } catch (const c10::Error&) {  // an archive LibTorch cannot walk: sacrwb's reads must cope
  }
  return false;
}

// Printed at 1, 2, 4, ...; with SACRWB_FUZZ_SKIPS set, also a line per input appended to that
// file, which outlives the worker processes of libFuzzer's -fork mode (scripts/fuzz.sh counts it).
void count_short_storage() {
  static std::uint64_t count = 0;
  ++count;
  if ((count & (count - 1)) == 0)
    std::fprintf(stderr, "fuzz_archive: LibTorch-short-storage inputs skipped: %llu\n",
                 static_cast<unsigned long long>(count));
  if (const char* file = std::getenv("SACRWB_FUZZ_SKIPS")) {
    if (std::FILE* f = std::fopen(file, "a")) {
      std::fputs("short storage\n", f);
      std::fclose(f);
    }
  }
}

Run& the_run() {
  static Run run;
  return run;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

constexpr unsigned kReplayTimeout_s = 20;  // as scripts/fuzz.sh's -timeout

void replay(const char* list) {
  the_run();
  std::ifstream paths(list);
  for (std::string path; std::getline(paths, path);) {
    if (path.empty()) continue;
    std::ifstream file(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(file)),
                            std::istreambuf_iterator<char>());
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int log = ::open((path + ".log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(log, 1);
      ::dup2(log, 2);
      ::alarm(kReplayTimeout_s);  // a hang ends with SIGALRM
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      std::fflush(nullptr);
      ::_exit(0);
    }
    int status = -1;
    if (pid > 0) ::waitpid(pid, &status, 0);
    std::ofstream(path + ".status") << status << "\n";
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* list = std::getenv("SACRWB_FUZZ_REPLAY")) {
    replay(list);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Run& run = the_run();
  const std::string path = (run.dir / kCheckpointFile).string();
  try {
    torch::serialize::InputArchive in;
    load_archive_payload(in, std::string(reinterpret_cast<const char*>(data), size), path);
    if (has_short_storage(in)) {
      count_short_storage();
      return 0;
    }
    read_run(in, path, run);
  } catch (const InputError&) {
  }
  return 0;
}
