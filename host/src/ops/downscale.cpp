// The downscale family's checks, for every backend.
#include "aquavis/ops/downscale.hpp"

#include "aquavis/reference/downscale.hpp"

namespace aquavis {

void Downscale::check(const Spec& spec) {
  reference::downscaled_desc(spec.input, spec.factor);  // throws for a bad factor, format or size
  if (spec.input.channels < 1 || spec.input.channels > 4)
    throw Error(ErrorKind::invalid_argument, "downscaling takes 1 to 4 channels, got " + to_string(spec.input));
}

Downscale::Downscale(const Spec& spec)
    : input_(spec.input), output_(reference::downscaled_desc(spec.input, spec.factor)), factor_(spec.factor) {}

void Downscale::enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  if (!(src.desc() == input_) || !(dst.desc() == output_))
    throw Error(ErrorKind::invalid_argument, "downscale planned for " + to_string(input_) + " -> " + to_string(output_) + " got " +
                                                 to_string(src.desc()) + " -> " + to_string(dst.desc()));
  record(stream, src, dst);
}

}  // namespace aquavis
