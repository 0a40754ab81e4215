#include "aquavis/reference/remap.hpp"

#include <string>

#include "aquavis/error.hpp"
#include "rectify_constants.h"

namespace aquavis::reference {

void check_maps(const RemapMaps& maps) {
  if (maps.width < 1 || maps.height < 1)
    throw Error(ErrorKind::invalid_argument,
                "remap maps must not be empty, got " + std::to_string(maps.width) + "x" + std::to_string(maps.height));
  const std::size_t pixels = std::size_t(maps.width) * std::size_t(maps.height);
  if (maps.xy.size() != 2 * pixels || maps.frac.size() != pixels)
    throw Error(ErrorKind::invalid_argument, "remap maps of " + std::to_string(maps.width) + "x" + std::to_string(maps.height) +
                                                 " need " + std::to_string(2 * pixels) + " xy and " + std::to_string(pixels) +
                                                 " fractional values, got " + std::to_string(maps.xy.size()) + " and " +
                                                 std::to_string(maps.frac.size()));
  for (std::size_t i = 0; i < pixels; ++i)
    if (maps.frac[i] >= AQV_REMAP_FRAC_LIMIT)
      throw Error(ErrorKind::invalid_argument, "remap map: fractional index " + std::to_string(maps.frac[i]) + " at pixel " +
                                                   std::to_string(i) + " is not below " + std::to_string(AQV_REMAP_FRAC_LIMIT) +
                                                   " (5 + 5 bits, OpenCV's INTER_BITS)");
}

ImageDesc remapped_desc(const ImageDesc& input, const RemapMaps& maps) {
  check_maps(maps);
  if (input.format != PixelFormat::u8 || input.channels < 1 || input.channels > 4 || input.width < 1 || input.height < 1)
    throw Error(ErrorKind::invalid_argument, "remapping takes 8-bit images of 1 to 4 channels, got " + to_string(input));
  return {maps.width, maps.height, input.channels, PixelFormat::u8};
}

void remap_bilinear_rows(ConstImageView src, const RemapMaps& maps, ImageView dst, int first_row, int end_row) {
  const int channels = src.desc.channels, in_w = src.desc.width, in_h = src.desc.height;
  constexpr int t = AQV_REMAP_TAB_SIZE, half = 1 << (AQV_REMAP_COEF_BITS - 1);
  for (int y = first_row; y < end_row; ++y) {
    std::uint8_t* out = dst.row(y);
    for (int x = 0; x < maps.width; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(maps.width) + std::size_t(x);
      const int sx = maps.xy[2 * i], sy = maps.xy[2 * i + 1];
      const int fx = maps.frac[i] & (t - 1), fy = maps.frac[i] >> AQV_REMAP_INTER_BITS;
      const int w[4] = {(t - fx) * (t - fy) * AQV_REMAP_WEIGHT_SCALE, fx * (t - fy) * AQV_REMAP_WEIGHT_SCALE,
                        (t - fx) * fy * AQV_REMAP_WEIGHT_SCALE, fx * fy * AQV_REMAP_WEIGHT_SCALE};
      // The 2 x 2 neighbours, each 0 when outside the input (the constant border).
      const std::uint8_t* p[4] = {nullptr, nullptr, nullptr, nullptr};
      for (int k = 0; k < 4; ++k) {
        const int u = sx + (k & 1), v = sy + (k >> 1);
        if (u >= 0 && u < in_w && v >= 0 && v < in_h) p[k] = src.row(v) + std::size_t(u) * std::size_t(channels);
      }
      for (int c = 0; c < channels; ++c) {
        int sum = 0;
        for (int k = 0; k < 4; ++k)
          if (p[k]) sum += w[k] * p[k][c];
        out[x * channels + c] = std::uint8_t((sum + half) >> AQV_REMAP_COEF_BITS);
      }
    }
  }
}

void remap_bilinear(ConstImageView src, const RemapMaps& maps, ImageView dst) {
  check_view(src, "remap input");
  check_view(dst, "remap output");
  const ImageDesc want = remapped_desc(src.desc, maps);
  if (!(dst.desc == want)) throw Error(ErrorKind::invalid_argument, "remap output is " + to_string(dst.desc) + ", expected " + to_string(want));
  remap_bilinear_rows(src, maps, dst, 0, want.height);
}

}  // namespace aquavis::reference
