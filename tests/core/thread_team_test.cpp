// ThreadTeam (core/thread_team.h): every member runs each job once, at once, and a member's
// exception reaches the caller without breaking the team.
#include "sacrwb/core/thread_team.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sacrwb {
namespace {

TEST(ThreadTeam, EveryMemberRunsEveryJobOnce) {
  struct Case {
    int size;
    ThreadTeam::Wait wait;
  };
  for (const auto [size, wait] :
       {Case{1, ThreadTeam::Wait::kSpinThenSleep}, Case{2, ThreadTeam::Wait::kSpinThenSleep},
        Case{3, ThreadTeam::Wait::kSpinThenSleep}, Case{2, ThreadTeam::Wait::kSleep},
        Case{3, ThreadTeam::Wait::kSleep}}) {
    ThreadTeam team(size, wait);
    std::vector<int> calls(static_cast<std::size_t>(size), 0);
    std::vector<std::thread::id> threads(static_cast<std::size_t>(size));
    for (int job = 0; job < 500; ++job) {
      auto count = [&](int member) {
        ++calls[static_cast<std::size_t>(member)];
        threads[static_cast<std::size_t>(member)] = std::this_thread::get_id();
      };
      team.run(count);
      // Everything a member wrote is visible here, after run() returns.
      for (int m = 0; m < size; ++m) ASSERT_EQ(calls[static_cast<std::size_t>(m)], job + 1);
    }
    EXPECT_EQ(threads[0], std::this_thread::get_id());
    for (int m = 1; m < size; ++m) EXPECT_NE(threads[static_cast<std::size_t>(m)], threads[0]);
  }
}

TEST(ThreadTeam, MembersRunAtOnce) {
  // A barrier with a timeout: each member waits until every member has arrived, and notes
  // whether they all did before its time ran out. Run one after another, the first member would
  // wait alone until the timeout and note that they did not.
  constexpr int kMembers = 3;
  constexpr auto kTimeout = std::chrono::seconds(10);
  ThreadTeam team(kMembers);
  std::atomic<int> arrived{0};
  std::array<std::atomic<bool>, kMembers> met{};
  auto meet = [&](int member) {
    arrived.fetch_add(1);
    const auto until = std::chrono::steady_clock::now() + kTimeout;
    while (arrived.load() < kMembers && std::chrono::steady_clock::now() < until)
      std::this_thread::yield();
    met[member] = arrived.load() == kMembers;
  };
  team.run(meet);
  for (int m = 0; m < kMembers; ++m) EXPECT_TRUE(met[m].load()) << "member " << m;
}

TEST(ThreadTeam, TheLowestMembersExceptionReachesTheCallerAndTheTeamGoesOn) {
  ThreadTeam team(3);
  auto fail = [](int member) {
    if (member >= 1) throw std::runtime_error("member " + std::to_string(member));
  };
  try {
    team.run(fail);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "member 1");
  }
  // A worker that slept between jobs wakes for the next one.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::atomic<int> ran{0};
  auto count = [&](int) { ran.fetch_add(1); };
  team.run(count);
  EXPECT_EQ(ran.load(), 3);
  EXPECT_THROW(ThreadTeam(0), std::exception);
}

// A job far longer than the spins (the caller sleeps while member 1 works): run() still returns
// after the member, with its writes visible, job after job.
TEST(ThreadTeam, TheCallerWaitsOutAJobLongerThanItsSpins) {
  for (ThreadTeam::Wait wait : {ThreadTeam::Wait::kSpinThenSleep, ThreadTeam::Wait::kSleep}) {
    ThreadTeam team(2, wait);
    int written = 0;
    for (int job = 1; job <= 5; ++job) {
      auto slow = [&](int member) {
        if (member == 1) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          written = job;
        }
      };
      team.run(slow);
      ASSERT_EQ(written, job);
    }
  }
}

}  // namespace
}  // namespace sacrwb
