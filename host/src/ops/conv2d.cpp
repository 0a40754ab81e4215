// The conv2d family's checks, for every backend.
#include "aquavis/ops/conv2d.hpp"

namespace aquavis {

namespace {
void check_shape(const DeviceTensor& t, const reference::TensorShape& want, const char* what) {
  if (!(t.shape() == want))
    throw Error(ErrorKind::invalid_argument,
                std::string("conv2d ") + what + " tensor is " + to_string(t.shape()) + ", the plan needs " + to_string(want));
}
}  // namespace

void Conv2d::check(const Spec& spec) { reference::validate(spec.plan); }

void Conv2d::enqueue(Stream& stream, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias,
                     DeviceTensor& out, const DeviceTensor* residual) {
  check_shape(input, plan_.input_shape(), "input");
  check_shape(weights, plan_.weight_shape(), "weight");
  check_shape(bias, plan_.bias_shape(), "bias");
  check_shape(out, plan_.output_shape(), "output");
  if (plan_.residual != (residual != nullptr))
    throw Error(ErrorKind::invalid_argument, plan_.residual ? "conv2d planned with a residual was given none"
                                                            : "conv2d planned without a residual was given one");
  if (residual) check_shape(*residual, plan_.output_shape(), "residual");
  if (&out == &input || &out == &weights || &out == &bias || &out == residual)
    throw Error(ErrorKind::invalid_argument, "conv2d output tensor is also one of its inputs");
  record(stream, input, weights, bias, out, residual);
}

}  // namespace aquavis
