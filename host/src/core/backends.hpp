// What each backend offers the device registry (host/src/core/device_registry.cpp).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "aquavis/device.hpp"

namespace aquavis {
std::vector<DeviceInfo> cpu_devices(const DeviceOptions& options);
std::unique_ptr<Device> open_cpu_device(int index, const DeviceOptions& options);
// The Vulkan and OpenCL lists throw Error when the API itself cannot be loaded; the registry reports it.
std::vector<DeviceInfo> vulkan_devices();
std::unique_ptr<Device> open_vulkan_device(int index, const DeviceOptions& options);
std::vector<DeviceInfo> opencl_devices();
std::unique_ptr<Device> open_opencl_device(int index, const DeviceOptions& options);

}  // namespace aquavis
