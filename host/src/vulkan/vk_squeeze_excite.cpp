// PLACEHOLDER: replaced by the Vulkan squeeze-excite kernels.
#include "aquavis/ops/squeeze_excite.hpp"
#include "vk_device.hpp"

namespace aquavis::vk {
std::unique_ptr<SqueezeExcite> make(VulkanDevice&, const SqueezeExcite::Spec&) {
  throw Error(ErrorKind::backend_unavailable, "squeeze-excite: not yet on Vulkan");
}
}  // namespace aquavis::vk
