// Writes the seeds of fuzz_archive into the folder given: checkpoint payloads of freshly made
// agents for the config given (fuzz/archive_config.toml), in parts (each part exercises its
// own checks; small parts parse faster). Usage: make_archive_seeds DIR CONFIG
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "checkpoint.h"
#include "sacrwb/agents/archive_io.h"
#include "sacrwb/agents/risk.h"
#include "sacrwb/agents/sac.h"
#include "sacrwb/env/observation.h"
#include "sacrwb/experiment/train_config.h"

using namespace sacrwb;
using namespace sacrwb::experiment;
namespace fs = std::filesystem;

namespace {

std::string payload(torch::serialize::OutputArchive& out) {
  std::ostringstream os;
  out.save_to(os);
  return os.str();
}

void seed(const fs::path& dir, const std::string& name, const std::string& payload) {
  std::ofstream(dir / name, std::ios::binary) << payload;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const fs::path out(argv[1]);
  fs::create_directories(out);
  const TrainConfig cfg = load_train_config(argv[2], {});
  agents::Sac sac(env::obs_dim(cfg.env.obs), cfg.sac, 1);
  agents::RiskPredictor risk(cfg.risk_for_variant(), cfg.risk_state_dim(), 1);

  torch::serialize::OutputArchive counters;
  write_run_counters(counters, {3, 90, 0.5, 1.5});
  counters.write("explore_rng", agents::rng_to_tensor(Rng(5, 1)));
  counters.write("ranks", torch::tensor({0, 1}, torch::kInt64));
  seed(out, "counters", payload(counters));

  torch::serialize::OutputArchive actor, actor_sac;
  sac.save_actor(actor_sac);
  actor.write("sac", actor_sac);
  seed(out, "actor", payload(actor));

  torch::serialize::OutputArchive sac_only, sac_full;
  sac.save(sac_full, true);
  sac_only.write("sac", sac_full);
  seed(out, "sac", payload(sac_only));

  torch::serialize::OutputArchive risk_only, risk_full;
  risk.save(risk_full, true);
  risk_only.write("risk", risk_full);
  seed(out, "risk", payload(risk_only));
  return 0;
}
