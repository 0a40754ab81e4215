// The CPU backend's threads: oneTBB, in one process-wide arena for every CPU kernel.
//
// Why not OpenMP: on this 2-vCPU VM an OpenMP team collapses as soon as anything else runs -- every
// region ends in a barrier that waits for a worker the scheduler parked behind another process, so the
// 320x240 MSRCR went from 3.1 ms to 48-68 ms beside a build (OMP_WAIT_POLICY=passive: 5.9 ms, one
// thread: 7.2 ms). TBB's work stealing has no such barrier: the caller runs every task no worker has
// taken, so it only ever waits for tasks that are already running, never for a thread that has not
// started (docs/benchmarks.md, "CPU MSRCR per-frame overheads").
#pragma once
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

namespace aquavis::cpu {

// The thread count OMP_NUM_THREADS asks for ("4", or OpenMP's nested list "4,2": its first level),
// else `fallback` (also when it is unset, empty or not a count in 1..1024).
int thread_count_from(const char* omp_num_threads, int fallback);

// The arena every CPU kernel runs in: OMP_NUM_THREADS threads when set (the backend's knob since it
// used OpenMP), else one per CPU this process may run on (TBB reads the affinity mask). The calling
// thread is one of them.
tbb::task_arena& cpu_arena();
int cpu_threads();

// Runs fn(task) for every task in [0, tasks) in the arena and returns when all have finished. Each
// task is stolen on its own (simple_partitioner, grain 1), so the caller's decomposition is the work
// split exactly and a thread that a loaded machine parks holds at most the task it is running.
template <class Fn>
void run_tasks(int tasks, const Fn& fn) {
  if (tasks <= 0) return;
  if (tasks == 1) {
    fn(0);
    return;
  }
  cpu_arena().execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tasks, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int task = range.begin(); task != range.end(); ++task) fn(task);
        },
        tbb::simple_partitioner());
  });
}

}  // namespace aquavis::cpu
