// Which devices the parity tests run on. Every device of every backend is tested. A backend named in
// AQUAVIS_REQUIRE_BACKENDS (e.g. "cpu,vulkan,opencl", set by CI) that has no device fails the test;
// elsewhere a missing backend is a visible skip. A backend this build lacks (AQUAVIS_WITH_VULKAN=OFF,
// AQUAVIS_WITH_OPENCL=OFF) is missing too: a skip, or a failure when the list requires it.
#pragma once
#include <gtest/gtest.h>

#include <iostream>
#include <string>
#include <vector>

#include "aquavis/device.hpp"

namespace aquavis::test {

struct DeviceCase {
  Backend backend;
  int index;
  std::string label;  // "vulkan0_llvmpipe" etc.
};

// gtest prints parameters with this instead of their bytes.
inline void PrintTo(const DeviceCase& c, std::ostream* os) { *os << c.label; }

std::vector<DeviceCase> device_cases();  // one per device, plus a placeholder per backend without devices
bool backend_required(Backend backend);
bool backend_built(Backend backend);  // false for a backend configured OFF (AQUAVIS_WITH_VULKAN=OFF, ...)
std::string case_name(const testing::TestParamInfo<DeviceCase>& info);

// Opens the case's device, or records a failure (required backend or a device that will not open)
// and returns null. AQV_OPEN_DEVICE_OR_SKIP turns a null without failure into a visible GTEST_SKIP.
std::unique_ptr<Device> open_or_skip(const DeviceCase& c);
#define AQV_OPEN_DEVICE_OR_SKIP(var, device_case)                                          \
  auto var = ::aquavis::test::open_or_skip(device_case);                                   \
  if (!var) {                                                                              \
    if (!HasFailure())                                                                     \
      GTEST_SKIP() << (::aquavis::test::backend_built(device_case.backend)                 \
                           ? "backend has no device on this machine"                       \
                           : "backend not built (configured AQUAVIS_WITH_<BACKEND>=OFF)"); \
    return;                                                                                \
  }

// Fails the current test if the Vulkan validation layer reported anything since the last call.
void expect_no_validation_messages();

}  // namespace aquavis::test
