// PLACEHOLDER while the vulkan siam kernels are written (replaced before this lands).
#include "../core/backends.hpp"
#include "vk_device.hpp"
#include "aquavis/error.hpp"

namespace aquavis::vk {

namespace {
[[noreturn]] void not_yet(const char* what) {
  throw Error(ErrorKind::backend_unavailable, std::string(what) + " is not implemented on vulkan yet");
}
}  // namespace

std::unique_ptr<DeviceTensor> VulkanDevice::create_tensor(const reference::TensorShape&) { not_yet("create_tensor"); }
void VulkanDevice::upload_tensor(Stream&, const float*, DeviceTensor&) { not_yet("upload_tensor"); }
void VulkanDevice::download_tensor(Stream&, const DeviceTensor&, float*) { not_yet("download_tensor"); }
std::unique_ptr<CrossCorrelation> VulkanDevice::create_xcorr(const reference::XCorrPlan&) { not_yet("create_xcorr"); }
std::unique_ptr<SiamFeatures> VulkanDevice::create_siam_features(const ImageDesc&, int, int) { not_yet("create_siam_features"); }

}  // namespace aquavis::vk
