// A fixed team of threads that runs one job on every member at once and returns when all have
// finished (fork-join). Built for jobs of tens of microseconds, many times a second: members
// spin briefly between jobs, then sleep, so that a team holds no core for long while its owner
// does other work; the caller, waiting for the others, spins as briefly, then sleeps too. Used
// by sim::Network to step a grid's intersections on several cores (docs/simulator.md,
// "Networks"), and, waiting by sleeping alone (Wait::kSleep), by experiment::VectorEnv for its
// worlds and by parallel_for for compare's and ablate's runs.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace sacrwb {

class ThreadTeam {
 public:
  // How members wait for a job and the caller for the members. kSpinThenSleep suits jobs back
  // to back (a grid's sub-steps). kSleep suits jobs with other work between them (a Python
  // loop between two VectorEnv steps) or long ones: on a loaded machine a spinning thread
  // spends its share of the core before the job comes, and then waits for the core (two
  // threads on a busy 2-core machine stepped 16 worlds at 60 % of a sleeping team's rate).
  // A kSpinThenSleep team larger than the cores this process may run on waits by sleeping:
  // some member is then always off its core, and spinning for it only delays it (the grid's
  // bit-for-bit test of 2 and 3 threads, on 2 cores beside another busy process: 85 s with
  // every team spinning, 19 s with the 3-thread team sleeping).
  enum class Wait { kSpinThenSleep, kSleep };

  // The cores this process may run on (its CPU affinity; at least 1).
  static int available_cores();

  // `size` members: the calling thread and size - 1 workers.
  explicit ThreadTeam(int size, Wait wait = Wait::kSpinThenSleep);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return size_; }

  // Calls job(member) for every member in [0, size) at once, member 0 on the calling thread;
  // returns when every call has returned and rethrows the exception of the lowest member that
  // threw. `job` must not call run() of the same team.
  template <class Job>
  void run(Job& job) {
    run_erased([](void* j, int member) { (*static_cast<Job*>(j))(member); }, &job);
  }

 private:
  using Call = void (*)(void*, int);
  void run_erased(Call call, void* job);
  void work(int member);
  void call_member(int member);

  const int size_;
  const int spins_before_sleep_;
  Call call_ = nullptr;
  void* job_ = nullptr;
  std::vector<std::exception_ptr> errors_;
  std::atomic<std::uint64_t> generation_{0};  // one more per job; workers wait for a change
  std::atomic<int> pending_{0};               // workers still running the current job
  std::atomic<int> sleeping_{0};
  std::atomic<bool> caller_asleep_{false};  // the caller sleeps until the last worker is done
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
};

}  // namespace sacrwb
