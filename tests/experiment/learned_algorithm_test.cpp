// A learned algorithm registered from outside the built-in table (experiment/algorithms.h)
// trains, resumes and evaluates through the command line's own code (cli::main_entry), as
// sac, wang and safe-sac do.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "run_dirs.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/checkpoint_file.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/experiment/algorithms.h"
#include "sacrwb/sim/world.h"
#include "trainer_common.h"

namespace sacrwb::experiment {
namespace {
namespace fs = std::filesystem;

constexpr const char* kCreep = "creep";

// Every controlled vehicle in the zone drives at one acceleration.
class CreepController final : public control::Controller {
 public:
  explicit CreepController(double accel_mps2) : accel_mps2_(accel_mps2) {}
  std::string name() const override { return kCreep; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    const double control = view.config().layout.control_distance_m;
    for (int i = 0; i < static_cast<int>(view.vehicles().size()); ++i)
      if (view.vehicles()[i].in_control_zone(control))
        sink.set(i, sim::Command::accel(accel_mps2_));
  }

 private:
  double accel_mps2_;
};

// What it learns: the acceleration, raised after an episode without a collision and lowered
// after one with, from 0.5 m/s^2. Its checkpoint is "episodes accel".
struct CreepState {
  std::int64_t episodes = 0;
  double accel_mps2 = 0.5;
};
CreepState read_state(const std::string& path) {
  std::istringstream in(read_checkpoint_file(path));
  CreepState s;
  in >> s.episodes >> s.accel_mps2;
  return s;
}

TrainSummary train_creep(RunSetup& run, const TrainOptions&) {
  CreepState s = run.restore ? read_state(run.checkpoint.string()) : CreepState{};
  if (run.restore) truncate_training_log(run.metrics.string(), s.episodes);
  TrainingLogWriter log(run.metrics.string());
  control::EpisodeOptions episode;
  episode.decision_steps = run.cfg.env.episode_steps;
  for (std::int64_t ep = s.episodes; ep < run.cfg.train.episodes; ++ep) {
    sim::World world(run.cfg.scenario, static_cast<std::uint64_t>(run.cfg.train.seed + ep));
    CreepController creep(s.accel_mps2);
    const control::EpisodeResult r =
        control::run_episode(world, creep, run.cfg.control.human, episode);
    s.accel_mps2 += r.metrics.collisions == 0 ? 0.25 : -0.5;
    s.episodes = ep + 1;
    EpisodeRecord record;
    record.episode = s.episodes;
    record.env_steps = s.episodes * episode.decision_steps;
    record.crossed = r.metrics.crossed;
    record.collisions = r.metrics.collisions;
    record.delay_s = r.metrics.delay_s;
    log.write(record);
    std::ostringstream out;
    out << s.episodes << ' ' << s.accel_mps2;
    write_checkpoint_file(run.checkpoint.string(), out.str());
  }
  return {s.episodes, s.episodes * episode.decision_steps, s.episodes, 0.0};
}

std::unique_ptr<control::Controller> load_creep(const std::string& run_dir, const TrainConfig&) {
  return std::make_unique<CreepController>(
      read_state((fs::path(run_dir) / "checkpoint.pt").string()).accel_mps2);
}

void register_creep() {
  static const bool once = [] {
    LearnedAlgorithm a;
    a.name = kCreep;
    a.help = "a constant acceleration, raised while nothing collides (a test's)";
    a.train = train_creep;
    a.controller = load_creep;
    register_learned_algorithm(std::move(a));
    return true;
  }();
  (void)once;
}

int sacrwb_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "sacrwb");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return cli::main_entry(static_cast<int>(argv.size()), argv.data());
}

std::vector<std::string> train_args(const std::string& dir, int episodes) {
  return {"train", "--out",
          dir,     "--quiet",
          "--set", "algorithm=creep",
          "--set", "episode.steps=60",
          "--set", "train.episodes=" + std::to_string(episodes),
          "--set", "demand.profile=medium"};
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(LearnedAlgorithm, ARegisteredOneTrainsResumesAndEvaluatesThroughTheCli) {
  register_creep();
  const std::string whole = test_runs::fresh_dir("creep_whole");
  const std::string halves = test_runs::fresh_dir("creep_halves");
  ASSERT_EQ(sacrwb_cli(train_args(whole, 4)), 0);
  // Two episodes, then the same command with --resume to four: the same run.
  ASSERT_EQ(sacrwb_cli(train_args(halves, 2)), 0);
  EXPECT_EQ(read_state(halves + "/checkpoint.pt").episodes, 2);
  std::vector<std::string> resume = train_args(halves, 4);
  resume.push_back("--resume");
  ASSERT_EQ(sacrwb_cli(resume), 0);
  EXPECT_EQ(file_text(fs::path(whole) / "checkpoint.pt"),
            file_text(fs::path(halves) / "checkpoint.pt"));
  const CreepState s = read_state(whole + "/checkpoint.pt");
  EXPECT_EQ(s.episodes, 4);
  EXPECT_NE(s.accel_mps2, 0.5);  // it learned something
  // metrics.csv: a header and one row an episode, the same either way but for wall time.
  std::istringstream rows(file_text(fs::path(halves) / "metrics.csv"));
  int lines = 0;
  for (std::string line; std::getline(rows, line);) ++lines;
  EXPECT_EQ(lines, 5);

  // `eval --run` drives with what it learned, by the registered controller: another learned
  // acceleration, another delay.
  auto eval = [](const std::string& dir) {
    testing::internal::CaptureStdout();
    const int rc = sacrwb_cli({"eval", "--run", dir, "--seeds", "1", "--episodes", "1", "--steps",
                               "60", "--quiet", "--format", "json"});
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_EQ(rc, 0) << out;
    return nlohmann::json::parse(out);
  };
  const nlohmann::json learned = eval(whole);
  EXPECT_EQ(learned.at("controller"), "creep:" + whole);
  EXPECT_GT(learned.at("crossed").get<double>(), 0.0);
  write_checkpoint_file(halves + "/checkpoint.pt", "4 0");
  const nlohmann::json coasting = eval(halves);
  EXPECT_NE(learned.at("delay_s").get<double>(), coasting.at("delay_s").get<double>());
}

TEST(LearnedAlgorithm, AnUnknownNameListsTheRegisteredOnesAndATakenNameIsRefused) {
  register_creep();
  try {
    (void)learned_algorithm("creeep");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("algorithm"), std::string::npos) << what;
    for (const char* name : {"sac", "wang", "safe-sac", "creep"})
      EXPECT_NE(what.find(name), std::string::npos) << name << " in " << what;
  }
  LearnedAlgorithm again;
  again.name = kCreep;
  again.train = train_creep;
  again.controller = load_creep;
  EXPECT_THROW(register_learned_algorithm(again), Error);
  LearnedAlgorithm nothing;
  nothing.name = "nothing";
  EXPECT_THROW(register_learned_algorithm(nothing), Error);
}

}  // namespace
}  // namespace sacrwb::experiment
