// The conv2d family: grouped 2-D convolution with bias, activation and an optional residual
// (reference::conv2d), planned for one set of shapes. The layers of the learned tracker's networks
// (docs/nano.md, "The network on aquavis's kernels"). Checks live in host/src/ops/conv2d.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/conv2d.hpp"

namespace aquavis {

class Conv2d {
 public:
  struct Spec {
    reference::Conv2dPlan plan;
  };
  static constexpr const char* family = "conv2d";
  static void check(const Spec& spec);  // reference::validate(plan)

  virtual ~Conv2d() = default;
  // Tensors of the plan's input_shape(), weight_shape(), bias_shape() and output_shape(); `residual`
  // (output_shape()) exactly when the plan has one. `out` must be none of the others.
  void enqueue(Stream& stream, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias,
               DeviceTensor& out, const DeviceTensor* residual = nullptr);
  const reference::Conv2dPlan& plan() const { return plan_; }

 protected:
  explicit Conv2d(const Spec& spec) : plan_(spec.plan) {}
  virtual void record(Stream& stream, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias,
                      DeviceTensor& out, const DeviceTensor* residual) = 0;

 private:
  reference::Conv2dPlan plan_;
};

inline std::unique_ptr<Conv2d> make_conv2d(Device& device, const reference::Conv2dPlan& plan) {
  return make_op<Conv2d>(device, {plan});
}

}  // namespace aquavis
