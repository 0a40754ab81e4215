// PLACEHOLDER: replaced by the OpenCL conv2d / squeeze-excite kernels.
#include "aquavis/ops/conv2d.hpp"
#include "aquavis/ops/squeeze_excite.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
std::unique_ptr<Conv2d> make(ClDevice&, const Conv2d::Spec&) {
  throw Error(ErrorKind::backend_unavailable, "conv2d: not yet on OpenCL");
}
std::unique_ptr<SqueezeExcite> make(ClDevice&, const SqueezeExcite::Spec&) {
  throw Error(ErrorKind::backend_unavailable, "squeeze-excite: not yet on OpenCL");
}
}  // namespace aquavis::opencl
