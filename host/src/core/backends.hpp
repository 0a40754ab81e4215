// What each backend offers the device registry (host/src/core/device_registry.cpp).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "aquavis/device.hpp"

namespace aquavis {
std::vector<DeviceInfo> cpu_devices();
std::unique_ptr<Device> open_cpu_device(int index);
// The Vulkan and OpenCL lists throw Error when the API itself cannot be loaded; the registry reports it.
std::vector<DeviceInfo> vulkan_devices();
std::unique_ptr<Device> open_vulkan_device(int index);
std::vector<DeviceInfo> opencl_devices();
std::unique_ptr<Device> open_opencl_device(int index);

// Shared by the backends' siam ops (host/src/core/siam_checks.cpp).
std::string to_string(const reference::TensorShape& shape);
// Throws Error(invalid_argument) for frames other than 8-bit grey/B,G,R, cells or max_crops outside 1..64.
void validate_siam_features_plan(const ImageDesc& frame, int cells, int max_crops);
}  // namespace aquavis
