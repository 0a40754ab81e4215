#include "cpu_memory.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "aquavis/error.hpp"

namespace aquavis::cpu {

Reservation& Reservation::operator=(Reservation&& other) noexcept {
  if (this != &other) {
    Reservation gone(std::move(*this));
    budget_ = other.budget_;
    bytes_ = other.bytes_;
    other.budget_ = nullptr;
  }
  return *this;
}

Reservation::~Reservation() {
  if (budget_) budget_->used_.fetch_sub(bytes_, std::memory_order_relaxed);
}

MemoryBudget::MemoryBudget(std::uint64_t limit) : limit_(limit ? limit : default_limit()) {}

Reservation MemoryBudget::reserve(std::uint64_t bytes, const std::string& what) {
  std::uint64_t used = used_.load(std::memory_order_relaxed);
  do {
    if (bytes > limit_ || used > limit_ - bytes)
      throw Error(ErrorKind::invalid_argument,
                  what + " needs " + std::to_string(bytes) + " bytes (" + byte_size_text(bytes) +
                      "), more than the CPU backend's memory limit allows: " + std::to_string(limit_) + " bytes (" +
                      byte_size_text(limit_) + "), " + byte_size_text(used) +
                      " of it in use (the limit: AQUAVIS_CPU_MEMORY_LIMIT, DeviceOptions::cpu_memory_limit; default half "
                      "the physical memory)");
  } while (!used_.compare_exchange_weak(used, used + bytes, std::memory_order_relaxed));
  return Reservation(this, bytes);
}

std::uint64_t MemoryBudget::default_limit() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  std::uint64_t limit = pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) / 2 : (std::uint64_t(4) << 30);
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) limit = std::min<std::uint64_t>(limit, as.rlim_cur / 2);
  return limit;
}

std::string byte_size_text(std::uint64_t bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
  double v = double(bytes);
  int u = 0;
  while (v >= 1024 && u < 4) v /= 1024, ++u;
  char text[32];
  std::snprintf(text, sizeof text, u ? "%.2f %s" : "%.0f %s", v, units[u]);
  return text;
}

}  // namespace aquavis::cpu
