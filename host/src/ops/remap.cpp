// The remap family's checks, for every backend.
#include "aquavis/ops/remap.hpp"

namespace aquavis {

void Remap::check(const Spec& spec) { reference::remapped_desc(spec.input, spec.maps); }

Remap::Remap(const Spec& spec) : input_(spec.input), output_(reference::remapped_desc(spec.input, spec.maps)) {}

void Remap::enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  if (!(src.desc() == input_) || !(dst.desc() == output_))
    throw Error(ErrorKind::invalid_argument, "remap planned for " + to_string(input_) + " -> " + to_string(output_) + " got " +
                                                 to_string(src.desc()) + " -> " + to_string(dst.desc()));
  record(stream, src, dst);
}

}  // namespace aquavis
