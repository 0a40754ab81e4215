// PLACEHOLDER: replaced by the Vulkan conv2d / squeeze-excite kernels.
#include "aquavis/ops/conv2d.hpp"
#include "aquavis/ops/squeeze_excite.hpp"
#include "vk_device.hpp"

namespace aquavis::vk {
std::unique_ptr<Conv2d> make(VulkanDevice&, const Conv2d::Spec&) {
  throw Error(ErrorKind::backend_unavailable, "conv2d: not yet on Vulkan");
}
std::unique_ptr<SqueezeExcite> make(VulkanDevice&, const SqueezeExcite::Spec&) {
  throw Error(ErrorKind::backend_unavailable, "squeeze-excite: not yet on Vulkan");
}
}  // namespace aquavis::vk
