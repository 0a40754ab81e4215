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

namespace {
int resolved(int threads) { return threads > 0 ? threads : tbb::info::default_concurrency(); }
}  // namespace

Arena::Arena(int threads)
    : threads_(resolved(threads)),
      wider_pool_(threads_ > tbb::info::default_concurrency()
                      ? std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads_))
                      : nullptr),
      arena_(threads_) {}

}  // namespace aquavis::cpu
