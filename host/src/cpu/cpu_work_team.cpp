#include "cpu_work_team.hpp"

#include <sched.h>

#include <chrono>
#include <cstdlib>
#include <exception>
#include <string>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace aquavis::cpu {
namespace {

void cpu_relax() {
#if defined(__x86_64__)
  _mm_pause();
#endif
}

// How long a thread spins before it sleeps in the kernel. A futex wake-up costs ~30-60 us on this VM;
// the CPU pipeline's jobs come every ~0.1-1 ms, so a short spin keeps an idle worker ready for the next
// one when the cores are free, and costs a loaded machine at most this much per job.
constexpr auto spin_time = std::chrono::microseconds(50);

// The claim word's task index while a job is being set up: no task count reaches it.
constexpr std::uint64_t closed_job = 0x7fffffffu;

template <class Ready>
void spin_then(Ready ready) {
  const auto until = std::chrono::steady_clock::now() + spin_time;
  for (int i = 1; !ready(); ++i) {
    cpu_relax();
    if (i % 64 == 0 && std::chrono::steady_clock::now() > until) return;
  }
}

int default_participants() {
  if (const char* env = std::getenv("OMP_NUM_THREADS")) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);  // "4" or "4,2" (OpenMP's nested list: the first level)
    if (end != env && n >= 1 && n <= 1024) return int(n);
  }
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, int(std::thread::hardware_concurrency()));
}

}  // namespace

void wait_at_least(const std::atomic<int>& counter, int target) {
  spin_then([&] { return counter.load(std::memory_order_acquire) >= target; });
  for (int v = counter.load(std::memory_order_acquire); v < target; v = counter.load(std::memory_order_acquire))
    counter.wait(v, std::memory_order_acquire);
}

WorkTeam& WorkTeam::shared() {
  static WorkTeam team(default_participants());
  return team;
}

WorkTeam::WorkTeam(int participants) : participants_(std::max(1, participants)) {
  for (int p = 1; p < participants_; ++p) workers_.emplace_back([this, p] { work(p); });
}

WorkTeam::~WorkTeam() {
  stop_.store(true);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (auto& t : workers_) t.join();
}

void WorkTeam::work(int participant) {
  std::uint32_t seen = 0;
  for (;;) {
    spin_then([&] { return generation_.load(std::memory_order_acquire) != seen; });
    std::uint32_t g = generation_.load(std::memory_order_acquire);
    while (g == seen) {
      generation_.wait(seen, std::memory_order_acquire);
      g = generation_.load(std::memory_order_acquire);
    }
    if (stop_.load()) return;
    seen = g;
    drain(g, participant);
  }
}

void WorkTeam::drain(std::uint32_t generation, int participant) {
  for (;;) {
    std::uint64_t c = claim_.load(std::memory_order_acquire);
    if (std::uint32_t(c >> 32) != generation) return;
    // tasks_ may already belong to a later job; then claim_ has moved on too and the exchange fails.
    const int tasks = tasks_.load(std::memory_order_acquire);
    const int task = int(std::uint32_t(c));
    if (task >= tasks) return;
    if (!claim_.compare_exchange_weak(c, c + 1, std::memory_order_acq_rel)) continue;
    try {
      (*fn_.load(std::memory_order_relaxed))(task, participant);
    } catch (...) {
      const std::lock_guard lock(error_mutex_);
      if (!first_error_) first_error_ = std::current_exception();
    }
    if (done_.fetch_add(1, std::memory_order_acq_rel) + 1 == tasks) done_.notify_all();
  }
}

void WorkTeam::run(int tasks, const TaskFn& fn) {
  if (tasks <= 0) return;
  std::unique_lock lock(busy_, std::try_to_lock);
  if (!lock.owns_lock() || participants_ == 1 || tasks == 1) {
    for (int t = 0; t < tasks; ++t) fn(t, 0);
    return;
  }
  const std::uint32_t g = generation_.load(std::memory_order_relaxed) + 1;
  // Close the last job before tasks_ changes: a worker that read the last job's claim word long ago
  // and now reads the new tasks_ (acquire) also sees this store, so its exchange fails. Without it a
  // late worker could claim "task k of the last job" with k below the new count and run task k of the
  // new job a second time (tests/parity/work_team_test.cpp caught it once in ~200k jobs).
  claim_.store((std::uint64_t(g) << 32) | closed_job, std::memory_order_relaxed);
  done_.store(0, std::memory_order_relaxed);
  fn_.store(&fn, std::memory_order_relaxed);
  tasks_.store(tasks, std::memory_order_release);
  claim_.store(std::uint64_t(g) << 32, std::memory_order_release);
  generation_.store(g, std::memory_order_release);
  generation_.notify_all();
  drain(g, 0);
  wait_at_least(done_, tasks);
  std::exception_ptr error;
  {
    const std::lock_guard error_lock(error_mutex_);
    std::swap(error, first_error_);
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace aquavis::cpu
