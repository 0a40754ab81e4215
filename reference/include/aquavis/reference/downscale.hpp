// Area-mean downscaling of 8-bit images by an integer factor: the reduced frame of the idle detection
// mode (the earlier prototype detected at 160x120). The reference of the downscale kernels.
#pragma once
#include "aquavis/image.hpp"

namespace aquavis::reference {

// floor(w / f) x floor(h / f), same channels; the last w % f columns and h % f rows are not sampled.
// Throws Error(invalid_argument) when the factor is outside [1, AQV_DOWNSCALE_MAX_FACTOR], the input is
// not 8-bit, or the result would be empty.
ImageDesc downscaled_desc(const ImageDesc& input, int factor);

// dst(x, y, c) = (sum of the f x f samples of block (x, y) + f*f / 2) / (f*f), in integers: the mean
// rounded half up. f = 1 copies.
void downscale_area(ConstImageView src, int factor, ImageView dst);

}  // namespace aquavis::reference
