// The MSRCR family's checks, for every backend.
#include "aquavis/ops/msrcr.hpp"

namespace aquavis {

void Msrcr::check(const Spec& spec) {
  validate(spec.params);
  if (spec.input.format != PixelFormat::u8)
    throw Error(ErrorKind::invalid_argument, "MSRCR input must be 8-bit, got " + to_string(spec.input));
}

void Msrcr::enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  if (!(src.desc() == input_desc()) || !(dst.desc() == output_desc()))
    throw Error(ErrorKind::invalid_argument, "MSRCR images are " + to_string(src.desc()) + " -> " + to_string(dst.desc()) +
                                                 ", the plan expects " + to_string(input_desc()) + " -> " +
                                                 to_string(output_desc()));
  record(stream, src, dst);
}

}  // namespace aquavis
