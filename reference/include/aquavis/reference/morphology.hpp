// Binary 3x3 morphology of masks (0 / 255): the reference of the post-processing kernels.
// Border rule: neighbours outside the image are ignored (the min / max is over in-image pixels only).
#pragma once
#include <string_view>

#include "aquavis/image.hpp"

namespace aquavis::reference {

void erode3x3(ConstImageView src, ImageView dst);
void dilate3x3(ConstImageView src, ImageView dst);
// The passes of RegionParams::morphology in order ('e' erodes, 'd' dilates), in place through a scratch
// image. Throws as check_morphology (region_params.hpp) does on a bad pass list.
void apply_morphology(ImageView mask, std::string_view passes);

}  // namespace aquavis::reference
