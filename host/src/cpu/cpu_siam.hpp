// The CPU backend's Siamese-tracker ops: tensors in host memory, the correlation vectorised over x.
#pragma once
#include <memory>
#include <vector>

#include "aquavis/device.hpp"
#include "cpu_memory.hpp"

namespace aquavis::cpu {

class CpuTensor final : public DeviceTensor {
 public:
  CpuTensor(const reference::TensorShape& shape, Reservation memory)
      : DeviceTensor(shape), memory_(std::move(memory)), values(static_cast<std::size_t>(shape.elements())) {}

 private:
  Reservation memory_;  // held against the device's MemoryBudget for the tensor's life

 public:
  std::vector<float> values;
};
CpuTensor& as_cpu(DeviceTensor& tensor);
const CpuTensor& as_cpu(const DeviceTensor& tensor);

}  // namespace aquavis::cpu
