// The CPU backend's Siamese-tracker ops: tensors in host memory, the correlation vectorised over x.
#pragma once
#include <memory>
#include <vector>

#include "aquavis/device.hpp"

namespace aquavis::cpu {

class CpuTensor final : public DeviceTensor {
 public:
  explicit CpuTensor(const reference::TensorShape& shape) : DeviceTensor(shape), values(static_cast<std::size_t>(shape.elements())) {}
  std::vector<float> values;
};
CpuTensor& as_cpu(DeviceTensor& tensor);
const CpuTensor& as_cpu(const DeviceTensor& tensor);

}  // namespace aquavis::cpu
