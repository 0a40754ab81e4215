// The CPU backend's Siamese-tracker ops: tensors in host memory, the correlation vectorised over x.
#pragma once
#include <memory>
#include <vector>

#include "aquavis/device.hpp"

namespace aquavis {

class CpuTensor final : public DeviceTensor {
 public:
  explicit CpuTensor(const reference::TensorShape& shape) : DeviceTensor(shape), values(static_cast<std::size_t>(shape.elements())) {}
  std::vector<float> values;
};
CpuTensor& as_cpu(DeviceTensor& tensor);
const CpuTensor& as_cpu(const DeviceTensor& tensor);

std::unique_ptr<CrossCorrelation> make_cpu_xcorr(const reference::XCorrPlan& plan);
// `pixels_of` gives the host pixels of a CPU device image.
std::unique_ptr<SiamFeatures> make_cpu_siam_features(const ImageDesc& frame, int cells, int max_crops,
                                                     ConstImageView (*pixels_of)(const DeviceImage&));

}  // namespace aquavis
