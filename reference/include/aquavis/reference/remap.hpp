// Bilinear remapping in fixed point, the scheme of OpenCV's cv::remap(INTER_LINEAR) with CV_16SC2 +
// CV_16UC1 maps: what rectifies a stereo pair (maps from cv::initUndistortRectifyMap). The reference of
// the remap kernels.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/image.hpp"

namespace aquavis::reference {

// One source position per output pixel, in OpenCV's fixed-point form: the integer part (x, y) and a
// fractional index (fy << 5) | fx in 1/32 pixel (AQV_REMAP_INTER_BITS, kernels/common/rectify_constants.h).
struct RemapMaps {
  int width = 0, height = 0;         // the output's size
  std::vector<std::int16_t> xy;      // 2 per pixel, row-major: x, y (cv::Mat CV_16SC2 map1)
  std::vector<std::uint16_t> frac;   // 1 per pixel: each below AQV_REMAP_FRAC_LIMIT (CV_16UC1 map2)
};

// Throws Error(invalid_argument) for an empty size, arrays of the wrong length or a fractional index
// >= AQV_REMAP_FRAC_LIMIT.
void check_maps(const RemapMaps& maps);

// maps.width x maps.height, the input's channels. Throws Error(invalid_argument) for bad maps or an input
// that is not 8-bit with 1 to 4 channels.
ImageDesc remapped_desc(const ImageDesc& input, const RemapMaps& maps);

// dst(x, y, c) = (w00 s(X, Y) + w10 s(X+1, Y) + w01 s(X, Y+1) + w11 s(X+1, Y+1) + (1 << 14)) >> 15 with
// (X, Y) = maps.xy at (x, y), fx, fy from maps.frac and w00 = (32 - fx)(32 - fy) * 32, w10 = fx (32 - fy)
// * 32, w01 = (32 - fx) fy * 32, w11 = fx fy * 32 (they sum to 1 << 15); s(u, v) is the input sample, 0
// outside the input (a constant border of 0, cv::BORDER_CONSTANT). Integers only.
void remap_bilinear(ConstImageView src, const RemapMaps& maps, ImageView dst);

// The same for output rows [first_row, end_row) only (the CPU backend splits the rows over its threads);
// the descs are not checked.
void remap_bilinear_rows(ConstImageView src, const RemapMaps& maps, ImageView dst, int first_row, int end_row);

}  // namespace aquavis::reference
