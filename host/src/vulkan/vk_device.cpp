// TEMPORARY placeholder while the Vulkan backend is written; replaced by the real backend.
#include "../core/backends.hpp"
#include "aquavis/error.hpp"
namespace aquavis {
std::vector<DeviceInfo> vulkan_devices() { throw Error(ErrorKind::backend_unavailable, "vulkan backend not built yet"); }
std::unique_ptr<Device> open_vulkan_device(int) { throw Error(ErrorKind::backend_unavailable, "vulkan backend not built yet"); }
}
