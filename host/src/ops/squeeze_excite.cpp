// The squeeze-excite family's checks, for every backend.
#include "aquavis/ops/squeeze_excite.hpp"

namespace aquavis {

void SqueezeExcite::check(const Spec& spec) { reference::validate(spec.plan); }

void SqueezeExcite::enqueue(Stream& stream, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias,
                            const DeviceTensor& fc2, const DeviceTensor& fc2_bias, DeviceTensor& out) {
  auto check_shape = [](const DeviceTensor& t, const reference::TensorShape& want, const char* what) {
    if (!(t.shape() == want))
      throw Error(ErrorKind::invalid_argument, std::string("squeeze-excite ") + what + " tensor is " + to_string(t.shape()) +
                                                   ", the plan needs " + to_string(want));
  };
  check_shape(input, plan_.input_shape(), "input");
  check_shape(fc1, plan_.fc1_shape(), "fc1 weight");
  check_shape(fc1_bias, plan_.fc1_bias_shape(), "fc1 bias");
  check_shape(fc2, plan_.fc2_shape(), "fc2 weight");
  check_shape(fc2_bias, plan_.fc2_bias_shape(), "fc2 bias");
  check_shape(out, plan_.output_shape(), "output");
  if (&out == &input) throw Error(ErrorKind::invalid_argument, "squeeze-excite output tensor is also its input");
  record(stream, input, fc1, fc1_bias, fc2, fc2_bias, out);
}

}  // namespace aquavis
