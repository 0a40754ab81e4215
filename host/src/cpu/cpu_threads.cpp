#include "cpu_threads.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <cstdlib>
#include <memory>

namespace aquavis::cpu {

int thread_count_from(const char* omp_num_threads, int fallback) {
  if (omp_num_threads == nullptr) return fallback;
  char* end = nullptr;
  const long n = std::strtol(omp_num_threads, &end, 10);
  if (end == omp_num_threads || n < 1 || n > 1024) return fallback;
  return int(n);
}

int cpu_threads() {
  static const int count = thread_count_from(std::getenv("OMP_NUM_THREADS"), tbb::info::default_concurrency());
  return count;
}

tbb::task_arena& cpu_arena() {
  // TBB's worker pool stops at the CPU count; more threads than CPUs (as OpenMP allowed) needs a
  // process-wide limit above it, held for the life of the process.
  static const std::unique_ptr<tbb::global_control> wider_pool =
      cpu_threads() > tbb::info::default_concurrency()
          ? std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(cpu_threads()))
          : nullptr;
  static tbb::task_arena arena(cpu_threads());
  return arena;
}

}  // namespace aquavis::cpu
