// The cross-correlation family's checks, for every backend.
#include "aquavis/ops/cross_correlation.hpp"

namespace aquavis {

void CrossCorrelation::check(const Spec& spec) { reference::validate(spec.plan); }

void CrossCorrelation::enqueue(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) {
  auto check_shape = [](const DeviceTensor& t, const reference::TensorShape& want, const char* what) {
    if (!(t.shape() == want))
      throw Error(ErrorKind::invalid_argument, std::string("cross-correlation ") + what + " tensor is " + to_string(t.shape()) +
                                                   ", the plan needs " + to_string(want));
  };
  check_shape(templ, plan_.template_shape(), "template");
  check_shape(search, plan_.search_shape(), "search");
  check_shape(out, plan_.output_shape(), "output");
  record(stream, templ, search, out);
}

}  // namespace aquavis
