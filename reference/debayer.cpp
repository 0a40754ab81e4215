#include "aquavis/reference/debayer.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include "aquavis/error.hpp"
#include "rectify_constants.h"

namespace aquavis::reference {

const char* to_string(BayerPattern pattern) {
  switch (pattern) {
    case BayerPattern::bg: return "bg";
    case BayerPattern::gb: return "gb";
    case BayerPattern::rg: return "rg";
    case BayerPattern::gr: return "gr";
  }
  return "?";
}

std::optional<BayerPattern> parse_bayer_pattern(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (BayerPattern p : {BayerPattern::bg, BayerPattern::gb, BayerPattern::rg, BayerPattern::gr})
    if (lower == to_string(p)) return p;
  return std::nullopt;
}

std::uint32_t bayer_table(BayerPattern pattern) {
  switch (pattern) {
    case BayerPattern::bg: return AQV_BAYER_TABLE_BG;
    case BayerPattern::gb: return AQV_BAYER_TABLE_GB;
    case BayerPattern::rg: return AQV_BAYER_TABLE_RG;
    case BayerPattern::gr: return AQV_BAYER_TABLE_GR;
  }
  throw Error(ErrorKind::invalid_argument, "unknown Bayer pattern");
}

ImageDesc debayered_desc(const ImageDesc& input) {
  if (input.format != PixelFormat::u8 || input.channels != 1 || input.width < 3 || input.height < 3)
    throw Error(ErrorKind::invalid_argument, "debayering takes one-channel 8-bit mosaics of at least 3x3, got " + to_string(input));
  return {input.width, input.height, 3, PixelFormat::u8};
}

namespace {

int colour_at(std::uint32_t table, int x, int y) { return int(table >> (2 * (((y & 1) << 1) | (x & 1)))) & 3; }

}  // namespace

void debayer_bilinear_rows(ConstImageView src, BayerPattern pattern, ImageView dst, int first_row, int end_row) {
  const int w = src.desc.width, h = src.desc.height;
  const std::uint32_t table = bayer_table(pattern);
  for (int y = first_row; y < end_row; ++y) {
    const int cy = std::clamp(y, 1, h - 2);
    const std::uint8_t *up = src.row(cy - 1), *mid = src.row(cy), *down = src.row(cy + 1);
    std::uint8_t* out = dst.row(y);
    for (int x = 0; x < w; ++x) {
      const int cx = std::clamp(x, 1, w - 2);
      const int own = colour_at(table, cx, cy);
      const int p = mid[cx];
      int bgr[3];
      if (own != 1) {  // red or blue: green from the 4 edge neighbours, the other from the 4 corners
        bgr[own] = p;
        bgr[1] = (up[cx] + down[cx] + mid[cx - 1] + mid[cx + 1] + 2) >> 2;
        bgr[2 - own] = (up[cx - 1] + up[cx + 1] + down[cx - 1] + down[cx + 1] + 2) >> 2;
      } else {  // green: each other colour from the pair of neighbours that has it
        const int across = colour_at(table, cx + 1, cy);
        bgr[1] = p;
        bgr[across] = (mid[cx - 1] + mid[cx + 1] + 1) >> 1;
        bgr[2 - across] = (up[cx] + down[cx] + 1) >> 1;
      }
      for (int c = 0; c < 3; ++c) out[3 * x + c] = std::uint8_t(bgr[c]);
    }
  }
}

void debayer_bilinear(ConstImageView src, BayerPattern pattern, ImageView dst) {
  check_view(src, "debayer input");
  check_view(dst, "debayer output");
  const ImageDesc want = debayered_desc(src.desc);
  if (!(dst.desc == want)) throw Error(ErrorKind::invalid_argument, "debayer output is " + to_string(dst.desc) + ", expected " + to_string(want));
  debayer_bilinear_rows(src, pattern, dst, 0, want.height);
}

}  // namespace aquavis::reference
