// FCT scoring on Vulkan: not implemented yet (issue 4 is in progress); asking for it is a clear error,
// never a silent fallback to another backend.
#include "vk_device.hpp"
namespace aquavis::vk {
std::unique_ptr<FctScorer> make_fct_scorer(VulkanDevice&, const reference::fct::FrameSetup&, int) {
  throw Error(ErrorKind::backend_unavailable, "the FCT tracker is not implemented on the Vulkan backend yet");
}
}  // namespace aquavis::vk
