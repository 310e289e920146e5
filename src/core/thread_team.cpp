#include "sacrwb/core/thread_team.h"

#include <sched.h>

#include <algorithm>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SACRWB_CPU_RELAX() _mm_pause()
#else
#define SACRWB_CPU_RELAX() std::this_thread::yield()
#endif

#include "sacrwb/core/error.h"

namespace sacrwb {
namespace {

// A waiting thread pauses for 2,000 spins (tens of microseconds: longer than the serial work
// between two jobs of a network sub-step), then yields its core at each spin, so that a machine
// with fewer cores than threads makes progress; a worker sleeps after 4,000 spins (well under a
// millisecond), so a team does not hold a core while its owner does other work; the caller
// sleeps after as many, so a long job of one member does not hold the caller's core either.
constexpr int kSpinsBeforeYield = 2000;
constexpr int kSpinsBeforeSleep = 4000;

void relax(int spins) {
  if (spins < kSpinsBeforeYield)
    SACRWB_CPU_RELAX();
  else
    std::this_thread::yield();
}

}  // namespace

int ThreadTeam::available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

ThreadTeam::ThreadTeam(int size, Wait wait)
    : size_(size),
      spins_before_sleep_(wait == Wait::kSleep || size > available_cores() ? 0 : kSpinsBeforeSleep),
      errors_(static_cast<std::size_t>(size)) {
  if (size < 1) throw Error("thread team: size " + std::to_string(size) + " is below 1");
  workers_.reserve(static_cast<std::size_t>(size - 1));
  for (int m = 1; m < size; ++m) workers_.emplace_back([this, m] { work(m); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void ThreadTeam::call_member(int member) {
  try {
    call_(job_, member);
  } catch (...) {
    errors_[static_cast<std::size_t>(member)] = std::current_exception();
  }
}

void ThreadTeam::run_erased(Call call, void* job) {
  call_ = call;
  job_ = job;
  if (size_ > 1) {
    pending_.store(size_ - 1, std::memory_order_relaxed);
    generation_.fetch_add(1);  // seq_cst: ordered against a worker's sleeping_ increment
    if (sleeping_.load() > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      wake_.notify_all();
    }
  }
  call_member(0);
  for (int spins = 0; pending_.load(std::memory_order_acquire) > 0; ++spins) {
    if (spins < spins_before_sleep_) {
      relax(spins);
      continue;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    caller_asleep_.store(true);  // seq_cst: the last worker sees it, or this sees pending_ 0
    done_.wait(lock, [&] { return pending_.load() == 0; });
    caller_asleep_.store(false);
  }
  for (std::exception_ptr& e : errors_) {
    if (!e) continue;
    std::exception_ptr first = e;
    for (std::exception_ptr& rest : errors_) rest = nullptr;
    std::rethrow_exception(first);
  }
}

void ThreadTeam::work(int member) {
  std::uint64_t seen = 0;
  for (;;) {
    int spins = 0;
    while (generation_.load() == seen && spins < spins_before_sleep_) relax(spins++);
    if (generation_.load() == seen) {
      std::unique_lock<std::mutex> lock(mutex_);
      sleeping_.fetch_add(1);  // seq_cst: the owner sees it, or this thread sees the new job
      wake_.wait(lock, [&] { return generation_.load() != seen; });
      sleeping_.fetch_sub(1);
    }
    seen = generation_.load();
    if (stop_.load()) return;
    call_member(member);
    if (pending_.fetch_sub(1) == 1 && caller_asleep_.load()) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_one();
    }
  }
}

}  // namespace sacrwb
