// Hand-made feature maps for the Siamese tracker (no trained weights): the specification of the siam
// feature kernels. A crop of the frame is resampled onto a square grid and described per 8x8 cell by
// 12 channels: 9 unsigned gradient-orientation bins (HOG-like), grey, and two colour opponents.
//
// - Crop: sample (i, j) of a crop sits at x = x0 + j * step_x, y = y0 + i * step_y (fixed point, 1/256 px,
//   pixel centres at integers) for i, j in [-1, S], S = cells * 8. Its value is the bilinear blend of the
//   four neighbouring pixels in integers, rounded half up:
//     ((p00 (256 - fx) + p01 fx) (256 - fy) + (p10 (256 - fx) + p11 fx) fy + 32768) >> 16
//   where a neighbour outside the frame takes the fill colour (SiamRPN's mean-colour padding). Colour
//   frames are sampled per channel; the grey of a sample is (29 B + 150 G + 77 R + 128) >> 8.
// - Gradient of sample (i, j), i, j in [0, S): dx = g(i, j+1) - g(i, j-1), dy = g(i+1, j) - g(i-1, j),
//   magnitude |dx| + |dy| (L1: integers end to end). Its orientation, folded into [0, 180) degrees, falls
//   in bin b = the number of boundaries k * 20 degrees (k = 1..8) it is past, decided by the sign of
//   cos_k dy - sin_k dx with 4096-scaled integer cos/sin: every backend bins every pixel alike.
// - Per cell: integer sums of the magnitude per bin (H_b), of grey (G), of R - G (RG) and of R + G - 2 B
//   (YB); colour sums are 0 for grey frames. Then, in float:
//     channel b < 9 : H_b / (sum_b H_b + AQV_SIAM_GRADIENT_EPS)
//     grey          : G / (64 * 255)
//     red-green     : RG / (64 * 255)
//     yellow-blue   : YB / (2 * 64 * 255)
//   The integer sums are exact everywhere; the divisions are IEEE on the CPU and within 2.5 ulp on Vulkan
//   and OpenCL devices, so the kernels match within 1e-6 absolute (docs/numerics.md).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "aquavis/image.hpp"
#include "siam_constants.h"

namespace aquavis::reference::siam {

// One crop: its first sample (x0, y0) and the sample spacing, fixed point (AQV_SIAM_FRAC_BITS).
struct CropWindow {
  std::int32_t x0 = 0, y0 = 0;
  std::int32_t step_x = 1 << AQV_SIAM_FRAC_BITS, step_y = 1 << AQV_SIAM_FRAC_BITS;
  bool operator==(const CropWindow&) const = default;
};

// The crop whose S x S samples cover the rectangle of width w, height h centred at (cx, cy) (S = cells * 8):
// spacing w / S, h / S, the first sample half a spacing in from the corner. Coordinates put pixel centres
// at integers, so the box of pixels x..x+w-1 has its centre at x + (w - 1) / 2.
CropWindow crop_around(double cx, double cy, double w, double h, int cells);

// Fill colour per channel (B, G, R; only [0] for grey frames).
using FillColour = std::array<std::uint8_t, 3>;
// The rounded mean colour of the frame: SiamRPN's padding.
FillColour mean_colour(ConstImageView frame);

// Feature maps of `crops`: crops.size() x AQV_SIAM_CHANNELS x cells x cells floats, [crop][channel][y][x].
// Throws Error(invalid_argument) for a non-8-bit frame, cells < 1 or an empty crop list.
std::vector<float> crop_features(ConstImageView frame, const std::vector<CropWindow>& crops, FillColour fill, int cells);

}  // namespace aquavis::reference::siam
