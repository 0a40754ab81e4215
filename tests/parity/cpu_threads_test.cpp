// The CPU backend's use of oneTBB (host/src/cpu/cpu_threads.hpp): the thread count it takes from
// OMP_NUM_THREADS, and run_tasks running every task exactly once, nested or from several callers.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../../host/src/cpu/cpu_threads.hpp"

namespace aquavis::cpu {
namespace {

TEST(CpuThreads, TheCountComesFromOmpNumThreadsElseTheFallback) {
  EXPECT_EQ(thread_count_from(nullptr, 2), 2);
  EXPECT_EQ(thread_count_from("1", 2), 1);
  EXPECT_EQ(thread_count_from("6", 2), 6);
  EXPECT_EQ(thread_count_from("4,2", 2), 4);  // OpenMP's nested list: the first level
  for (const char* bad : {"", "0", "-3", "many", "100000"}) EXPECT_EQ(thread_count_from(bad, 3), 3) << bad;
}

TEST(CpuThreads, AnArenaHasTheThreadsAskedForElseOnePerCpu) {
  Arena three(3);
  EXPECT_EQ(three.threads(), 3);
  EXPECT_EQ(three.tbb().max_concurrency(), 3);
  Arena automatic(0);
  EXPECT_GE(automatic.threads(), 1);
  EXPECT_EQ(automatic.tbb().max_concurrency(), automatic.threads());
}

TEST(CpuThreads, EveryTaskRunsOnceInEveryJob) {
  Arena arena(0);
  std::vector<std::atomic<int>> runs(257);
  for (int job = 0; job < 5000; ++job) {
    const int tasks = job % 258;  // 0 and 1 included: no work, and the caller alone
    run_tasks(arena, tasks, [&](int task) { runs[std::size_t(task)].fetch_add(1); });
    for (int t = 0; t < 257; ++t) ASSERT_EQ(runs[std::size_t(t)].exchange(0), t < tasks ? 1 : 0) << "job " << job;
  }
}

TEST(CpuThreads, ConcurrentAndNestedCallersRunEverything) {
  Arena arena(0);
  std::atomic<long long> sum{0};
  auto caller = [&] {
    for (int job = 0; job < 300; ++job)
      run_tasks(arena, 8, [&](int task) { run_tasks(arena, 4, [&](int inner) { sum.fetch_add(task * 4 + inner + 1); }); });
  };
  std::thread other(caller);
  caller();
  other.join();
  EXPECT_EQ(sum.load(), 2LL * 300 * (32 * 33 / 2));
}

TEST(CpuThreads, ATaskErrorReachesTheCaller) {
  Arena arena(0);
  EXPECT_THROW(run_tasks(arena, 64, [](int task) { if (task == 37) throw std::runtime_error("task 37"); }), std::runtime_error);
  std::atomic<int> after{0};
  run_tasks(arena, 16, [&](int) { after.fetch_add(1); });
  EXPECT_EQ(after.load(), 16);
}

}  // namespace
}  // namespace aquavis::cpu
