// The mask-regions family's checks, for every backend.
#include "aquavis/ops/mask_regions.hpp"

namespace aquavis {

void MaskRegions::check(const Spec& spec) {
  validate(spec.params);
  const ImageDesc& mask = spec.mask;
  if (mask.channels != 1 || mask.format != PixelFormat::u8 || mask.width < 1 || mask.height < 1)
    throw Error(ErrorKind::invalid_argument, "mask regions take a non-empty one-channel 8-bit mask, got " + to_string(mask));
}

void MaskRegions::enqueue(Stream& stream, DeviceImage& mask, const DeviceImage* roi) {
  if (!(mask.desc() == mask_) || (roi && !(roi->desc() == mask_)))
    throw Error(ErrorKind::invalid_argument, "mask regions planned for " + to_string(mask_) + " got a mask of " +
                                                 to_string(mask.desc()) +
                                                 (roi ? " and a region of interest of " + to_string(roi->desc()) : std::string()));
  record(stream, mask, roi);
}

}  // namespace aquavis
