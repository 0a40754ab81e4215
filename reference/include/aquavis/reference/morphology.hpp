// Binary 3x3 morphology of masks (0 / 255): the reference of the post-processing kernels.
// Border rule: neighbours outside the image are ignored (the min / max is over in-image pixels only).
#pragma once
#include "aquavis/image.hpp"

namespace aquavis::reference {

void erode3x3(ConstImageView src, ImageView dst);
void dilate3x3(ConstImageView src, ImageView dst);
// `erosions` erodes then `dilations` dilates (an opening by default), in place through a scratch image.
void open_mask(ImageView mask, int erosions = 1, int dilations = 1);

}  // namespace aquavis::reference
