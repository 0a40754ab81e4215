#include "support/backends.hpp"

#include <cctype>
#include <cstdlib>
#include <sstream>

#include "aquavis/error.hpp"
#if AQUAVIS_HAS_VULKAN
#include "aquavis/vulkan.hpp"
#endif

namespace aquavis::test {

bool backend_required(Backend backend) {
  const char* env = std::getenv("AQUAVIS_REQUIRE_BACKENDS");
  if (!env) return false;
  std::stringstream list(env);
  for (std::string item; std::getline(list, item, ',');)
    if (item == to_string(backend)) return true;
  return false;
}

bool backend_built(Backend backend) {
  switch (backend) {
    case Backend::cpu: return true;
    case Backend::vulkan: return AQUAVIS_HAS_VULKAN;
    case Backend::opencl: return AQUAVIS_HAS_OPENCL;
  }
  return false;
}

std::vector<DeviceCase> device_cases() {
  std::vector<DeviceCase> cases;
  for (Backend b : {Backend::cpu, Backend::vulkan, Backend::opencl}) {
    std::vector<DeviceInfo> list;
    try {
      list = enumerate_devices(b);
    } catch (const Error&) {
    }
    if (list.empty()) cases.push_back({b, -1, std::string(to_string(b)) + (backend_built(b) ? "_missing" : "_not_built")});
    for (const auto& info : list) {
      // "vulkan0_llvmpipe", "opencl0_pthread": the backend, the index and the first word of the name.
      std::string label = std::string(to_string(b)) + std::to_string(info.index) + "_";
      for (char ch : info.name) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) break;
        label += ch;
      }
      cases.push_back({b, info.index, label});
    }
  }
  return cases;
}

std::string case_name(const testing::TestParamInfo<DeviceCase>& info) { return info.param.label; }

std::unique_ptr<Device> open_or_skip(const DeviceCase& c) {
  if (c.index < 0) {
    if (backend_required(c.backend)) {
      // Also when this build lacks the backend (AQUAVIS_WITH_...=OFF): the list asked for it.
      std::string why;
      try {
        enumerate_devices(c.backend);
      } catch (const Error& e) {
        why = std::string(": ") + e.what();
      }
      ADD_FAILURE() << "backend " << to_string(c.backend) << " is required (AQUAVIS_REQUIRE_BACKENDS) but has no device" << why;
    }
    return nullptr;
  }
  try {
    return open_device(c.backend, c.index, DeviceOptions::from_environment());
  } catch (const Error& e) {
    ADD_FAILURE() << "could not open " << c.label << ": " << e.what();
    return nullptr;
  }
}

void expect_no_validation_messages() {
#if AQUAVIS_HAS_VULKAN
  static std::uint64_t seen = 0;
  const std::uint64_t now = vulkan_validation_message_count();
  EXPECT_EQ(now, seen) << "the Vulkan validation layer reported " << (now - seen) << " message(s) (see stderr)";
  seen = now;
#endif  // else no Vulkan in this build, no validation layer
}

}  // namespace aquavis::test
