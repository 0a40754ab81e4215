// The CPU backend's memory guard: every image, tensor and image-sized scratch buffer of a CPU device is
// reserved against one limit before it is allocated, so that an input too large for the machine is a
// clear Error up front (as Vulkan and OpenCL check their allocation limits) rather than a process that
// grows until the kernel kills it or std::bad_alloc ends it somewhere inside a kernel.
#pragma once
#include <atomic>
#include <cstdint>
#include <string>

namespace aquavis::cpu {

class MemoryBudget;

// Bytes held against a budget until it is destroyed. Movable, not copyable.
class Reservation {
 public:
  Reservation() = default;
  Reservation(Reservation&& other) noexcept : budget_(other.budget_), bytes_(other.bytes_) { other.budget_ = nullptr; }
  Reservation& operator=(Reservation&& other) noexcept;
  Reservation(const Reservation&) = delete;
  Reservation& operator=(const Reservation&) = delete;
  ~Reservation();

 private:
  friend class MemoryBudget;
  Reservation(MemoryBudget* budget, std::uint64_t bytes) : budget_(budget), bytes_(bytes) {}
  MemoryBudget* budget_ = nullptr;
  std::uint64_t bytes_ = 0;
};

class MemoryBudget {
 public:
  // limit 0: the default, default_limit().
  explicit MemoryBudget(std::uint64_t limit);
  std::uint64_t limit() const { return limit_; }
  std::uint64_t used() const { return used_.load(std::memory_order_relaxed); }
  // Throws Error(invalid_argument) "WHAT needs N bytes, more than the CPU backend's memory limit ..."
  // when `bytes` more would pass the limit.
  Reservation reserve(std::uint64_t bytes, const std::string& what);

  // Half the physical memory, and no more than half of the address-space limit (ulimit -v) when one
  // is set: the other half is for what lives outside the device (decoded frames, outputs, stacks).
  static std::uint64_t default_limit();

 private:
  friend class Reservation;
  std::uint64_t limit_;
  std::atomic<std::uint64_t> used_{0};
};

// "1.50 GiB"-style text for messages.
std::string byte_size_text(std::uint64_t bytes);

}  // namespace aquavis::cpu
