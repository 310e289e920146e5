// Faults a user meets: a training process killed at any moment, a disk that fills up, and a
// checkpoint that was damaged on the way. Each runs the real binary.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "experiment/run_dirs.h"
#include "sacrwb/core/checkpoint_file.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"

namespace {

namespace fs = std::filesystem;
using sacrwb::experiment::test_runs::deterministic_rows;
using Clock = std::chrono::steady_clock;

std::string scratch(const std::string& name) {
  const std::string dir = ::testing::TempDir() + name;
  fs::remove_all(dir);
  return dir;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The tiny run of these tests: a checkpoint after every episode (with the replays, several MB,
// so a kill often lands inside a write). `extra` is appended (TOML sections of its own).
// One file per test: ctest runs the tests side by side.
std::string tiny_config(const std::string& test, int episodes, int replay_capacity = 20000,
                        const std::string& extra = "") {
  const std::string path = ::testing::TempDir() + test + "_tiny.toml";
  std::ofstream(path) << "[episode]\nsteps = 60\n[train]\nepisodes = " << episodes
                      << "\ncheckpoint_every = 1\n"
                         "[sac]\nhidden = 32\nbatch = 32\nreplay_capacity = "
                      << replay_capacity << "\nwarmup_steps = 40\nupdates_per_step = 1.0\n"
                      << extra;
  return path;
}

// Starts the binary with `args` (output to `log`); a positive `fsize_limit` caps the size of
// every file it writes (RLIMIT_FSIZE) with SIGXFSZ ignored, so a write past it fails with EFBIG;
// a positive `as_limit` caps its address space (RLIMIT_AS, as `ulimit -v`).
pid_t spawn(const std::vector<std::string>& args, const std::string& log, rlim_t fsize_limit = 0,
            rlim_t as_limit = 0) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  std::FILE* out = std::freopen(log.c_str(), "w", stdout);
  if (out == nullptr || dup2(fileno(stdout), STDERR_FILENO) < 0) _exit(126);
  if (fsize_limit > 0) {
    signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{fsize_limit, fsize_limit};
    if (setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(126);
  }
  if (as_limit > 0) {
    unsetenv("OPENBLAS_NUM_THREADS");  // as a user's shell: the binary bounds it itself
    const rlimit lim{as_limit, as_limit};
    if (setrlimit(RLIMIT_AS, &lim) != 0) _exit(126);
  }
  std::vector<char*> argv{const_cast<char*>(SACRWB_BINARY)};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(SACRWB_BINARY, argv.data());
  _exit(127);
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// wait_exit, but a process still running after `limit_s` is killed and reported as -SIGKILL.
int wait_exit_within(pid_t pid, double limit_s) {
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > limit_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -SIGKILL;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// The command that continues the run in `dir` from wherever a kill left it: a new run when
// not even its config was written, else --resume (which starts over when no checkpoint exists).
std::vector<std::string> continue_args(const std::string& dir, const std::string& config) {
  if (!fs::exists(dir + "/config.toml"))
    return {"train", "--config", config, "--out", dir, "--quiet"};
  return {"train", "--resume", "--out", dir, "--quiet"};
}

// The exported policy: its bytes are the same for the same weights (no wall time in it).
std::string exported_policy(const std::string& run, const std::string& out) {
  fs::remove_all(out);
  const pid_t pid = spawn({"export", "--run", run, "--out", out}, out + ".log");
  EXPECT_EQ(wait_exit(pid), 0) << read_bytes(out + ".log");
  return read_bytes(out + "/checkpoint.pt");
}

// The whole rows of a metrics.csv (a kill may cut the last one short), 0 when there is none.
std::size_t whole_rows(const std::string& path) {
  const std::string text = read_bytes(path);
  const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  return lines > 0 ? lines - 1 : 0;
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

TEST(Faults, TrainingKilledTwentyTimesEndsBitIdenticalToTheUninterruptedRun) {
  constexpr int kEpisodes = 30;
  constexpr int kKills = 20;
  // A ring of 150 transitions at high demand (123 in the first episode, 76 in the second) and 64
  // risk sequences a buffer: the first checkpoint's ring is not full, the second's has wrapped, and
  // kills land in lives resumed from both.
  const std::string config =
      tiny_config("fault_killed", kEpisodes, 200,
                  "[demand]\nprofile = \"high\"\n[risk]\nbuffer_size = 64\nmin_per_buffer = 8\n");
  const std::string whole = scratch("fault_whole"), killed = scratch("fault_killed");
  const std::string one = scratch("fault_one"), log = ::testing::TempDir() + "fault_train.log";
  auto t0 = Clock::now();
  ASSERT_EQ(wait_exit(spawn(
                {"train", "--config", config, "--out", one, "--quiet", "--set", "train.episodes=1"},
                log)),
            0)
      << read_bytes(log);
  const double first_s = seconds_since(t0);  // start-up and one episode
  t0 = Clock::now();
  ASSERT_EQ(wait_exit(spawn({"train", "--config", config, "--out", whole, "--quiet"}, log)), 0)
      << read_bytes(log);
  const double episode_s = std::max(0.0, seconds_since(t0) - first_s) / (kEpisodes - 1);

  // Kill moments spread over start-up, restore and the first two episodes of each life, so the
  // run cannot finish before the last kill; every third kill instead waits for a checkpoint
  // write to begin and lands inside it.
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> moment_s(0.0, first_s + 2 * episode_s);
  int kills = 0, during_write = 0;
  std::vector<std::size_t> rows_at_kill;
  for (int k = 0; k < kKills; ++k) {
    const std::string tmp = killed + "/checkpoint.pt.tmp";
    const bool in_write = k % 3 == 1;
    const double at_s = moment_s(rng);
    const auto start = Clock::now();
    // A life ends at its moment or once it has finished one episode more, whichever is first:
    // on a machine faster now than when the moments were measured the lives still cannot
    // finish the run before the last kill.
    const std::size_t rows_before = whole_rows(killed + "/metrics.csv");
    const pid_t pid = spawn(continue_args(killed, config), log);
    int status = 0;
    bool exited = false;
    for (int polls = 0;; ++polls) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      if (in_write && fs::exists(tmp)) {
        ++during_write;
        break;
      }
      if (in_write ? seconds_since(start) > 60 : seconds_since(start) >= at_s) break;
      if (!in_write && polls % 50 == 0 && whole_rows(killed + "/metrics.csv") > rows_before) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ASSERT_FALSE(exited) << "the run ended before kill " << k << ": " << read_bytes(log);
    kill(pid, SIGKILL);
    const int code = wait_exit(pid);
    EXPECT_TRUE(code == -SIGKILL || code == 0) << code << ": " << read_bytes(log);
    kills += code == -SIGKILL;
    rows_at_kill.push_back(whole_rows(killed + "/metrics.csv"));
    // No kill leaves an unreadable checkpoint: it is the previous one or the new one, whole.
    if (fs::exists(killed + "/checkpoint.pt")) {
      EXPECT_NO_THROW(sacrwb::read_checkpoint_file(killed + "/checkpoint.pt")) << "kill " << k;
    }
  }
  EXPECT_GE(kills, kKills - 1);
  // Lives resumed from a ring not yet full (one episode done) and from a wrapped one (two or more).
  const auto before = std::count(rows_at_kill.begin(), rows_at_kill.end(), std::size_t{1});
  const auto after =
      std::count_if(rows_at_kill.begin(), rows_at_kill.end(), [](std::size_t r) { return r >= 2; });
  std::string at;
  for (std::size_t r : rows_at_kill) at += std::to_string(r) + " ";
  EXPECT_GE(before, 1) << "episodes done at each kill: " << at;
  EXPECT_GE(after, 3) << "episodes done at each kill: " << at;
  EXPECT_GE(during_write, 6) << "kills that were to land inside a checkpoint write did not";
  ASSERT_EQ(wait_exit(spawn(continue_args(killed, config), log)), 0) << read_bytes(log);

  EXPECT_EQ(deterministic_rows(killed).size(), static_cast<std::size_t>(kEpisodes));
  EXPECT_EQ(deterministic_rows(killed), deterministic_rows(whole));
  EXPECT_EQ(exported_policy(killed, killed + "_policy"), exported_policy(whole, whole + "_policy"));
}

TEST(Faults, ACheckpointWritePastAFileSizeLimitFailsClearlyAndKeepsThePreviousOne) {
  const std::string dir = scratch("fault_fsize"), log = dir + ".log";
  ASSERT_EQ(
      wait_exit(spawn({"train", "--config", tiny_config("fault_fsize", 1), "--out", dir, "--quiet"},
                      log)),
      0)
      << read_bytes(log);
  const std::string before = read_bytes(dir + "/checkpoint.pt");
  // The next checkpoint holds more replay than this one: it cannot fit under the limit.
  const rlim_t limit = before.size() + 1024;
  const int code = wait_exit(spawn(
      {"train", "--resume", "--out", dir, "--quiet", "--set", "train.episodes=2"}, log, limit));
  const std::string out = read_bytes(log);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("checkpoint.pt: cannot write"), std::string::npos) << out;
  EXPECT_NE(out.find("File too large"), std::string::npos) << out;
  EXPECT_NE(out.find("previous file"), std::string::npos) << out;
  EXPECT_EQ(read_bytes(dir + "/checkpoint.pt"), before);
  EXPECT_FALSE(fs::exists(dir + "/checkpoint.pt.tmp"));
  // The kept checkpoint resumes.
  EXPECT_EQ(wait_exit(spawn(
                {"train", "--resume", "--out", dir, "--quiet", "--set", "train.episodes=2"}, log)),
            0)
      << read_bytes(log);
  EXPECT_EQ(deterministic_rows(dir).size(), 2u);
}

// Under an address-space limit (`ulimit -v`) a command finishes, or ends with a message and
// exit 1 when memory runs out; it never hangs (OpenBLAS's workers once spun for ever on a failed
// buffer reservation, and the exit waited for them).
TEST(Faults, UnderAnAddressSpaceLimitCommandsEndInsteadOfHanging) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "sanitizers reserve terabytes of address space";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
  GTEST_SKIP() << "sanitizers reserve terabytes of address space";
#endif
#endif
  const std::string log = ::testing::TempDir() + "fault_as.log";
  constexpr rlim_t kSmall = 700ull << 20;  // LibTorch and its libraries map about 600 MB
  EXPECT_EQ(wait_exit_within(
                spawn({"simulate", "--controller", "fcfs", "--steps", "10"}, log, 0, kSmall), 60),
            0)
      << read_bytes(log);
  // A run that needs more than the limit allows: exit 1 and a message, in good time.
  const std::string dir = scratch("fault_as_run");
  const int code = wait_exit_within(
      spawn({"train", "--config", tiny_config("fault_as", 1, 20000000), "--out", dir, "--quiet"},
            log, 0, 900ull << 20),
      120);
  const std::string out = read_bytes(log);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("sacrwb: error:"), std::string::npos) << out;
  EXPECT_NE(out.find("memory"), std::string::npos) << out;
}

// A damaged checkpoint: every command that loads it exits 2 naming the file, and nothing is
// written over (the run's metrics, an export's destination).
TEST(Faults, DamagedCheckpointsExitTwoNamingTheFileAndOverwriteNothing) {
  const std::string dir = scratch("fault_damaged"), log = dir + ".log";
  ASSERT_EQ(
      wait_exit(spawn(
          {"train", "--config", tiny_config("fault_damaged", 1), "--out", dir, "--quiet"}, log)),
      0)
      << read_bytes(log);
  const std::string good = read_bytes(dir + "/checkpoint.pt");
  const std::string metrics = read_bytes(dir + "/metrics.csv");
  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  const std::string dest = scratch("fault_damaged_export");
  fs::create_directories(dest);
  std::ofstream(dest + "/checkpoint.pt") << "keep me";
  for (const std::string& bad : {flipped, good.substr(0, good.size() - 1), good.substr(0, 20),
                                 good.substr(32), std::string("not a checkpoint")}) {
    std::ofstream(dir + "/checkpoint.pt", std::ios::binary | std::ios::trunc) << bad;
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"train", "--resume", "--out", dir, "--quiet"},
          {"eval", "--run", dir, "--seeds", "1", "--steps", "20"},
          {"export", "--run", dir, "--out", dest},
          {"analyze", "attention", "--run", dir}}) {
      const int code = wait_exit(spawn(args, log));
      const std::string out = read_bytes(log);
      EXPECT_EQ(code, 2) << args[0] << ": " << out;
      EXPECT_NE(out.find(dir + "/checkpoint.pt"), std::string::npos) << args[0] << ": " << out;
    }
    EXPECT_EQ(read_bytes(dir + "/metrics.csv"), metrics);
    EXPECT_EQ(read_bytes(dest + "/checkpoint.pt"), "keep me");
  }
}

}  // namespace
