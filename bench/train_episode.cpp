// Wall time of one paper-protocol episode (1000 decision steps at medium demand, learning on)
// so the 500-episode protocol can be projected. Runs `train` for 3 episodes: the first is the
// warm-up (random actions fill the replay), the next two learn at configs/paper.toml's ratio.
//   build/bench/train_episode [updates_per_step] [variant] [section.key=value ...]
// Further arguments are config overrides, e.g. risk.labels=counterfactual.
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "sacrwb/core/csv.h"
#include "sacrwb/experiment/train.h"

int main(int argc, char** argv) {
  using namespace sacrwb;
  const std::string ratio = argc > 1 ? argv[1] : "0.25";
  const std::string variant = argc > 2 ? argv[2] : "full";
  const std::string dir =
      (std::filesystem::temp_directory_path() / "sacrwb_bench_episode").string();
  std::filesystem::remove_all(dir);
  experiment::TrainOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.overrides = {"train.episodes=3",        "episode.steps=1000",
                 "sac.warmup_steps=1000",   "sac.updates_per_step=" + ratio,
                 "train.save_replay=false", "variant=" + variant};
  std::string extra;
  for (int i = 3; i < argc; ++i) {
    o.overrides.push_back(argv[i]);
    extra += std::string(", ") + argv[i];
  }
  experiment::train(o);
  const CsvTable t = read_csv(dir + "/metrics.csv");
  const int wall = t.column("wall_s");
  const double w1 = parse_csv_number(t, 0, wall), w3 = parse_csv_number(t, 2, wall);
  const double per_episode = (w3 - w1) / 2.0;
  std::printf(
      "variant %s, updates_per_step %s%s: warm-up episode %.1f s, learning episode %.1f s, "
      "500 episodes ~ %.0f min\n",
      variant.c_str(), ratio.c_str(), extra.c_str(), w1, per_episode, 500 * per_episode / 60.0);
  std::filesystem::remove_all(dir);
  return 0;
}
