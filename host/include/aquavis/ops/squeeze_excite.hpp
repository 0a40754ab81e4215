// The squeeze-excite family: per-channel gates from the channel means through two fully connected
// layers, applied to the map (reference::squeeze_excite). Checks live in host/src/ops/squeeze_excite.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/squeeze_excite.hpp"

namespace aquavis {

class SqueezeExcite {
 public:
  struct Spec {
    reference::SqueezeExcitePlan plan;
  };
  static constexpr const char* family = "squeeze-excite";
  static void check(const Spec& spec);  // reference::validate(plan)

  virtual ~SqueezeExcite() = default;
  // Tensors of the plan's input_shape(), fc1_shape(), fc1_bias_shape(), fc2_shape(), fc2_bias_shape()
  // and output_shape(); `out` must not be `input`.
  void enqueue(Stream& stream, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias,
               const DeviceTensor& fc2, const DeviceTensor& fc2_bias, DeviceTensor& out);
  const reference::SqueezeExcitePlan& plan() const { return plan_; }

 protected:
  explicit SqueezeExcite(const Spec& spec) : plan_(spec.plan) {}
  virtual void record(Stream& stream, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias,
                      const DeviceTensor& fc2, const DeviceTensor& fc2_bias, DeviceTensor& out) = 0;

 private:
  reference::SqueezeExcitePlan plan_;
};

inline std::unique_ptr<SqueezeExcite> make_squeeze_excite(Device& device, const reference::SqueezeExcitePlan& plan) {
  return make_op<SqueezeExcite>(device, {plan});
}

}  // namespace aquavis
