// Shared helpers of the Vulkan backend: error checking, logging, the instance and device description.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aquavis/device.hpp"
#include "../core/fault_injection.hpp"
#include "aquavis/error.hpp"

namespace aquavis::vk {

// "VK_ERROR_DEVICE_LOST" etc.; "VK_RESULT(<number>)" for codes this build does not know.
const char* result_name(VkResult result);

// Throws Error(device, "call failed: CODE (file:line)"); VK_TIMEOUT gives Error(timeout).
[[noreturn]] void throw_failure(VkResult result, const char* call, const char* file, int line);


}  // namespace aquavis::vk

// Checks a Vulkan call; anything but VK_SUCCESS throws aquavis::Error naming the call and the code.
#define AQV_VK_CHECK(call)                                                                  \
  do {                                                                                      \
    const VkResult aqv_vk_result_ = (call);                                                 \
    if (aqv_vk_result_ != VK_SUCCESS) ::aquavis::vk::throw_failure(aqv_vk_result_, #call, __FILE__, __LINE__); \
  } while (0)

// AQV_VK_CHECK at a fault-injection point (core/fault_injection.hpp): when a test arms that point, the
// call is not made and `injected` is its result, so the failure takes the real one's path.
#define AQV_VK_CHECK_AT(point, injected, call)                                              \
  do {                                                                                      \
    const VkResult aqv_vk_result_ = ::aquavis::fault_injection::fails(point) ? (injected) : (call); \
    if (aqv_vk_result_ != VK_SUCCESS) ::aquavis::vk::throw_failure(aqv_vk_result_, #call, __FILE__, __LINE__); \
  } while (0)

// Like AQV_VK_CHECK, but VK_INCOMPLETE (a list that grew between two enumeration calls) is accepted.
#define AQV_VK_CHECK_ENUM(call)                                                             \
  do {                                                                                      \
    const VkResult aqv_vk_result_ = (call);                                                 \
    if (aqv_vk_result_ != VK_SUCCESS && aqv_vk_result_ != VK_INCOMPLETE)                    \
      ::aquavis::vk::throw_failure(aqv_vk_result_, #call, __FILE__, __LINE__);              \
  } while (0)

namespace aquavis::vk {

// A VkInstance (API 1.1 or newer) with, when DeviceOptions::vulkan_validation is set, the Khronos
// validation layer and a debug-utils messenger that logs and counts every warning and error. Shared by
// the devices opened from it; the last owner destroys it. It holds the log sink of its devices.
class Instance {
 public:
  // Throws Error(backend_unavailable) when the loader, the instance or the requested layer is missing.
  static std::shared_ptr<Instance> create(const DeviceOptions& options);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  VkInstance handle() const { return instance_; }
  bool validation() const { return validation_; }
  std::uint32_t api_version() const { return api_version_; }
  // The physical devices aquavis can use (API >= 1.1 and a compute queue), in the loader's order; the
  // position in this list is the device index of DeviceInfo.
  const std::vector<VkPhysicalDevice>& devices() const { return devices_; }
  // For destructors and other paths that must not throw: one warning through the options' sink.
  void log_problem(const std::string& message) const noexcept;
  const LogSink& log() const { return log_; }

 private:
  Instance() = default;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  bool validation_ = false;
  std::uint32_t api_version_ = 0;
  std::vector<VkPhysicalDevice> devices_;
  LogSink log_;
};

// Properties of a physical device that the backend needs besides DeviceInfo.
struct PhysicalDeviceDetails {
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memory{};
  std::uint32_t subgroup_size = 0;
  VkDeviceSize max_allocation = 0;
  std::uint32_t queue_family = 0;          // the compute queue family used
  std::uint32_t timestamp_valid_bits = 0;  // of that family; 0 = no timestamps
  bool portability_subset = false;         // VK_KHR_portability_subset must be enabled
};

PhysicalDeviceDetails query_details(VkPhysicalDevice physical);
DeviceInfo describe(VkPhysicalDevice physical, int index);

}  // namespace aquavis::vk
