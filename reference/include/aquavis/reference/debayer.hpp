// Bilinear demosaicing of a Bayer mosaic to BGR in integers, as OpenCV's cv::cvtColor(COLOR_Bayer??2BGR)
// does it: raw cameras deliver one colour per pixel. The reference of the debayer kernels.
#pragma once
#include <cstdint>
#include <optional>
#include <string_view>

#include "aquavis/image.hpp"

namespace aquavis::reference {

// OpenCV's names, by the colours of pixels (1, 1) and (2, 1): bg is COLOR_BayerBG2BGR, whose pixel (0, 0)
// is red (an "RGGB" sensor in the sensor makers' naming, which reads from (0, 0)).
enum class BayerPattern { bg, gb, rg, gr };
const char* to_string(BayerPattern pattern);
std::optional<BayerPattern> parse_bayer_pattern(std::string_view name);  // "bg", "gb", "rg", "gr" (any case)
// The layout as an AQV_BAYER_TABLE_* value (kernels/common/rectify_constants.h).
std::uint32_t bayer_table(BayerPattern pattern);

// width x height x 3; throws Error(invalid_argument) unless the input is 8-bit, 1 channel, at least 3 x 3.
ImageDesc debayered_desc(const ImageDesc& input);

// Each pixel (x, y) of the interior [1, w-2] x [1, h-2] from its 3 x 3 neighbourhood: its own colour as
// is; at a red or blue pixel green = (N + S + W + E + 2) >> 2 and the other of red/blue = (NW + NE + SW +
// SE + 2) >> 2; at a green pixel the colour of its row neighbours = (W + E + 1) >> 1, that of its column
// neighbours = (N + S + 1) >> 1. A border pixel is a copy of the nearest interior pixel (the interior
// computed at (clamp(x, 1, w-2), clamp(y, 1, h-2))), which is what OpenCV's bilinear path writes.
void debayer_bilinear(ConstImageView src, BayerPattern pattern, ImageView dst);

// The same for output rows [first_row, end_row) only (the CPU backend's split); the descs are not checked.
void debayer_bilinear_rows(ConstImageView src, BayerPattern pattern, ImageView dst, int first_row, int end_row);

}  // namespace aquavis::reference
