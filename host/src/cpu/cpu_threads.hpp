// The CPU backend's threads: oneTBB, in one arena per CPU device (CpuDevice::arena) for its kernels.
//
// Why not OpenMP: on this 2-vCPU VM an OpenMP team collapses as soon as anything else runs -- every
// region ends in a barrier that waits for a worker the scheduler parked behind another process, so the
// 320x240 MSRCR went from 3.1 ms to 48-68 ms beside a build (OMP_WAIT_POLICY=passive: 5.9 ms, one
// thread: 7.2 ms). TBB's work stealing has no such barrier: the caller runs every task no worker has
// taken, so it only ever waits for tasks that are already running, never for a thread that has not
// started (docs/benchmarks.md, "CPU MSRCR per-frame overheads").
#pragma once
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <memory>

namespace aquavis::cpu {

// The thread count OMP_NUM_THREADS asks for ("4", or OpenMP's nested list "4,2": its first level),
// else `fallback` (also when it is unset, empty or not a count in 1..1024).
int thread_count_from(const char* omp_num_threads, int fallback);

// The arena of one CPU device: `threads` threads (DeviceOptions::cpu_threads), or one per CPU this
// process may run on (TBB reads the affinity mask) when 0. The calling thread is one of them.
class Arena {
 public:
  explicit Arena(int threads);
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;
  int threads() const { return threads_; }
  tbb::task_arena& tbb() { return arena_; }

 private:
  int threads_;
  // TBB's worker pool stops at the CPU count; more threads than CPUs (as OpenMP allowed) needs a
  // process-wide limit above it while the device lives (with several, TBB keeps the smallest).
  std::unique_ptr<tbb::global_control> wider_pool_;
  tbb::task_arena arena_;
};

// Runs fn(task) for every task in [0, tasks) in `arena` and returns when all have finished. Each
// task is stolen on its own (simple_partitioner, grain 1), so the caller's decomposition is the work
// split exactly and a thread that a loaded machine parks holds at most the task it is running.
template <class Fn>
void run_tasks(Arena& arena, int tasks, const Fn& fn) {
  if (tasks <= 0) return;
  if (tasks == 1) {
    fn(0);
    return;
  }
  arena.tbb().execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tasks, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int task = range.begin(); task != range.end(); ++task) fn(task);
        },
        tbb::simple_partitioner());
  });
}

}  // namespace aquavis::cpu
