// The CPU backend's WorkTeam: every task runs exactly once per job, whatever the threads do.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../../host/src/cpu/cpu_work_team.hpp"

namespace aquavis::cpu {
namespace {

TEST(WorkTeam, EveryTaskRunsOnceInEveryJob) {
  WorkTeam team(3);
  std::vector<std::atomic<int>> runs(257);
  for (int job = 0; job < 20000; ++job) {  // a late-worker race once showed in ~200k jobs
    const int tasks = 1 + job % 257;
    team.run(tasks, [&](int task, int participant) {
      ASSERT_GE(participant, 0);
      ASSERT_LT(participant, team.size());
      runs[std::size_t(task)].fetch_add(1);
    });
    for (int t = 0; t < 257; ++t) ASSERT_EQ(runs[std::size_t(t)].exchange(0), t < tasks ? 1 : 0) << "job " << job;
  }
}

TEST(WorkTeam, ConcurrentAndNestedCallersRunEverything) {
  WorkTeam team(2);
  std::atomic<long long> sum{0};
  auto caller = [&] {
    for (int job = 0; job < 300; ++job)
      team.run(8, [&](int task, int) {
        team.run(4, [&](int inner, int) { sum.fetch_add(task * 4 + inner + 1); });  // nested: caller alone
      });
  };
  std::thread other(caller);
  caller();
  other.join();
  EXPECT_EQ(sum.load(), 2LL * 300 * (32 * 33 / 2));
}

TEST(WorkTeam, ATaskErrorReachesTheCaller) {
  WorkTeam team(2);
  EXPECT_THROW(team.run(64, [](int task, int) { if (task == 37) throw std::runtime_error("task 37"); }), std::runtime_error);
  std::atomic<int> after{0};
  team.run(16, [&](int, int) { after.fetch_add(1); });
  EXPECT_EQ(after.load(), 16);
}

}  // namespace
}  // namespace aquavis::cpu
