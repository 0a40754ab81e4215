// The Vulkan backend's op families: one maker per family in host/src/ops/families.hpp, each defined in
// its family's vk_<family>.cpp.
#include "../ops/families.hpp"
#include "vk_device.hpp"

namespace aquavis::vk {

#define AQUAVIS_BACKEND_DEVICE VulkanDevice
AQUAVIS_DEFINE_OP_TABLE()

}  // namespace aquavis::vk
