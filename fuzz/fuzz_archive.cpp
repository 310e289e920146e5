// A checkpoint's payload, as if the container's checks had passed (fuzz_run_dir fuzzes those):
// LibTorch's archive loader, then every entry `eval`, `export` and `train --resume` read, with
// the config fixed to archive_config.toml. Every failure must be an InputError (exit 2).
// LibTorch's loader is slow (about 100 archives a second) and findings inside it are reported,
// not patched (docs/checkpoints.md).
//
// Input: the payload (a LibTorch archive).
#include <torch/torch.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Run run;
  const std::string path = (run.dir / kCheckpointFile).string();
  try {
    torch::serialize::InputArchive in;
    load_archive_payload(in, std::string(reinterpret_cast<const char*>(data), size), path);
    read_run(in, path, run);
  } catch (const InputError&) {
  }
  return 0;
}
