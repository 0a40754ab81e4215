// PLACEHOLDER while the opencl siam kernels are written (replaced before this lands).
#include "../core/backends.hpp"
#include "cl_device.hpp"
#include "aquavis/error.hpp"

namespace aquavis::opencl {

namespace {
[[noreturn]] void not_yet(const char* what) {
  throw Error(ErrorKind::backend_unavailable, std::string(what) + " is not implemented on opencl yet");
}
}  // namespace

std::unique_ptr<DeviceTensor> ClDevice::create_tensor(const reference::TensorShape&) { not_yet("create_tensor"); }
void ClDevice::upload_tensor(Stream&, const float*, DeviceTensor&) { not_yet("upload_tensor"); }
void ClDevice::download_tensor(Stream&, const DeviceTensor&, float*) { not_yet("download_tensor"); }
std::unique_ptr<CrossCorrelation> ClDevice::create_xcorr(const reference::XCorrPlan&) { not_yet("create_xcorr"); }
std::unique_ptr<SiamFeatures> ClDevice::create_siam_features(const ImageDesc&, int, int) { not_yet("create_siam_features"); }

}  // namespace aquavis::opencl
