// The CPU backend's worker threads: one team for every CPU kernel, in place of OpenMP.
//
// Why not OpenMP: on this 2-vCPU VM an OpenMP team collapses as soon as anything else runs -- every
// region ends in a barrier that waits for a worker the scheduler parked behind another process, so the
// 320x240 MSRCR went from 3.1 ms to 48-68 ms beside a build (OMP_WAIT_POLICY=passive: 5.9 ms, one
// thread: 7.2 ms). Here tasks are claimed one at a time from a shared counter and the caller takes part:
// a worker that has not woken up yet claims nothing, so the caller only ever waits for tasks that are
// already running, never for a thread that has not started.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace aquavis::cpu {

class WorkTeam {
 public:
  // fn(task, participant): participant 0 is the caller, 1..size()-1 the workers; a participant runs one
  // task at a time, so per-participant scratch needs no locks.
  using TaskFn = std::function<void(int task, int participant)>;

  // The process-wide team: OMP_NUM_THREADS participants when set (as with OpenMP before), else one per
  // CPU this process may run on.
  static WorkTeam& shared();

  explicit WorkTeam(int participants);
  ~WorkTeam();
  WorkTeam(const WorkTeam&) = delete;
  WorkTeam& operator=(const WorkTeam&) = delete;

  int size() const { return participants_; }
  // Runs fn for every task in [0, tasks) and returns when all have finished. A call made while the team
  // is busy (another thread's job, or from inside a task) runs its tasks on the calling thread alone.
  void run(int tasks, const TaskFn& fn);

 private:
  void work(int participant);
  // Claims and runs tasks of the current job until none is left; false once the job has moved on.
  void drain(std::uint32_t generation, int participant);

  int participants_;
  std::mutex busy_;
  // (generation << 32) | next unclaimed task: a claim is a compare-exchange on both, so a late worker
  // can never claim a task of a job that has already finished.
  std::atomic<std::uint64_t> claim_{0};
  std::atomic<std::uint32_t> generation_{0};  // workers sleep on this between jobs
  std::atomic<int> tasks_{0};
  std::atomic<const TaskFn*> fn_{nullptr};
  std::atomic<int> done_{0};
  std::atomic<bool> stop_{false};
  std::mutex error_mutex_;
  std::exception_ptr first_error_;  // of the current job, rethrown to its caller
  std::vector<std::thread> workers_;
};

// Waits until counter >= target: a short spin, then a futex wait (the producer notifies).
void wait_at_least(const std::atomic<int>& counter, int target);

}  // namespace aquavis::cpu
