// The debayer family's checks, for every backend.
#include "aquavis/ops/debayer.hpp"

namespace aquavis {

void Debayer::check(const Spec& spec) {
  reference::debayered_desc(spec.input);
  reference::bayer_table(spec.pattern);  // throws for a value outside the enum
}

Debayer::Debayer(const Spec& spec)
    : input_(spec.input), output_(reference::debayered_desc(spec.input)), pattern_(spec.pattern) {}

void Debayer::enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  if (!(src.desc() == input_) || !(dst.desc() == output_))
    throw Error(ErrorKind::invalid_argument, "debayer planned for " + to_string(input_) + " -> " + to_string(output_) + " got " +
                                                 to_string(src.desc()) + " -> " + to_string(dst.desc()));
  record(stream, src, dst);
}

}  // namespace aquavis
