// A test-only seam that makes a device call fail or time out on purpose (issue 18, "Device faults").
// The three backends consult it at four points: an allocation (buffer, image or tensor creation), a
// submit (vkQueueSubmit, clEnqueueNDRangeKernel, the CPU stream's submit), a wait (vkWaitForFences, the
// OpenCL event poll, the CPU stream's wait) and a program build (vkCreateComputePipelines,
// clBuildProgram). The call site substitutes the injected result code for the real call's and goes on
// down its normal failure path, so an injected fault becomes exactly what a real one becomes.
//
// Armed from AQUAVIS_INJECT_FAULT, read once when the library loads, or by arm() in a test. A spec is
// POINT:EFFECT@N[,POINT:EFFECT@N...]:
//   POINT   alloc | submit | wait | build
//   EFFECT  fail | timeout (wait only) -- the Nth call and every later one (a device that stays broken)
//           fail-once | timeout-once   -- the Nth call only (a transient fault)
//   N       1-based count of that point's calls in this process
// e.g. AQUAVIS_INJECT_FAULT=wait:timeout@3 times out the third wait. Unarmed, a check is one relaxed
// atomic load. Not for production: nothing but the tests and docs/reliability.md name it.
#pragma once
#include <atomic>
#include <string>
#include <string_view>

namespace aquavis::fault_injection {

enum class Point { alloc, submit, wait, build };
enum class Effect { none, fail, timeout };

namespace detail {
extern std::atomic<bool> armed;
Effect next(Point point);
}  // namespace detail

// What the current call at `point` must do instead of succeeding. Counts the call when armed.
inline Effect check(Point point) {
  if (!detail::armed.load(std::memory_order_relaxed)) return Effect::none;
  return detail::next(point);
}
inline bool fails(Point point) { return check(point) != Effect::none; }

// Replaces what is armed (and restarts the counts); throws Error(invalid_argument) for a bad spec. An
// empty spec disarms.
void arm(std::string_view spec);
void disarm();
// How many calls at `point` were counted since arm(), and how many faults were injected in all.
long calls(Point point);
long injected();

const char* to_string(Point point);

}  // namespace aquavis::fault_injection
